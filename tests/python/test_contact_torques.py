"""fix contact/torques against closed forms on two grains, across a restart, and on 1 vs 2 ranks.

Two grains pressed by a fixed overlap along x and spun with prescribed angular velocities
(no time integration, so nothing moves): in pure rolling (omega_1 = -omega_2, equal radii) and
in pure twist (spin about the normal) the contact point does not slip, so the pair style itself
exerts no torque and all of it is ours.
"""

import math
import re

import numpy as np
import pytest

import packing
import params as P
from conftest import granular_header, run_driver, thermo_rows

E = 1000.0
NU = P.POISSON
YOUNGS = P.liggghts_youngs_modulus(E, NU)
YSTAR = 3.0 * E / 16.0                       # 1/Y* = 2 (1 - nu^2) / Y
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


def test_rolling_spring_torque_is_minus_k_theta(driver, tmp_path):
    w, steps = 1e-3, 200
    row = two_grains(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0")
    _, a, _ = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    theta = 2 * w * steps * DT          # relative rotation about y, tangent to the x normal
    assert row["t1y"] == pytest.approx(-k * theta, rel=1e-10)
    assert row["t2y"] == pytest.approx(k * theta, rel=1e-10)       # equal and opposite
    assert row["contacts"] == pytest.approx(1.0)                  # one contact
    assert row["rollcap"] == 0.0                                 # elastic


def test_rolling_dashpot_adds_minus_gamma_omega(driver, tmp_path):
    w, steps, eta = 1e-3, 100, 0.3
    row = two_grains(tmp_path, (0, w, 0), (0, -w, 0), steps, f"twisting no damping {eta}")
    _, a, _ = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    inertia = 0.4 * 1.0 * 0.25           # I = 2/5 m R^2 for d = 1, m = 1
    gamma = 2 * eta * math.sqrt(k * inertia / 2)
    assert row["t1y"] == pytest.approx(-k * 2 * w * steps * DT - gamma * 2 * w, rel=1e-10)


def test_rolling_torque_saturates_at_its_cap(driver, tmp_path):
    w, steps, mu_r = 0.5, 400, 0.2
    row = two_grains(tmp_path, (0, w, 0), (0, -w, 0), steps,
                     f"twisting no damping 0.3 rolling_coefficient {mu_r}")
    _, a, force = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    assert k * 2 * w * steps * DT > 3 * mu_r * a * force           # far past the cap
    assert row["t1y"] == pytest.approx(-mu_r * a * force, rel=1e-10)  # no dashpot while sliding
    assert row["rollcap"] == pytest.approx(1.0)


def test_twisting_spring_and_cap(driver, tmp_path):
    w, steps = 1e-3, 150
    row = two_grains(tmp_path, (w, 0, 0), (0, 0, 0), steps, "rolling no damping 0")
    _, a, force = contact()
    k = 16.0 / 3.0 * GSTAR * a**3
    assert row["t1x"] == pytest.approx(-k * w * steps * DT, rel=1e-10)
    assert row["t2x"] == pytest.approx(k * w * steps * DT, rel=1e-10)
    row = two_grains(tmp_path, (2.0, 0, 0), (0, 0, 0), steps, "rolling no damping 0")
    assert k * 2.0 * steps * DT > 3 * 3 * math.pi / 16 * 0.4 * a * force
    cap = 3 * math.pi / 16 * 0.4 * a * force                         # default: 3 pi/16 mu a F_n
    assert row["t1x"] == pytest.approx(-cap, rel=1e-10)
    assert row["twistcap"] == pytest.approx(1.0)


def test_no_relative_rotation_gives_no_torque(driver, tmp_path):
    """Both grains spinning alike: their surfaces slide, so the pair's friction acts, but the
    relative rotation is zero and our fix adds nothing (same torques as without it, to the bit)."""
    omega = (0.01, 0.02, -0.03)
    with_fix = two_grains(tmp_path, omega, omega, 100, "")
    script = (tmp_path / "in.test").read_text()
    script = script.replace("fix             torques all contact/torques \n", "")
    script = "\n".join(l for l in script.splitlines() if "f_torques" not in l) + "\n"
    script = script.replace(" v_contacts v_rollcap v_twistcap", "")
    _, out = run_driver(tmp_path, script)
    without = thermo_rows(out)[-1]
    assert with_fix["t1y"] != 0.0
    for key in ("t1x", "t1y", "t2x", "t2y"):
        assert with_fix[key] == without[key]


def test_spring_returns_its_energy(driver, tmp_path):
    """Elastic and undamped: turning forward then back by the same angle leaves no torque."""
    w, steps = 1e-3, 100
    back = f"""run {steps}
{spin(1, (0, -w, 0))}
{spin(2, (0, w, 0))}"""
    row = two_grains(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0",
                     extra=back)
    assert abs(row["t1y"]) < 1e-15


def rolling_pair_script(tmp_path, steps, moving):
    """Two rolling grains; `moving` carries them along x across rank and periodic boundaries."""
    w = 1e-3
    # rolling about y (omega_1 = -omega_2) and a twist about the x normal on grain 1
    two_grains(tmp_path, (0.5 * w, w, 0), (0, -w, 0), 1, "damping 0")  # writes the data
    script = (tmp_path / "in.test").read_text()
    head = script[: script.index("variable        t1x")]
    if moving:
        head += "fix             carry all move linear 0.8 0 0\n"
    return head + f"""
variable        t1x equal tqx[1]
variable        t1y equal tqy[1]
variable        t2x equal tqx[2]
variable        t2y equal tqy[2]
variable        x1 equal x[1]
thermo_style    custom step v_t1x v_t1y v_t2x v_t2y v_x1
thermo_modify   format float %.15g
thermo          {steps // 10}
run             {steps}
""", w


def test_rolling_history_survives_a_restart(driver, tmp_path):
    steps = 200
    whole, w = rolling_pair_script(tmp_path, 2 * steps, moving=False)
    _, out = run_driver(tmp_path, whole)
    uninterrupted = thermo_rows(out)[-1]["t1y"]

    first, _ = rolling_pair_script(tmp_path, steps, moving=False)
    run_driver(tmp_path, first + "write_restart   pair.restart\n")
    header = granular_header("pair.data", YOUNGS, DT)
    header = header.replace("read_data       pair.data", "read_restart    pair.restart")
    header = header.replace("fix             integrate all nve/sphere\n", "")
    second = header + f"""
fix             torques all contact/torques damping 0
variable        t1y equal tqy[1]
thermo_style    custom step v_t1y
thermo_modify   format float %.15g
run             {steps}
"""
    _, out = run_driver(tmp_path, second)
    resumed = thermo_rows(out)[-1]["t1y"]
    _, a, _ = contact()
    assert uninterrupted == pytest.approx(-4.0 / 3.0 * YSTAR * a**3 * 2 * w * 2 * steps * DT,
                                          rel=1e-10)
    assert resumed == pytest.approx(uninterrupted, rel=1e-12)


def test_rolling_history_follows_grains_across_ranks_and_periodic_images(driver, tmp_path):
    """The pair travels 1.6 box lengths: it crosses the boundary between 2 ranks and the
    periodic boundary several times; the torque keeps growing as -k theta(t) on both."""
    steps = 10000
    script, w = rolling_pair_script(tmp_path, steps, moving=True)
    _, out1 = run_driver(tmp_path, script)
    _, out2 = run_driver(tmp_path, script.replace("units           si",
                                                  "units           si\nprocessors      2 1 1"),
                         ranks=2)
    one, two = thermo_rows(out1), thermo_rows(out2)
    _, a, _ = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    assert max(r["x1"] for r in one) - min(r["x1"] for r in one) > 4.0   # it did wrap
    k_twist = 16.0 / 3.0 * GSTAR * a**3
    for r1, r2 in zip(one, two):
        roll = -k * 2 * w * r1["Step"] * DT
        twist = -k_twist * 0.5 * w * r1["Step"] * DT
        for row in (r1, r2):
            assert row["t1y"] == pytest.approx(roll, rel=1e-9, abs=1e-18)
            assert row["t2y"] == pytest.approx(-roll, rel=1e-9, abs=1e-18)
            assert row["t1x"] == pytest.approx(twist, rel=1e-9, abs=1e-18)
            assert row["t2x"] == pytest.approx(-twist, rel=1e-9, abs=1e-18)


def test_rolling_history_keeps_its_sign_when_the_pair_is_listed_the_other_way(driver, tmp_path):
    """Sorting the grains by space at every step: once grain 2 has wrapped first, it comes
    first in memory and the pair is listed as (2, 1) instead of (1, 2) (seen with a debug print
    of the neighbour list: (1, 2) up to step 5040, both views across the periodic boundary
    then, (2, 1) from step 6300). LIGGGHTS hands over the history with the newton flags of
    history_args: the torques keep following -k theta(t) on both grains."""
    steps = 10000
    script, w = rolling_pair_script(tmp_path, steps, moving=True)
    script = script.replace("fix             carry",
                            "atom_modify     sort 1 0.5\nfix             carry")
    _, out = run_driver(tmp_path, script)
    rows = thermo_rows(out)
    _, a, _ = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    k_twist = 16.0 / 3.0 * GSTAR * a**3
    assert len(rows) == 11
    for row in rows:
        roll = -k * 2 * w * row["Step"] * DT
        twist = -k_twist * 0.5 * w * row["Step"] * DT
        assert row["t1y"] == pytest.approx(roll, rel=1e-9, abs=1e-18)
        assert row["t2y"] == pytest.approx(-roll, rel=1e-9, abs=1e-18)
        assert row["t1x"] == pytest.approx(twist, rel=1e-9, abs=1e-18)
        assert row["t2x"] == pytest.approx(-twist, rel=1e-9, abs=1e-18)


@pytest.mark.parametrize("torques, line", [
    ("none", None),
    ("rolling", "fix torques all contact/torques rolling yes twisting no"),
    ("rolling_twisting", "fix torques all contact/torques rolling yes twisting yes"),
])
def test_a_case_carries_only_the_torques_it_asks_for(tmp_path, torques, line):
    import run_case
    assert run_case.main(["--I=0.1", "--N=200", "--strain=0.2", f"--torques={torques}",
                          "--cases-dir", str(tmp_path), "--name", "c"]) == 0
    log = (tmp_path / "c" / "log.liggghts").read_text()
    executed = [l.strip() for l in log.splitlines() if l.startswith("fix torques")]
    assert executed[-1:] == ([line] if line else [])


def test_unknown_torque_switch_is_refused(tmp_path):
    import run_case
    assert run_case.main(["--I=0.1", "--torques=spin", "--cases-dir", str(tmp_path)]) == 2
    assert list(tmp_path.iterdir()) == []


def test_sheared_flow_with_torques_is_the_same_on_one_and_two_ranks(tmp_path):
    """As the test of the bare cell (test_servo_cell.py), with both torques on: any contact
    whose history is handed between ranks with a wrong sign shows up at once. Compared over the
    warm-up and over the part that starts from its restart."""
    from mechanics_summary import read_timeseries
    from test_servo_cell import run_case as run_small
    case = ["--I", "0.1", "--N", "300", "--strain", "0.1", "--seed", "3",
            "--torques", "rolling_twisting", "--warmup-strain", "0.3"]
    one, two = run_small(tmp_path, 1, case), run_small(tmp_path, 2, case)
    for name, rows in (("timeseries.prepare.dat", 20), ("timeseries.dat", 5)):
        a, b = read_timeseries(one / name), read_timeseries(two / name)
        assert len(a["strain"]) > rows
        for key in ("height", "nu", "sigma_yy", "sigma_xy", "z"):
            np.testing.assert_allclose(b[key], a[key], rtol=1e-8)


RESTART = "write_restart   prepared.restart\n"


def sheared_input(tmp_path, torques):
    """The warm-up input of a small sheared case (run once by run_case) without its final
    write_restart, with its packing in tmp_path."""
    import glob
    import run_case
    assert run_case.main(["--I=0.1", "--N=300", "--strain=0.01", f"--torques={torques}",
                          "--warmup-strain=0", "--seed=3", "--cases-dir", str(tmp_path),
                          "--name", "c"]) == 0
    prepared, = glob.glob(str(tmp_path / "prepared" / "*" / "packing.data"))
    (tmp_path / "packing.data").write_text(open(prepared).read())
    warmup = (tmp_path / "c" / "in.prepare").read_text()
    assert warmup.endswith(RESTART)
    return warmup[: -len(RESTART)]


def checkpoint_pair(tmp_path, torques):
    """The sheared input as two inputs that then run 3 steps dumping every torque: `run 3`
    then `write_restart`, and the reverse."""
    body = sheared_input(tmp_path, torques)
    restart = RESTART

    def steps(name):
        return (f"dump            tq all custom 1 {name}.dump id tqx tqy tqz\n"
                f'dump_modify     tq sort id format "%d %.17g %.17g %.17g"\n'
                "run             3\nundump          tq\n")
    return body + steps("plain") + restart, body + restart + steps("checkpointed")


def dumped_torques(path):
    """Torques of each dumped step, rows sorted by id: {step: array (N, 4)}."""
    blocks, lines = {}, path.read_text().splitlines()
    k = 0
    while k < len(lines):
        step, count = int(lines[k + 1]), int(lines[k + 3])
        start = k + 9
        blocks[step] = np.loadtxt(lines[start:start + count], ndmin=2)
        k = start + count
    return blocks


@pytest.mark.parametrize("torques", ["rolling", "rolling_twisting"])
def test_writing_a_restart_leaves_the_torques_alone(driver, tmp_path, torques):
    """A spring that slid at its cap in the last step sits on the cap to round-off, and writing
    a restart moves the grains by an ulp (x -> lamda -> x). The run's setup must not decide
    sliding (dashpot on or off) by that last bit."""
    plain, checkpointed = checkpoint_pair(tmp_path, torques)
    run_driver(tmp_path, plain)
    run_driver(tmp_path, checkpointed)
    a = dumped_torques(tmp_path / "plain.dump")
    b = dumped_torques(tmp_path / "checkpointed.dump")
    assert sorted(a) == sorted(b) and len(a) == 4      # the setup, then 3 steps
    for step in a:
        assert a[step].shape == (300, 4)
        scale = np.abs(a[step][:, 1:]).max()
        np.testing.assert_allclose(b[step][:, 1:], a[step][:, 1:], rtol=0, atol=1e-11 * scale)


# --- energy: f_torques[4] stored in the springs, f_torques[5] dissipated since the start ---

def energy_rows(tmp_path, omega1, omega2, steps, fix_args, every, integrate, extra=""):
    """Two pressed grains, as two_grains(); with `integrate`, they turn freely under the
    torques (positions held: zero forces and velocities) and thermo shows their rotational
    kinetic energy (ke), [4] (spring), [5] (lost) and [6] (gained)."""
    gap = 0.5 * (D1 + D2) - OVERLAP
    positions = np.array([[3.0, 3.0, 3.0], [3.0 + gap, 3.0, 3.0]])
    packing.write_data_file(tmp_path / "pair.data", positions, np.array([D1, D2]), (8, 8, 8),
                            P.DENSITY)
    header = granular_header("pair.data", YOUNGS, DT)
    if integrate:
        header += "fix             hold all setforce 0.0 0.0 0.0\n"
    else:
        header = header.replace("fix             integrate all nve/sphere\n", "")
    script = header + f"""
fix             torques all contact/torques {fix_args}
{spin(1, omega1)}
{spin(2, omega2)}
compute         rke all erotate/sphere
variable        ke equal c_rke
variable        spring equal f_torques[4]
variable        lost equal f_torques[5]
variable        gained equal f_torques[6]
variable        t1y equal tqy[1]
thermo_style    custom step v_ke v_spring v_lost v_gained v_t1y
thermo_modify   format float %.17g
thermo          {every}
{extra}run             {steps}
"""
    _, out = run_driver(tmp_path, script)
    return thermo_rows(out)


def rolling_constants(eta=0.0):
    _, a, force = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    inertia = 0.4 * 1.0 * 0.25                      # I = 2/5 m R^2, d = 1, m = 1
    gamma = 2 * eta * math.sqrt(k * inertia / 2)    # I_eff = I / 2
    return k, gamma, inertia, a, force


def test_undamped_rolling_spring_conserves_spring_plus_kinetic_energy(driver, tmp_path):
    """Free oscillation of the relative rolling angle, omega = sqrt(2 k / I): velocity Verlet
    keeps kinetic + spring energy within O((omega dt)^2) ~ 1e-6 of its start; nothing is
    dissipated."""
    k, _, inertia, _, _ = rolling_constants()
    w = 0.01
    period = 2 * math.pi / math.sqrt(2 * k / inertia)
    steps = int(1.5 * period / DT)
    rows = energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0",
                       steps // 60, integrate=True)
    e0 = 2 * 0.5 * inertia * w**2
    assert rows[0]["ke"] == pytest.approx(e0, rel=1e-12)
    assert max(r["spring"] for r in rows) > 0.9 * e0          # the spring takes it all
    for r in rows:
        assert r["lost"] == 0.0
        assert abs(r["gained"]) < 1e-12 * e0              # fixed overlap: no exchange
        assert r["ke"] + r["spring"] == pytest.approx(e0, rel=1e-5)
        assert r["spring"] == pytest.approx(r["t1y"]**2 / (2 * k), rel=1e-9, abs=1e-20)


def test_dashpot_dissipates_what_the_oscillation_loses(driver, tmp_path):
    """Damped at 0.3 of critical: after 1.5 periods most of the energy is gone, and [5] is the
    drop of kinetic + spring energy, to the time-integration order: Verlet gives the dashpot
    the half-step omega, which leaves a bounded O(dt) gap (measured 4.0e-4 e0 here, 2.0e-4 at
    dt / 2, 8.0e-4 at 2 dt; it does not grow with time)."""
    k, _, inertia, _, _ = rolling_constants()
    w = 0.01
    steps = int(1.5 * 2 * math.pi / math.sqrt(2 * k / inertia) / DT)
    rows = energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0.3",
                       steps // 60, integrate=True)
    e0 = 2 * 0.5 * inertia * w**2
    assert rows[-1]["lost"] > 0.9 * e0
    for r in rows:
        drop = e0 - r["ke"] - r["spring"]
        assert r["lost"] == pytest.approx(drop, rel=0, abs=1e-3 * e0)


def test_dashpot_dissipation_at_a_prescribed_rate(driver, tmp_path):
    """Grains spun at fixed rates (no integration): exactly gamma (2w)^2 dt per step, and the
    spring holds k theta^2 / 2."""
    eta, w, steps = 0.3, 1e-3, 100
    k, gamma, _, _, _ = rolling_constants(eta)
    rows = energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, f"twisting no damping {eta}",
                       steps, integrate=False)
    theta = 2 * w * steps * DT
    assert rows[-1]["lost"] == pytest.approx(gamma * (2 * w)**2 * DT * steps, rel=1e-10)
    assert rows[-1]["spring"] == pytest.approx(0.5 * k * theta**2, rel=1e-10)


