"""The helpers the tests share: where the driver is, how to run it on a small input or a case,
how to read its output, the contact network recomputed in numpy, the dense packings, and
reference solutions of the heat fix's schemes written again from their formulas. The tests
import the package `dryconv` from the checkout (CTest and pytest.ini set the path)."""

import itertools
import math
import os
import subprocess
import time

import numpy as np
import pytest

from dryconv.core import params as P
from dryconv.core.paths import ROOT, driver
from dryconv.inputs import packing
# The granular set-up of the small test inputs (the paper's grains, dryconv/core/params.py).
from dryconv.inputs.granular import granular_setup as granular_header  # noqa: F401
# The environment in which our cases start mpirun (lets Open MPI run as root, as here).
from dryconv.run.liggghts import mpi_environment as mpi_env  # noqa: F401

DRIVER = driver()
PYTHON = "/usr/bin/python3"
# `python3 -m dryconv case ...` as a user runs it, in a process of its own
CASE_COMMAND = [PYTHON, "-m", "dryconv", "case"]
CAMPAIGN_COMMAND = [PYTHON, "-m", "dryconv", "campaign"]


def project_env(extra=None):
    """The environment of a dryconv command run from anywhere: the checkout on PYTHONPATH."""
    env = mpi_env()
    env["PYTHONPATH"] = ROOT + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.update(extra or {})
    return env


def run_driver(workdir, script, ranks=1, extra=(), check=True):
    """Run the driver on `script` (text) in `workdir`; return (exit code, output)."""
    with open(os.path.join(workdir, "in.test"), "w") as f:
        f.write(script)
    cmd = [DRIVER, "-in", "in.test", "-log", "none", *extra]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + cmd
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, errors="replace",
                          env=mpi_env(),
                          timeout=600)
    out = proc.stdout + proc.stderr
    if check and proc.returncode != 0:
        raise AssertionError(f"driver failed ({proc.returncode}):\n{out[-3000:]}")
    return proc.returncode, out


def thermo_rows(output, first_column="Step"):
    """Rows of every thermo table in the output, as dicts keyed by the column headers.

    A table ends at the first line that is neither a row nor a LIGGGHTS warning.
    """
    rows, header = [], None
    for line in output.splitlines():
        words = line.split()
        if words and words[0] == first_column:
            header = words
        elif header and words and words[0].startswith("WARNING"):
            continue
        elif header and len(words) == len(header):
            try:
                rows.append(dict(zip(header, (float(w) for w in words))))
            except ValueError:
                header = None
        else:
            header = None
    return rows


# --- reading the driver's output ---------------------------------------------------------------

def read_snapshots(path, box=None):
    """All snapshots of a `dump custom` file: list of dicts (columns sorted by id, plus 'step',
    'lo', 'hi', 'tilt'). A dump writes the box with 6 digits only: `box` (a snapshot of
    read_data_file) replaces it with the exact one of a static run."""
    lines = path.read_text().splitlines()
    snaps, k = [], 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            natoms = int(lines[k + 3])
            header = lines[k + 4].split()[3:]
            bounds = np.array([l.split() for l in lines[k + 5:k + 8]], dtype=float)
            names = lines[k + 8].split()[2:]
            data = np.array([l.split() for l in lines[k + 9:k + 9 + natoms]], dtype=float)
            data = data[np.argsort(data[:, names.index("id")])]
            snap = {n: data[:, c] for c, n in enumerate(names)}
            if "xy" in header:  # triclinic: bounds hold the tilt-enlarged extents
                xy, xz, yz = bounds[:, 2]
                lo = bounds[:, 0] - np.array([min(0, xy, xz, xy + xz), min(0, yz), 0])
                hi = bounds[:, 1] - np.array([max(0, xy, xz, xy + xz), max(0, yz), 0])
                tilt = (xy, xz, yz)
            else:
                lo, hi, tilt = bounds[:, 0], bounds[:, 1], (0.0, 0.0, 0.0)
            snap.update(step=step, lo=lo, hi=hi, tilt=tilt)
            if box is not None:
                snap.update(lo=box["lo"], hi=box["hi"], tilt=box["tilt"])
            snaps.append(snap)
            k += 9 + natoms
        else:
            k += 1
    return snaps


