"""Our driver: the triclinic workaround, the registered styles, the Hertz mapping."""

import re

import numpy as np
import pytest

from dryconv.inputs import packing
from dryconv.core import params as P
from helpers import granular_header, run_driver, thermo_rows

YOUNGS = P.liggghts_youngs_modulus(1000.0, P.POISSON)


def dense_packing(tmp_path, tilt):
    """A jittered cubic packing with overlaps (so it carries stress), orthogonal or tilt 0."""
    rng = np.random.default_rng(11)
    n = 6
    sites = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)], float)
    positions = sites + 0.5 + rng.uniform(-0.03, 0.03, sites.shape)
    diameters = rng.uniform(1.0, 1.06, len(sites))
    path = tmp_path / ("tri.data" if tilt else "ortho.data")
    packing.write_data_file(path, positions, diameters, (n, n, n), P.DENSITY)
    if not tilt:
        text = path.read_text().replace("0 0 0 xy xz yz\n", "")
        path.write_text(text)
    return path.name


def stress_and_ghosts(tmp_path, data, extra=()):
    script = (
        granular_header(data, YOUNGS, 1e-3)
        + """
compute         p all pressure thermo_temp virial
thermo_style    custom step c_p[1] c_p[2] c_p[3] c_p[4]
thermo_modify   format float %.15g
run             0
"""
    )
    _, out = run_driver(tmp_path, script, extra=extra)
    row = thermo_rows(out)[-1]
    ghosts = int(re.search(r"Nghost:\s+(\S+)", out).group(1).split(".")[0])
    return [row["p[1]"], row["p[2]"], row["p[3]"], row["p[4]"]], ghosts


def test_triclinic_box_matches_orthogonal_to_round_off(driver, tmp_path):
    ortho_p, ortho_ghosts = stress_and_ghosts(tmp_path, dense_packing(tmp_path, tilt=False))
    tri_p, tri_ghosts = stress_and_ghosts(tmp_path, dense_packing(tmp_path, tilt=True))
    assert ortho_ghosts > 0
    assert tri_ghosts == ortho_ghosts
    assert ortho_p[1] > 0.0
    np.testing.assert_allclose(tri_p, ortho_p, rtol=1e-12, atol=1e-12 * abs(ortho_p[1]))


def test_without_the_workaround_libliggghts_still_loses_ghosts(driver, tmp_path):
    """If this fails, LIGGGHTS changed: re-check whether fix_triclinic_lamda_box is needed."""
    ortho_p, ortho_ghosts = stress_and_ghosts(tmp_path, dense_packing(tmp_path, tilt=False))
    tri_p, tri_ghosts = stress_and_ghosts(
        tmp_path, dense_packing(tmp_path, tilt=True), extra=("--no-lamda-fix",)
    )
    assert tri_ghosts != ortho_ghosts
    assert tri_p[1] != pytest.approx(ortho_p[1], rel=1e-6)


@pytest.mark.parametrize("d1, d2, overlap", [(1.0, 1.0, 0.02), (0.85, 1.15, 0.01)])
def test_liggghts_normal_force_is_the_paper_hertz_law(driver, tmp_path, d1, d2, overlap):
    """Two grains at rest, pressed by `overlap`: F_n = E a^3 / d_ij with a = sqrt(R* delta)."""
    E = 1000.0
    gap = 0.5 * (d1 + d2) - overlap
    positions = np.array([[3.0, 3.0, 3.0], [3.0 + gap, 3.0, 3.0]])
    packing.write_data_file(
        tmp_path / "pair.data", positions, np.array([d1, d2]), (8, 8, 8), P.DENSITY
    )
    script = (
        granular_header("pair.data", P.liggghts_youngs_modulus(E, P.POISSON), 1e-4)
        + """
variable        f1 equal fx[1]
variable        f2 equal fx[2]
thermo_style    custom step v_f1 v_f2
thermo_modify   format float %.15g
run             0
"""
    )
    _, out = run_driver(tmp_path, script)
    row = thermo_rows(out)[-1]
    expected = P.hertz_force(E, d1, d2, overlap)
    assert -row["f1"] == pytest.approx(expected, rel=1e-10)
    assert row["f2"] == pytest.approx(expected, rel=1e-10)