@pytest.mark.parametrize("twist", [False, True])
def test_cap_dissipates_cap_torque_times_slipped_angle(driver, tmp_path, twist):
    """Turned far beyond the cap at a fixed rate: the spring holds cap^2 / (2 k) and the rest
    of the rotation slips, dissipating the cap torque times the slipped angle."""
    w, steps = 0.5, 400
    _, a, force = contact()
    if twist:
        k, cap = 16.0 / 3.0 * GSTAR * a**3, 3 * math.pi / 16 * 0.4 * a * force
        rows = energy_rows(tmp_path, (w, 0, 0), (0, 0, 0), steps, "rolling no damping 0",
                           steps, integrate=False)
        turned = w * steps * DT
    else:
        k, cap = 4.0 / 3.0 * YSTAR * a**3, 0.4 * a * force
        rows = energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0",
                           steps, integrate=False)
        turned = 2 * w * steps * DT
    assert k * turned > 3 * cap
    assert rows[-1]["spring"] == pytest.approx(cap**2 / (2 * k), rel=1e-10)
    assert rows[-1]["lost"] == pytest.approx(cap * (turned - cap / k), rel=1e-10)


def test_dissipated_energy_is_kept_across_a_restart(driver, tmp_path):
    w, steps = 0.5, 200
    spin_at_cap = "twisting no damping 0.3"
    whole = energy_rows(tmp_path, (0, w, 0), (0, -w, 0), 2 * steps, spin_at_cap, steps,
                        integrate=False)
    energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, spin_at_cap, steps, integrate=False)
    script = (tmp_path / "in.test").read_text() + "write_restart   pair.restart\n"
    run_driver(tmp_path, script)
    resumed = script.replace("read_data       pair.data", "read_restart    pair.restart")
    resumed = resumed[: resumed.index("write_restart")]
    # the restart holds the spins: set them again only to keep the same input
    _, out = run_driver(tmp_path, resumed)
    second = thermo_rows(out)
    first_half = whole[1]["lost"]
    assert 0 < first_half < whole[-1]["lost"]
    assert second[0]["lost"] == pytest.approx(first_half, rel=1e-12)
    assert second[-1]["lost"] == pytest.approx(whole[-1]["lost"], rel=1e-12)


