"""fix contact/torques energies: f_torques[4] stored in the springs, [5] dissipated by the
dashpots and caps, [6] gained by the springs other than by the rotation; and the SIMD kernels
bit for bit."""

import math
import re

import pytest

from helpers import (
    DT,
    GSTAR,
    NU,
    YOUNGS,
    YSTAR,
    contact,
    pressed_pair,
    run_driver,
    sheared_input,
    spin,
    thermo_rows,
    two_grains,
)


# --- energy: f_torques[4] stored in the springs, f_torques[5] dissipated since the start ---


def energy_rows(tmp_path, omega1, omega2, steps, fix_args, every, integrate, extra=""):
    """Two pressed grains, as two_grains(); with `integrate`, they turn freely under the
    torques (positions held: zero forces and velocities) and thermo shows their rotational
    kinetic energy (ke), [4] (spring), [5] (lost) and [6] (gained)."""
    script = (
        pressed_pair(tmp_path, omega1, omega2, fix_args, integrate)
        + f"""compute         rke all erotate/sphere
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
    )
    _, out = run_driver(tmp_path, script)
    return thermo_rows(out)


def rolling_constants(eta=0.0):
    _, a, force = contact()
    k = 4.0 / 3.0 * YSTAR * a**3
    inertia = 0.4 * 1.0 * 0.25  # I = 2/5 m R^2, d = 1, m = 1
    gamma = 2 * eta * math.sqrt(k * inertia / 2)  # I_eff = I / 2
    return k, gamma, inertia, a, force


def test_undamped_rolling_spring_conserves_spring_plus_kinetic_energy(driver, tmp_path):
    """Free oscillation of the relative rolling angle, omega = sqrt(2 k / I): velocity Verlet
    keeps kinetic + spring energy within O((omega dt)^2) ~ 1e-6 of its start; nothing is
    dissipated."""
    k, _, inertia, _, _ = rolling_constants()
    w = 0.01
    period = 2 * math.pi / math.sqrt(2 * k / inertia)
    steps = int(1.5 * period / DT)
    rows = energy_rows(
        tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0", steps // 60, integrate=True
    )
    e0 = 2 * 0.5 * inertia * w**2
    assert rows[0]["ke"] == pytest.approx(e0, rel=1e-12)
    assert max(r["spring"] for r in rows) > 0.9 * e0  # the spring takes it all
    for r in rows:
        assert r["lost"] == 0.0
        assert abs(r["gained"]) < 1e-12 * e0  # fixed overlap: no exchange
        assert r["ke"] + r["spring"] == pytest.approx(e0, rel=1e-5)
        assert r["spring"] == pytest.approx(r["t1y"] ** 2 / (2 * k), rel=1e-9, abs=1e-20)


def test_dashpot_dissipates_what_the_oscillation_loses(driver, tmp_path):
    """Damped at 0.3 of critical: after 1.5 periods most of the energy is gone, and [5] is the
    drop of kinetic + spring energy, to the time-integration order: Verlet gives the dashpot
    the half-step omega, which leaves a bounded O(dt) gap (measured 4.0e-4 e0 here, 2.0e-4 at
    dt / 2, 8.0e-4 at 2 dt; it does not grow with time)."""
    k, _, inertia, _, _ = rolling_constants()
    w = 0.01
    steps = int(1.5 * 2 * math.pi / math.sqrt(2 * k / inertia) / DT)
    rows = energy_rows(
        tmp_path,
        (0, w, 0),
        (0, -w, 0),
        steps,
        "twisting no damping 0.3",
        steps // 60,
        integrate=True,
    )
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
    rows = energy_rows(
        tmp_path, (0, w, 0), (0, -w, 0), steps, f"twisting no damping {eta}", steps, integrate=False
    )
    theta = 2 * w * steps * DT
    assert rows[-1]["lost"] == pytest.approx(gamma * (2 * w) ** 2 * DT * steps, rel=1e-10)
    assert rows[-1]["spring"] == pytest.approx(0.5 * k * theta**2, rel=1e-10)


@pytest.mark.parametrize("twist", [False, True])
def test_cap_dissipates_cap_torque_times_slipped_angle(driver, tmp_path, twist):
    """Turned far beyond the cap at a fixed rate: the spring holds cap^2 / (2 k) and the rest
    of the rotation slips, dissipating the cap torque times the slipped angle."""
    w, steps = 0.5, 400
    _, a, force = contact()
    if twist:
        k, cap = 16.0 / 3.0 * GSTAR * a**3, 3 * math.pi / 16 * 0.4 * a * force
        rows = energy_rows(
            tmp_path, (w, 0, 0), (0, 0, 0), steps, "rolling no damping 0", steps, integrate=False
        )
        turned = w * steps * DT
    else:
        k, cap = 4.0 / 3.0 * YSTAR * a**3, 0.4 * a * force
        rows = energy_rows(
            tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0", steps, integrate=False
        )
        turned = 2 * w * steps * DT
    assert k * turned > 3 * cap
    assert rows[-1]["spring"] == pytest.approx(cap**2 / (2 * k), rel=1e-10)
    assert rows[-1]["lost"] == pytest.approx(cap * (turned - cap / k), rel=1e-10)


def test_dissipated_energy_is_kept_across_a_restart(driver, tmp_path):
    w, steps = 0.5, 200
    spin_at_cap = "twisting no damping 0.3"
    whole = energy_rows(
        tmp_path, (0, w, 0), (0, -w, 0), 2 * steps, spin_at_cap, steps, integrate=False
    )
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
    script = (
        body
        + """variable        spring equal f_torques[4]
variable        lost equal f_torques[5]
thermo_style    custom step v_spring v_lost
thermo_modify   format float %.17g
thermo          10
run             30
"""
    )
    rows = [thermo_rows(run_driver(tmp_path, script, ranks=n)[1])[-4:] for n in (1, 2)]
    for one, two in zip(*rows):
        assert one["spring"] > 0 and one["lost"] > 0
        assert two["spring"] == pytest.approx(one["spring"], rel=1e-8)
        assert two["lost"] == pytest.approx(one["lost"], rel=1e-8)


def test_springs_gain_what_a_stiffness_change_adds_and_lose_what_an_opening_drops(driver, tmp_path):
    """A rolling spring wound to theta, then held (omega = 0) while grain 2 is pushed in by
    0.005 (k: k0 -> k1 = k0 (25/20)^1.5): [6] = (k1 - k0) theta^2 / 2 and [4] = k1 theta^2 / 2;
    pulled out of contact: [4] = 0 and [6] = -k0 theta^2 / 2, so that [4] + [5] - [6] is the
    work of the rotation, k0 theta^2 / 2, at every stage."""
    w, steps = 1e-3, 100
    energy_rows(
        tmp_path, (0, w, 0), (0, -w, 0), steps, "twisting no damping 0", steps, integrate=False
    )
    script = (
        (tmp_path / "in.test").read_text()
        + f"""{spin(1, (0, 0, 0))}
{spin(2, (0, 0, 0))}
group           pushed id 2
run             1
displace_atoms  pushed move -0.005 0 0 units box
run             1
displace_atoms  pushed move 0.05 0 0 units box
run             1
"""
    )
    rows = thermo_rows(run_driver(tmp_path, script)[1])
    wound, held, pushed, opened = rows[1], rows[3], rows[5], rows[7]
    assert [r["Step"] for r in (wound, held, pushed, opened)] == [
        steps,
        steps + 1,
        steps + 2,
        steps + 3,
    ]
    k0, _, _, _, _ = rolling_constants()
    k1 = k0 * (0.025 / 0.02) ** 1.5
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
    two_grains(tmp_path, (0, w, 0), (0, -w, 0), 1, "twisting no damping 0")  # writes the data
    data = (tmp_path / "pair.data").read_text().replace("1 atom types", "2 atom types")
    lines = data.splitlines()
    k = next(n for n, l in enumerate(lines) if l.startswith("2 1 1 "))
    lines[k] = "2 2 " + lines[k][len("2 1 ") :]
    (tmp_path / "pair.data").write_text("\n".join(lines) + "\n")
    script = (tmp_path / "in.test").read_text()
    for old, new in (
        (f"youngsModulus peratomtype {YOUNGS}", f"youngsModulus peratomtype {YOUNGS} {2 * YOUNGS}"),
        (f"poissonsRatio peratomtype {NU}", f"poissonsRatio peratomtype {NU} {NU}"),
        (
            "coefficientRestitution peratomtypepair 1 0.8",
            "coefficientRestitution peratomtypepair 2 0.8 0.8 0.8 0.8",
        ),
        (
            "coefficientFriction peratomtypepair 1 0.4",
            "coefficientFriction peratomtypepair 2 0.4 0.4 0.4 0.4",
        ),
        (
            "thermo          1\nrun             1",
            f"thermo          {steps}\n" f"run             {steps}",
        ),
    ):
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
    kernels = ["base"] + [
        k for k, flag in (("avx2", "avx2"), ("avx512", "avx512f")) if flag in flags
    ]
    outputs = {}
    for kernel in kernels:
        script = body.replace("contact/torques rolling", f"contact/torques simd {kernel} rolling")
        assert script != body
        script += (
            f"dump            d all custom 10 {kernel}.dump id x y z omegax omegay omegaz "
            "tqx tqy tqz\n"
            'dump_modify     d sort id format "%d' + " %.17g" * 9 + '"\n'
            "thermo_style    custom step ke f_torques[4] f_torques[5] f_torques[6]\n"
            "thermo_modify   format float %.17g\n"
            "thermo          10\nrun             40\n"
        )
        _, out = run_driver(tmp_path, script)
        row = re.compile(r"\s*\d+\s+\S+\s+\S+\s+\S+\s+\S+\s*$")
        rows = [ln for ln in out.splitlines() if row.match(ln)]
        assert len(rows) >= 5
        outputs[kernel] = ((tmp_path / f"{kernel}.dump").read_text(), rows)
    print(f"kernels compared: {kernels}")
    for kernel in kernels[1:]:
        assert outputs[kernel] == outputs["base"], kernel
