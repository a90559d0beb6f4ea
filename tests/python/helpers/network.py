"""The contact network of a dumped packing recomputed in numpy, the readers of the driver's dumps
and data files, the dense packings the heat and energy tests share, and their energies."""

import itertools
import math

import numpy as np
import pytest

from dryconv.core import params as P
from dryconv.inputs import packing
from helpers.driver import granular_header, run_driver, thermo_rows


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
            bounds = np.array([ln.split() for ln in lines[k + 5 : k + 8]], dtype=float)
            names = lines[k + 8].split()[2:]
            data = np.array([ln.split() for ln in lines[k + 9 : k + 9 + natoms]], dtype=float)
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
    return (
        f"dump            {name} all custom {every} {path} id {' '.join(columns)}\n"
        f'dump_modify     {name} format "{fmt}"\n'
    )


def data_section(lines, name, by_id=True):
    """The first 7 columns of a section ("Atoms", "Velocities") of a data file, by atom id (or
    in the file's order, which is the grains' order in memory)."""
    start = lines.index(name) + 2
    rows = []
    for line in lines[start:]:
        if not line.strip():
            break
        rows.append(line.split()[:7])
    a = np.array(rows, dtype=float)
    return a[np.argsort(a[:, 0])] if by_id else a


def data_box(lines):
    """({axis: (lo, hi)}, (xy, xz, yz)) from a data file's header."""
    box, tilt = {}, (0.0, 0.0, 0.0)
    for line in lines[:30]:
        w = line.split()
        for axis in "xyz":
            if line.endswith(f"{axis}lo {axis}hi"):
                box[axis] = (float(w[0]), float(w[1]))
        if line.endswith("xy xz yz"):
            tilt = tuple(float(v) for v in w[:3])
    return box, tilt


def read_data_file(path):
    """Positions, radii, masses and box of a LIGGGHTS data file (atom_style granular)."""
    lines = path.read_text().splitlines()
    box, tilt = data_box(lines)
    a = data_section(lines, "Atoms")
    d = a[:, 2]
    return {
        "id": a[:, 0],
        "radius": 0.5 * d,
        "mass": a[:, 3] * math.pi / 6.0 * d**3,
        "x": a[:, 4],
        "y": a[:, 5],
        "z": a[:, 6],
        "lo": np.array([box[c][0] for c in "xyz"]),
        "hi": np.array([box[c][1] for c in "xyz"]),
        "tilt": tilt,
    }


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
            shift = np.array(
                [nx * length[0] + ny * xy + nz * xz, ny * length[1] + nz * yz, nz * length[2]]
            )
            sep = x[:, None, :] - (x + shift)[None, :, :]  # x_i - x_j(image), as LIGGGHTS
            rsq = (sep**2).sum(-1)
            touching = (rsq < (r[:, None] + r[None, :]) ** 2) & upper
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
        b = np.bincount(self.i, self.g * gradient * self.d[:, 1], self.n) - np.bincount(
            self.j, self.g * gradient * self.d[:, 1], self.n
        )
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


def compress(workdir, kappa, grains, polydispersity=P.POLYDISPERSITY, seed=PACKING_SEED):
    """A dilute packing of `grains` grains closed by our servo to sigma_yy = 1 at stiffness kappa
    and damped as a case's compression (2 (H0 - W) / damp + 20 t_i), written by write_data
    (full precision)."""
    case = P.CaseParameters(
        inertial_number=0.1,
        grains=grains,
        kappa=kappa,
        seed=seed,
        polydispersity=polydispersity,
    )
    positions, diameters, box = packing.dilute_packing(
        grains, case.cell_width, case.polydispersity, seed
    )
    packing.write_data_file(workdir / "dilute.data", positions, diameters, box, P.DENSITY)
    steps = P.SERVO_EVERY * math.ceil(
        (2.0 * (box[1] - box[0]) + 20.0) / case.timestep / P.SERVO_EVERY
    )
    script = (
        granular_header("dilute.data", case.youngs_modulus, case.timestep)
        + f"""
fix             servo all stress/servo target 1 mass {P.SERVO_MASS} damp 1 every {P.SERVO_EVERY}
thermo_style    custom step atoms f_servo[1] f_servo[3] f_servo[6]
thermo_modify   norm no format float %.10g
thermo          {steps // 4}
run             {steps}
thermo_style    custom step atoms
unfix           servo
write_data      packed.data
"""
    )
    _, out = run_driver(workdir, script)
    last = [r for r in thermo_rows(out) if "servo[3]" in r][-1]
    assert last["servo[3]"] == pytest.approx(1.0, abs=0.01)  # compressed to the target stress
    assert last["servo[6]"] < 1e-3 * grains  # and nearly at rest
    snapshot = read_data_file(workdir / "packed.data")
    return {
        "data": workdir / "packed.data",
        "case": case,
        "grains": snapshot,
        "network": Network(snapshot),
    }


def frozen_header(pack, dt):
    """The packing with every grain at rest and no time integration: a fixed contact network."""
    return (
        granular_header(pack["data"].name, pack["case"].youngs_modulus, dt).replace(
            NO_INTEGRATION, ""
        )
        + "velocity        all set 0 0 0\n"
    )


def copy_packing(pack, workdir):
    (workdir / pack["data"].name).write_text(pack["data"].read_text())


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
    inertia = 0.4 * snap["mass"] * snap["radius"] ** 2
    kinetic = 0.5 * (snap["mass"] * (v[:, :3] ** 2).sum(1) + inertia * (v[:, 3:] ** 2).sum(1)).sum()
    return kinetic + elastic, kinetic, elastic, (net.overlap / (4 * net.reff)).max()  # d_ij = 4 R*