def test_spring_energies_are_the_same_on_one_and_two_ranks(tmp_path):
    """300 sheared grains: [4] and [5] summed over 2 ranks (contacts across the rank boundary
    seen from both sides, counted once) equal the 1-rank values."""
    body = sheared_input(tmp_path, "rolling_twisting")
    script = body + """variable        spring equal f_torques[4]
variable        lost equal f_torques[5]
thermo_style    custom step v_spring v_lost
thermo_modify   format float %.17g
thermo          10
run             30
"""
    rows = [thermo_rows(run_driver(tmp_path, script, ranks=n)[1])[-4:] for n in (1, 2)]
    for one, two in zip(*rows):
        assert one["spring"] > 0 and one["lost"] > 0
        assert two["spring"] == pytest.approx(one["spring"], rel=1e-8)
        assert two["lost"] == pytest.approx(one["lost"], rel=1e-8)


def test_springs_gain_what_a_stiffness_change_adds_and_lose_what_an_opening_drops(driver,
                                                                                  tmp_path):
    """A rolling spring wound to theta, then held (omega = 0) while grain 2 is pushed in by
    0.005 (k: k0 -> k1 = k0 (25/20)^1.5): [6] = (k1 - k0) theta^2 / 2 and [4] = k1 theta^2 / 2;
    pulled out of contact: [4] = 0 and [6] = -k0 theta^2 / 2, so that [4] + [5] - [6] is the
    work of the rotation, k0 theta^2 / 2, at every stage."""
    w, steps = 1e-3, 100
    energy_rows(tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0", steps,
                integrate=False)
    script = (tmp_path / "in.test").read_text() + f"""{spin(1, (0, 0, 0))}
{spin(2, (0, 0, 0))}
group           pushed id 2
run             1
displace_atoms  pushed move -0.005 0 0 units box
run             1
displace_atoms  pushed move 0.05 0 0 units box
run             1
"""
    rows = thermo_rows(run_driver(tmp_path, script)[1])
    wound, held, pushed, opened = rows[1], rows[3], rows[5], rows[7]
    assert [r["Step"] for r in (wound, held, pushed, opened)] == [steps, steps + 1,
                                                                   steps + 2, steps + 3]
    k0, _, _, _, _ = rolling_constants()
    k1 = k0 * (0.025 / 0.02)**1.5
    theta = 2 * w * steps * DT
    work = 0.5 * k0 * theta**2
    for r in (wound, held):
        assert r["spring"] == pytest.approx(work, rel=1e-10)
        assert abs(r["gained"]) < 1e-12 * work
    assert pushed["spring"] == pytest.approx(0.5 * k1 * theta**2, rel=1e-10)
    assert pushed["gained"] == pytest.approx(0.5 * (k1 - k0) * theta**2, rel=1e-9)
    assert opened["spring"] == 0.0
    assert opened["gained"] == pytest.approx(-work, rel=1e-9)
    for r in (wound, held, pushed, opened):
        assert r["lost"] == 0.0
        assert r["spring"] + r["lost"] - r["gained"] == pytest.approx(work, rel=1e-9)


