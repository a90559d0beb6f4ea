"""Energy budget of the contact law in the hard stiffness cases: with restitution 1 (no normal
damping) and no friction, grains in a closed periodic cell conserve kinetic plus Hertz elastic
energy, U = sum_c 8/15 Y* sqrt(R*) delta^(5/2) (the integral of F_n = 4/3 Y* sqrt(R*) delta^1.5).
Velocity Verlet keeps the total within O((dt / t_c)^2) of its start and does not drift; a
time step too large for the stiffness, or overlaps the force law cannot hold, would show here."""

import math

import numpy as np
import pytest

import params as P
from conftest import granular_header, run_driver
from test_heat_physics import Network, compress, data_section, read_data_file

GRAINS = 300
SNAPSHOTS = 5
# Measured here for 50 steps per contact: |E - E_0| / E_0 <= 3e-4 (kappa 1e-2 and 1e-5);
# the tolerance is a few times that, and the 10x larger step must do worse.
TOLERANCE = 2e-3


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


def run_elastic(workdir, pack, dt, steps):
    header = granular_header(pack["data"].name, pack["case"].youngs_modulus, dt)
    header = header.replace("coefficientRestitution peratomtypepair 1 0.8",
                            "coefficientRestitution peratomtypepair 1 1.0")
    header = header.replace(f"coefficientFriction peratomtypepair 1 {P.FRICTION}",
                            "coefficientFriction peratomtypepair 1 0.0")
    assert "peratomtypepair 1 1.0" in header and "peratomtypepair 1 0.0" in header
    # random velocities, std 0.2 d/t_i: enough kinetic energy to move the contacts
    script = header + "".join(f"variable        v{c} atom normal(0.0,0.2,{seed})\n"
                              for c, seed in (("x", 15485863), ("y", 32452843), ("z", 49979687)))
    script += "velocity        all set v_vx v_vy v_vz\n"
    for k in range(SNAPSHOTS):
        script += f"run             {0 if k == 0 else steps // (SNAPSHOTS - 1)}\n"
        script += f"write_data      e{k}.data\n"
    run_driver(workdir, script)
    return [total_energy(workdir / f"e{k}.data", pack["case"].youngs_modulus)
            for k in range(SNAPSHOTS)]


@pytest.mark.parametrize("kappa", [1e-2, 1e-5])
def test_elastic_grains_conserve_energy_in_soft_and_stiff_packings(tmp_path, kappa):
    pack = compress(tmp_path, kappa, GRAINS)
    dt = pack["case"].timestep
    steps = int(round(20 * 50))   # 20 contact times
    energies = run_elastic(tmp_path, pack, dt, steps)
    e0, k0, u0, _ = energies[0]
    assert k0 > 0 and u0 > 0
    drift = max(abs(e[0] - e0) / e0 for e in energies)
    moved = max(abs(e[1] - k0) / e0 for e in energies)
    print(f"kappa {kappa:g}: largest overlap {max(e[3] for e in energies):.3f} d_ij, "
          f"energy off by {drift:.2e}, kinetic energy moved by {moved:.2e}")
    assert moved > 10 * drift                  # energy is exchanged, and the sum holds
    assert drift < TOLERANCE
    coarse = run_elastic(tmp_path, pack, 10 * dt, steps // 10)
    assert max(abs(e[0] - coarse[0][0]) / coarse[0][0] for e in coarse) > drift
