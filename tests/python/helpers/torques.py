"""Two grains in contact, spun with prescribed angular velocities (fix contact/torques)."""

import math

import numpy as np

from dryconv.core import params as P
from dryconv.inputs import packing
from helpers.driver import granular_header, run_driver, thermo_rows


# --- two grains in contact, spun (fix contact/torques) --------------------------------------------

# E, nu and the moduli of the two-grain torque tests: 1/Y* = 2 (1 - nu^2) / Y,
# 1/G* = 2 / G with G = Y / (2 (1 + nu)).
TORQUE_E = 1000.0
NU = P.POISSON
YOUNGS = P.liggghts_youngs_modulus(TORQUE_E, NU)
YSTAR = 3.0 * TORQUE_E / 16.0  # 1/Y* = 2 (1 - nu^2) / Y
GSTAR = YOUNGS / (4.0 * (1.0 + NU))  # 1/G* = 2 / G, G = Y / (2 (1 + nu))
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


def pressed_pair(tmp_path, omega1, omega2, fix_args, integrate=False):
    """The input's start: two grains pressed by OVERLAP along x (pair.data in tmp_path), fix
    contact/torques with `fix_args`, spun at omega1 and omega2. integrate: they turn freely
    under the torques, positions held (zero forces); else nothing is integrated."""
    gap = 0.5 * (D1 + D2) - OVERLAP
    positions = np.array([[3.0, 3.0, 3.0], [3.0 + gap, 3.0, 3.0]])
    packing.write_data_file(
        tmp_path / "pair.data", positions, np.array([D1, D2]), (8, 8, 8), P.DENSITY
    )
    header = granular_header("pair.data", YOUNGS, DT)
    if integrate:
        header += "fix             hold all setforce 0.0 0.0 0.0\n"
    else:
        header = header.replace("fix             integrate all nve/sphere\n", "")
    return (
        header
        + f"""
fix             torques all contact/torques {fix_args}
{spin(1, omega1)}
{spin(2, omega2)}
"""
    )


def two_grains(tmp_path, omega1, omega2, steps, fix_args, extra=""):
    script = (
        pressed_pair(tmp_path, omega1, omega2, fix_args)
        + f"""{extra}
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
    )
    _, out = run_driver(tmp_path, script)
    return thermo_rows(out)[-1]