def test_two_grain_types_use_their_pair_constants(driver, tmp_path):
    """Grain 2 of a second type, twice as stiff: the spring has the Y* of the pair (the
    fix's table of type pairs, not the first entry)."""
    w, steps = 1e-3, 200
    two_grains(tmp_path, (0, w, 0), (0, -w, 0), 1, "twisting no damping 0")   # writes the data
    data = (tmp_path / "pair.data").read_text().replace("1 atom types", "2 atom types")
    lines = data.splitlines()
    k = next(n for n, l in enumerate(lines) if l.startswith("2 1 1 "))
    lines[k] = "2 2 " + lines[k][len("2 1 "):]
    (tmp_path / "pair.data").write_text("\n".join(lines) + "\n")
    script = (tmp_path / "in.test").read_text()
    for old, new in ((f"youngsModulus peratomtype {YOUNGS}",
                      f"youngsModulus peratomtype {YOUNGS} {2 * YOUNGS}"),
                     (f"poissonsRatio peratomtype {NU}", f"poissonsRatio peratomtype {NU} {NU}"),
                     ("coefficientRestitution peratomtypepair 1 0.8",
                      "coefficientRestitution peratomtypepair 2 0.8 0.8 0.8 0.8"),
                     ("coefficientFriction peratomtypepair 1 0.4",
                      "coefficientFriction peratomtypepair 2 0.4 0.4 0.4 0.4"),
                     ("thermo          1\nrun             1", f"thermo          {steps}\n"
                                                           f"run             {steps}")):
        assert old in script
        script = script.replace(old, new)
    row = thermo_rows(run_driver(tmp_path, script)[1])[-1]
    ystar = 1.0 / ((1 - NU**2) / YOUNGS + (1 - NU**2) / (2 * YOUNGS))
    _, a, _ = contact()
    assert row["t1y"] == pytest.approx(-4.0 / 3.0 * ystar * a**3 * 2 * w * steps * DT, rel=1e-10)


