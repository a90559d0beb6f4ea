"""The derived parameters of a case: the Hertz mapping, time scales, validation."""

import math

import pytest

from dryconv.core import params as P


def test_youngs_modulus_mapping_reproduces_the_paper_hertz_law():
    # LIGGGHTS: F = 4/3 Y* sqrt(R*) delta^1.5 with Y* = Y / (2 (1 - nu^2)).
    E, nu = 1000.0, P.POISSON
    Y = P.liggghts_youngs_modulus(E, nu)
    for d1, d2, delta in [(1.0, 1.0, 0.01), (0.8, 1.2, 0.02), (1.1, 0.9, 0.005)]:
        reff = (d1 / 2) * (d2 / 2) / (d1 / 2 + d2 / 2)
        liggghts = 4.0 / 3.0 * Y / (2 * (1 - nu**2)) * math.sqrt(reff) * delta**1.5
        assert liggghts == pytest.approx(P.hertz_force(E, d1, d2, delta), rel=1e-13)


def test_paper_units_inertial_time_is_one():
    case = P.CaseParameters(inertial_number=0.03)
    assert case.shear_rate == 0.03  # I = gammadot sqrt(m / (sigma d)) with m = d = sigma = 1
    assert case.paper_modulus == pytest.approx(1000.0)
    assert P.DENSITY * math.pi / 6.0 == pytest.approx(1.0)  # a grain of diameter d has mass m


def test_contact_time_scales_as_the_hertz_law_says():
    # Linearised Hertz stiffness at fixed force goes as E^(2/3): t_c ~ E^(-1/3).
    ratio = P.contact_time(1000.0) / P.contact_time(8000.0)
    assert ratio == pytest.approx(2.0, rel=1e-12)


def test_mean_cube_diameter_of_the_uniform_distribution():
    # <d^3> for uniform d in [0.8, 1.2] by quadrature
    n = 200000
    total = sum((0.8 + 0.4 * (k + 0.5) / n) ** 3 for k in range(n)) / n
    assert P.mean_cube_diameter(0.2) == pytest.approx(total, rel=1e-9)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        (dict(inertial_number=0.0), "I must be"),
        (dict(inertial_number=-1e-2), "I must be"),
        (dict(inertial_number=1e-2, kappa=0.5), "KAPPA"),
        (dict(inertial_number=1e-2, kappa=0.0), "KAPPA"),
        (dict(inertial_number=1e-2, grains=50), "N must be"),
        (dict(inertial_number=1e-2, strain=0.0), "STRAIN"),
        (dict(inertial_number=float("nan")), "finite number"),
        (dict(inertial_number=1e-2, tau=[-1.0]), "tau must be > 0"),
    ],
)
def test_out_of_range_parameters_are_refused_with_their_name(kwargs, word):
    with pytest.raises(P.ParameterError, match=word):
        P.CaseParameters(**kwargs)