def dump_command(name, path, every, columns):
    """A full-precision `dump custom` of id and `columns` (image flags are integers)."""
    fmt = "%d" + "".join(" %d" if c in ("ix", "iy", "iz") else " %.17g" for c in columns)
    return (f"dump            {name} all custom {every} {path} id {' '.join(columns)}\n"
            f"dump_modify     {name} format \"{fmt}\"\n")


def data_section(lines, name):
    """The first 7 columns of a section ("Atoms", "Velocities") of a data file, by atom id."""
    start = lines.index(name) + 2
    rows = []
    for line in lines[start:]:
        if not line.strip():
            break
        rows.append(line.split()[:7])
    a = np.array(rows, dtype=float)
    return a[np.argsort(a[:, 0])]


def read_data_file(path):
    """Positions, radii, masses and box of a LIGGGHTS data file (atom_style granular)."""
    lines = path.read_text().splitlines()
    box, tilt = {}, (0.0, 0.0, 0.0)
    for line in lines[:30]:
        w = line.split()
        for axis in "xyz":
            if line.endswith(f"{axis}lo {axis}hi"):
                box[axis] = (float(w[0]), float(w[1]))
        if line.endswith("xy xz yz"):
            tilt = tuple(float(v) for v in w[:3])
    a = data_section(lines, "Atoms")
    d = a[:, 2]
    return {"id": a[:, 0], "radius": 0.5 * d, "mass": a[:, 3] * math.pi / 6.0 * d**3,
            "x": a[:, 4], "y": a[:, 5], "z": a[:, 6],
            "lo": np.array([box[c][0] for c in "xyz"]), "hi": np.array([box[c][1] for c in "xyz"]),
            "tilt": tilt}


# --- the contact network, recomputed here ------------------------------------------------------

class Network:
    """The contacts of a snapshot, found here by brute force over the 27 periodic images (with
    the box tilt, i.e. the Lees-Edwards image when the box is sheared), each contact once.

    For contact c between grains i < j: `d[c]` = x_j(touching image) - x_i, the overlap, the
    Hertz radius a = sqrt(R* delta) and the conductance g = 2 k a of the paper.
    """

    def __init__(self, snap, conductivity=1.0):
        x = np.column_stack([snap["x"], snap["y"], snap["z"]])
        r = snap["radius"]
        self.mass = snap["mass"]
        self.y = snap["y"]
        self.lo, self.hi = snap["lo"], snap["hi"]
        length = self.hi - self.lo
        xy, xz, yz = snap["tilt"]
        n = len(r)
        upper = np.triu(np.ones((n, n), bool), 1)
        parts_i, parts_j, parts_d = [], [], []
        for nx, ny, nz in itertools.product((-1, 0, 1), repeat=3):
            shift = np.array([nx * length[0] + ny * xy + nz * xz, ny * length[1] + nz * yz,
                              nz * length[2]])
            sep = x[:, None, :] - (x + shift)[None, :, :]     # x_i - x_j(image), as LIGGGHTS
            rsq = (sep**2).sum(-1)
            touching = (rsq < (r[:, None] + r[None, :])**2) & upper
            i, j = np.nonzero(touching)
            parts_i.append(i)
            parts_j.append(j)
            parts_d.append(-sep[i, j])
        self.i = np.concatenate(parts_i)
        self.j = np.concatenate(parts_j)
        self.d = np.concatenate(parts_d)
        radsum = r[self.i] + r[self.j]
        self.distance = np.sqrt((self.d**2).sum(1))
        self.overlap = radsum - self.distance
        self.reff = r[self.i] * r[self.j] / radsum
        self.a = np.sqrt(self.reff * self.overlap)
        self.g = 2.0 * conductivity * self.a
        self.r_i, self.r_j = r[self.i], r[self.j]
        self.n = n
        self.area = length[0] * length[2]
        self.volume = length[0] * length[1] * length[2]
        self.height = length[1]

    def laplacian(self, weights=None):
        """Weighted graph Laplacian (L theta)_i = sum_j w_ij (theta_i - theta_j)."""
        w = self.g if weights is None else weights
        lap = np.zeros((self.n, self.n))
        np.add.at(lap, (self.i, self.j), -w)
        np.add.at(lap, (self.j, self.i), -w)
        lap[np.diag_indices(self.n)] = -lap.sum(1)
        return lap

    def max_rate(self, weights=None):
        """max_i sum_j w_ij / m_i (per unit capacity): the rate that sets the fix's sub-steps."""
        w = self.g if weights is None else weights
        total = np.bincount(self.i, w, self.n) + np.bincount(self.j, w, self.n)
        return float((total / self.mass).max())

    def modes(self, weights=None):
        """Eigen-pairs of the symmetric B = M^-1/2 L M^-1/2 (rates per unit capacity): theta
        relaxes as M^-1/2 V exp(-lambda t / c) V^T M^1/2 theta_0 (Euler: (1 - lambda h / c)^n)."""
        s = 1.0 / np.sqrt(self.mass)
        return np.linalg.eigh(self.laplacian(weights) * s[:, None] * s[None, :])

    def steady_theta(self, gradient):
        """The steady state of the static network with the mean gradient: L theta = b with
        b_i = G sum_j g_ij dy_ij; the solution with zero mass-weighted mean on every connected
        cluster (what the fix conserves from theta = 0; rattlers keep theta = 0)."""
        b = np.bincount(self.i, self.g * gradient * self.d[:, 1], self.n) \
            - np.bincount(self.j, self.g * gradient * self.d[:, 1], self.n)
        lam, vec = self.modes()
        keep = lam > 1e-10 * lam[-1]
        s = 1.0 / np.sqrt(self.mass)
        coef = vec[:, keep].T @ (s * b) / lam[keep]
        return s * (vec[:, keep] @ coef)

    def temperature_jump(self, theta, gradient):
        """T_j(image) - T_i across every contact, T = G y + theta."""
        return gradient * self.d[:, 1] + theta[self.j] - theta[self.i]

    def plane_heat_rate(self, theta, gradient, y0):
        """Heat per unit time crossing the plane y = y0 (and its periodic copies) upwards: the
        sum of g (T_i - T_j) sign(dy) over the contacts whose segment straddles the plane."""
        y_start = self.y[self.i]
        y_end = y_start + self.d[:, 1]
        low, high = np.minimum(y_start, y_end), np.maximum(y_start, y_end)
        h = self.height
        crossings = np.floor((high - y0) / h) - np.ceil((low - y0) / h) + 1
        upward = -self.g * self.temperature_jump(theta, gradient) * np.sign(self.d[:, 1])
        return float((crossings * upward).sum())