def cpu_flags():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    return set()


@pytest.mark.parametrize("torques", ["rolling", "rolling_twisting"])
def test_every_simd_kernel_gives_the_same_bits(driver, tmp_path, torques):
    """The kernel of the springs is built for plain SSE2, AVX2 and AVX-512 and the fix picks
    the widest this CPU has; the three do the same operations in each lane (no FMA contraction),
    so 300 sheared grains over 40 steps must give the same positions, spins, torques and
    energies [4]-[6] to the last bit with each kernel this machine can run (`simd`)."""
    body = sheared_input(tmp_path, torques)
    flags = cpu_flags()
    kernels = ["base"] + [k for k, flag in (("avx2", "avx2"), ("avx512", "avx512f"))
                          if flag in flags]
    outputs = {}
    for kernel in kernels:
        script = body.replace("contact/torques rolling", f"contact/torques simd {kernel} rolling")
        assert script != body
        script += (f"dump            d all custom 10 {kernel}.dump id x y z omegax omegay omegaz "
                   "tqx tqy tqz\n"
                   'dump_modify     d sort id format "%d' + ' %.17g' * 9 + '"\n'
                   "thermo_style    custom step ke f_torques[4] f_torques[5] f_torques[6]\n"
                   'thermo_modify   format float %.17g\n'
                   "thermo          10\nrun             40\n")
        _, out = run_driver(tmp_path, script)
        rows = [l for l in out.splitlines() if re.match(r"\s*\d+\s+\S+\s+\S+\s+\S+\s+\S+\s*$", l)]
        assert len(rows) >= 5
        outputs[kernel] = ((tmp_path / f"{kernel}.dump").read_text(), rows)
    print(f"kernels compared: {kernels}")
    for kernel in kernels[1:]:
        assert outputs[kernel] == outputs["base"], kernel
