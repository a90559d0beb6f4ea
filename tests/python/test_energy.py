"""Energy budget of the contact law in the hard stiffness cases: with restitution 1 (no normal
damping) and no friction, grains in a closed periodic cell conserve kinetic plus Hertz elastic
energy, U = sum_c 8/15 Y* sqrt(R*) delta^(5/2) (the integral of F_n = 4/3 Y* sqrt(R*) delta^1.5).
Velocity Verlet keeps the total within O((dt / t_c)^2) of its start and does not drift; a
time step too large for the stiffness, or overlaps the force law cannot hold, would show here."""

import pytest

from dryconv.core import params as P
from helpers import compress, granular_header, run_driver, total_energy

GRAINS = 300
SNAPSHOTS = 5
# Measured here for 50 steps per contact: |E - E_0| / E_0 between 1e-4 and 3.7e-4 in the four
# cases below; the tolerance is a few times that, and the 10x larger step must do worse.
TOLERANCE = 2e-3


def run_elastic(workdir, pack, dt, steps, speed):
    header = granular_header(pack["data"].name, pack["case"].youngs_modulus, dt)
    header = header.replace(
        "coefficientRestitution peratomtypepair 1 0.8",
        "coefficientRestitution peratomtypepair 1 1.0",
    )
    header = header.replace(
        f"coefficientFriction peratomtypepair 1 {P.FRICTION}",
        "coefficientFriction peratomtypepair 1 0.0",
    )
    assert "peratomtypepair 1 1.0" in header and "peratomtypepair 1 0.0" in header
    # random velocities of std `speed` (d/t_i): 0.2 moves the contacts, 1 makes a gas of
    # collisions
    script = header + "".join(
        f"variable        v{c} atom normal(0.0,{speed},{seed})\n"
        for c, seed in (("x", 15485863), ("y", 32452843), ("z", 49979687))
    )
    script += "velocity        all set v_vx v_vy v_vz\n"
    for k in range(SNAPSHOTS):
        script += f"run             {0 if k == 0 else steps // (SNAPSHOTS - 1)}\n"
        script += f"write_data      e{k}.data\n"
    run_driver(workdir, script)
    return [
        total_energy(workdir / f"e{k}.data", pack["case"].youngs_modulus) for k in range(SNAPSHOTS)
    ]


@pytest.mark.parametrize(
    "kappa, polydispersity, speed",
    [
        (1e-2, 0.2, 0.2),  # soft grains, large overlaps
        (1e-5, 0.2, 0.2),  # stiff grains, small steps
        (1e-3, 0.4, 0.2),  # strongly polydisperse
        (1e-3, 0.2, 1.0),  # collisional: kinetic energy far above the elastic one
    ],
)
def test_elastic_grains_conserve_energy_in_the_hard_cases(tmp_path, kappa, polydispersity, speed):
    pack = compress(tmp_path, kappa, GRAINS, polydispersity)
    dt = pack["case"].timestep
    steps = int(round(20 * 50))  # 20 contact times
    energies = run_elastic(tmp_path, pack, dt, steps, speed)
    e0, k0, u0, _ = energies[0]
    assert k0 > 0 and u0 > 0
    drift = max(abs(e[0] - e0) / e0 for e in energies)
    moved = max(abs(e[1] - k0) / e0 for e in energies)
    print(
        f"kappa {kappa:g}, d +/- {polydispersity:g}, v {speed:g}: largest overlap "
        f"{max(e[3] for e in energies):.3f} d_ij, energy off by {drift:.2e}, kinetic energy "
        f"moved by {moved:.2e}"
    )
    assert moved > 10 * drift  # energy is exchanged, and the sum holds
    assert drift < TOLERANCE
    coarse = run_elastic(tmp_path, pack, 10 * dt, steps // 10, speed)
    assert max(abs(e[0] - coarse[0][0]) / coarse[0][0] for e in coarse) > drift