def mass_norm(values, mass):
    return float(np.sqrt((mass * values**2).sum()))


# --- the shared packings -----------------------------------------------------------------------

PACKING_SEED = 3
PACKING_GRAINS = 500
NO_INTEGRATION = "fix             integrate all nve/sphere\n"


def compress(workdir, kappa, grains, polydispersity=P.POLYDISPERSITY):
    """A dilute packing of `grains` grains closed by our servo to sigma_yy = 1 at stiffness kappa
    and damped as a case's compression (2 (H0 - W) / damp + 20 t_i), written by write_data
    (full precision)."""
    case = P.CaseParameters(inertial_number=0.1, grains=grains, kappa=kappa, seed=PACKING_SEED,
                            polydispersity=polydispersity)
    positions, diameters, box = packing.dilute_packing(grains, case.cell_width,
                                                       case.polydispersity, PACKING_SEED)
    packing.write_data_file(workdir / "dilute.data", positions, diameters, box, P.DENSITY)
    steps = P.SERVO_EVERY * math.ceil((2.0 * (box[1] - box[0]) + 20.0)
                                      / case.timestep / P.SERVO_EVERY)
    script = granular_header("dilute.data", case.youngs_modulus, case.timestep) + f"""
fix             servo all stress/servo target 1 mass {P.SERVO_MASS} damp 1 every {P.SERVO_EVERY}
thermo_style    custom step atoms f_servo[1] f_servo[3] f_servo[6]
thermo_modify   norm no format float %.10g
thermo          {steps // 4}
run             {steps}
thermo_style    custom step atoms
unfix           servo
write_data      packed.data
"""
    _, out = run_driver(workdir, script)
    last = [r for r in thermo_rows(out) if "servo[3]" in r][-1]
    assert last["servo[3]"] == pytest.approx(1.0, abs=0.01)   # compressed to the target stress
    assert last["servo[6]"] < 1e-3 * grains                  # and nearly at rest
    snapshot = read_data_file(workdir / "packed.data")
    return {"data": workdir / "packed.data", "case": case, "grains": snapshot,
            "network": Network(snapshot)}


def frozen_header(pack, dt):
    """The packing with every grain at rest and no time integration: a fixed contact network."""
    return (granular_header(pack["data"].name, pack["case"].youngs_modulus, dt)
            .replace(NO_INTEGRATION, "") + "velocity        all set 0 0 0\n")


def copy_packing(pack, workdir):
    (workdir / pack["data"].name).write_text(pack["data"].read_text())


# --- the heat fix's schemes, written again from their formulas (heat_conduction_law.h) -------

CHEBYSHEV_PEAK = 0.25  # heat_conduction_law.h: ChebyshevStages::PEAK


def euler_substeps(dt, rate):
    """The fix's Euler sub-steps (heat_conduction_law.h): ceil(2 dt rate), at least 1."""
    return max(1, math.ceil(2.0 * dt * rate))


def chebyshev_stages(stiffness):
    """The fix's damped Chebyshev stages (heat_conduction_law.h, written again here from the
    formulas): the fewest s with beta_s = (1 + w0) / w1 >= stiffness, T_s(w0) = 2 / PEAK - 1,
    w1 = (1 + T_s(w0)) / T_s'(w0). Returns (s, w0, w1, T_s(w0))."""
    ts = 2.0 / CHEBYSHEV_PEAK - 1.0
    s = 1
    while True:
        u = math.acosh(ts) / s
        w0 = math.cosh(u)
        slope = 1.0 if s == 1 else s * math.sinh(s * u) / math.sinh(u)
        w1 = (1.0 + ts) / slope
        if (1.0 + w0) / w1 >= stiffness:
            return s, w0, w1, ts
        s += 1


def update_factor(method, z, stiffness):
    """The factor of mode z = lambda dt per update over dt: (1 - z / n)^n for n Euler
    sub-steps, (1 + T_s(w0 - w1 z)) / (1 + T_s(w0)) for s Chebyshev stages."""
    if method == "euler":
        n = max(1, math.ceil(stiffness))
        return (1.0 - z / n)**n
    s, w0, w1, ts = chebyshev_stages(stiffness)
    w = np.clip(w0 - w1 * z, -1.0, None)
    tw = np.where(w <= 1.0, np.cos(s * np.arccos(np.clip(w, -1.0, 1.0))),
                  np.cosh(s * np.arccosh(np.maximum(w, 1.0))))
    return (1.0 + tw) / (1.0 + ts)


def euler_evolution(net, weights, u0, h, steps, capacity):
    """theta after `steps` explicit steps h of m_i c dtheta_i/dt = sum_j w_ij (theta_j - theta_i)
    (G = 0): M^-1/2 V (1 - h lambda / c)^n V^T M^1/2 u0, exact to round-off."""
    lam, vec = net.modes(weights)
    s = np.sqrt(net.mass)
    return (vec @ ((1.0 - h * lam / capacity)**steps * (vec.T @ (s * u0)))) / s


# --- energies of a packing -----------------------------------------------------------------------

def velocities(path):
    """vx vy vz wx wy wz by atom id from the Velocities section of a data file."""
    return data_section(path.read_text().splitlines(), "Velocities")[:, 1:]


def total_energy(path, youngs):
    snap = read_data_file(path)
    net = Network(snap)
    # Y* of two equal grains: 1/Y* = 2 (1 - nu^2) / Y (LIGGGHTS normal_model_hertz.h)
    ystar = youngs / (2.0 * (1.0 - P.POISSON**2))
    elastic = (8.0 / 15.0 * ystar * np.sqrt(net.reff) * net.overlap**2.5).sum()
    v = velocities(path)
    inertia = 0.4 * snap["mass"] * snap["radius"]**2
    kinetic = 0.5 * (snap["mass"] * (v[:, :3]**2).sum(1) + inertia * (v[:, 3:]**2).sum(1)).sum()
    return kinetic + elastic, kinetic, elastic, (net.overlap / (4 * net.reff)).max()  # d_ij = 4 R*


# --- two grains in contact, spun (fix contact/torques) --------------------------------------------

# E, nu and the moduli of the two-grain torque tests: 1/Y* = 2 (1 - nu^2) / Y,
# 1/G* = 2 / G with G = Y / (2 (1 + nu)).
TORQUE_E = 1000.0
NU = P.POISSON
YOUNGS = P.liggghts_youngs_modulus(TORQUE_E, NU)
YSTAR = 3.0 * TORQUE_E / 16.0                       # 1/Y* = 2 (1 - nu^2) / Y
GSTAR = YOUNGS / (4.0 * (1.0 + NU))          # 1/G* = 2 / G, G = Y / (2 (1 + nu))
DT = 1e-3
OVERLAP = 0.02
D1 = D2 = 1.0


def contact():
    reff = 0.25 * D1 * D2 / (0.5 * (D1 + D2))
    a = math.sqrt(reff * OVERLAP)
    force = 4.0 / 3.0 * YSTAR * a**3 / reff
    return reff, a, force


def spin(atom, omega):
    return f"set             atom {atom} omegax {omega[0]} omegay {omega[1]} omegaz {omega[2]}"


def two_grains(tmp_path, omega1, omega2, steps, fix_args, extra=""):
    gap = 0.5 * (D1 + D2) - OVERLAP
    positions = np.array([[3.0, 3.0, 3.0], [3.0 + gap, 3.0, 3.0]])
    packing.write_data_file(tmp_path / "pair.data", positions, np.array([D1, D2]), (8, 8, 8),
                            P.DENSITY)
    header = granular_header("pair.data", YOUNGS, DT)
    header = header.replace("fix             integrate all nve/sphere\n", "")
    script = header + f"""
fix             torques all contact/torques {fix_args}
{spin(1, omega1)}
{spin(2, omega2)}
{extra}
variable        t1x equal tqx[1]
variable        t1y equal tqy[1]
variable        t2x equal tqx[2]
variable        t2y equal tqy[2]
variable        contacts equal f_torques[1]
variable        rollcap equal f_torques[2]
variable        twistcap equal f_torques[3]
thermo_style    custom step v_t1x v_t1y v_t2x v_t2y v_contacts v_rollcap v_twistcap
thermo_modify   format float %.15g
thermo          {steps}
run             {steps}
"""
    _, out = run_driver(tmp_path, script)
    return thermo_rows(out)[-1]


# --- a small sheared case's warm-up input -------------------------------------------------------

RESTART = "write_restart   prepared.restart\n"


def sheared_input(tmp_path, torques):
    """The warm-up input of a small sheared case (run once by run_case) without its final
    write_restart, with its packing in tmp_path."""
    import glob
    from dryconv.case import command as run_case
    assert run_case.main(["--I=0.1", "--N=300", "--strain=0.01", f"--torques={torques}",
                          "--warmup-strain=0", "--seed=3", "--cases-dir", str(tmp_path),
                          "--name", "c"]) == 0
    prepared, = glob.glob(str(tmp_path / "prepared" / "*" / "packing.data"))
    (tmp_path / "packing.data").write_text(open(prepared).read())
    warmup = (tmp_path / "c" / "in.prepare").read_text()
    assert warmup.endswith(RESTART)
    return warmup[: -len(RESTART)]


SMALL_CASE = ["--I=0.1", "--N=200", "--strain=0.2", "--tau=1", "--checkpoint-strain=0.1",
              "--warmup-strain=0.1", "--seed=5"]


def small_case(cases_dir, *extra, name="c", env=None, start=False, kill_at=None, **run):
    """The tiny case: run, started (start=True), or SIGKILLed once `kill_at` is in its .partial."""
    cmd = [*CASE_COMMAND, *SMALL_CASE, *extra, "--cases-dir", str(cases_dir), "--name", name]
    if not (start or kill_at):
        return subprocess.run(cmd, capture_output=True, text=True, env=project_env(env), **run)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=project_env(env), start_new_session=True)
    work = cases_dir / f"{name}.partial"
    while kill_at and proc.poll() is None and not (work / kill_at).exists():
        time.sleep(0.02)
    if kill_at:
        os.killpg(proc.pid, 9), proc.communicate()
    return work if kill_at else proc
