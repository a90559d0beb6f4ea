"""The conductivity law's self-diffusion D*(kappa, I, L) (dryconv/studies/conductivity_law/
forms.py): against its limits in the cell's width and in kappa, the vortex cut-off's sharpness,
the powers the fit frees where the cells allow them, and the stiffness study's D*."""

import math

import numpy as np
import pytest

from dryconv.studies.conductivity_law import fit, forms
from helpers.law import TRUTH


def test_the_diffusivity_tends_to_the_unbounded_flow_and_to_the_cell_width():
    d_loc, c_d, l_0, p, r, s, m, n = diff = TRUTH["diffusivity"]
    inertial = np.array([3e-3, 1e-2, 3e-2, 1e-1])
    vortex = l_0 * (inertial / forms.I_REF) ** (-p)
    # L -> inf: D*_inf = D_loc + c_D (l(I) / d)^m, the value at L = inf exactly
    unbounded = d_loc + c_d * vortex**m
    assert np.allclose(forms.diffusivity(1e-3, inertial, math.inf, diff), unbounded, rtol=1e-15)
    assert np.allclose(forms.diffusivity(1e-3, inertial, 1e12, diff), unbounded, rtol=1e-9)
    # l -> inf (vortices larger than any cell): D* = D_loc + c_D (L / d)^m, a power m of L
    width = np.array([12.2, 16.6, 26.3])
    huge = (d_loc, c_d, 1e15, p, r, s, m, n)
    got = forms.diffusivity(1e-3, 1e-2, width, huge)
    assert np.allclose(got, d_loc + c_d * width**m, rtol=1e-12)
    assert np.allclose(np.diff(np.log(got - d_loc)) / np.diff(np.log(width)), m, rtol=1e-10)
    # between, l_eff = l L / (l + L): below both lengths, above half the smaller
    l_eff = forms.vortex_size(1e-3, inertial, 16.6, l_0, p, r)
    assert np.allclose(l_eff, vortex * 16.6 / (vortex + 16.6), rtol=1e-14)
    assert np.all(l_eff < np.minimum(vortex, 16.6)) and np.all(l_eff > np.minimum(vortex, 16.6) / 2)


def test_without_the_powers_of_kappa_the_diffusivity_is_the_kappa_free_form_exactly():
    """r = s_loc = 0: D_loc + c_D (1 / (l_0 (I / 0.01)^(-p)) + 1 / L)^(-1) at every kappa, the form
    fitted at kappa = 1e-3 alone before; at kappa = KAPPA_REF it is that form for any r, s."""
    d_loc, c_d, l_0, p, r, s, m, n = TRUTH["diffusivity"]
    inertial, width = np.array([3e-3, 1e-2, 3e-2, 1e-1]), np.array([12.2, 16.6, 26.3, 60.0])
    kappa_free = d_loc + c_d * (1 / (1 / (l_0 * (inertial / 1e-2) ** (-p)) + 1 / width)) ** m
    for kappa in (1e-6, 1e-4, 1e-3, 1e-2):
        got = forms.diffusivity(kappa, inertial, width, (d_loc, c_d, l_0, p, 0.0, 0.0, m, n))
        assert np.array_equal(got, kappa_free), kappa
    at_ref = forms.diffusivity(forms.KAPPA_REF, inertial, width, TRUTH["diffusivity"])
    assert np.allclose(at_ref, kappa_free, rtol=1e-15)
    # and kappa scales the vortex size by kappa^r and the local walk by kappa^s
    soft = forms.diffusivity(1e-5, inertial, math.inf, TRUTH["diffusivity"])
    expected = d_loc * 1e-2**s + c_d * (l_0 * (inertial / 1e-2) ** (-p) * 1e-2**r) ** m
    assert np.allclose(soft, expected, rtol=1e-13)


def test_m_1_is_the_former_diffusivity_exactly_and_m_2_the_square_of_the_vortex_size():
    """m = 1: D_loc (kappa / 1e-3)^s_loc + c_D l_eff / d, Kharel & Rognon's D ~ l d gammadot,
    bit for bit the form before m was fitted; m = 2: c_D (l_eff / d)^2, D ~ l^2 gammadot."""
    d_loc, c_d, l_0, p, r, s, _, _ = TRUTH["diffusivity"]
    kappa = np.array([1e-6, 1e-5, 1e-4, 1e-3])[:, None]
    inertial, width = np.array([3e-3, 1e-2, 3e-2, 1e-1]), np.array([12.2, 16.6, 26.3, math.inf])
    l_eff = 1.0 / (1.0 / (l_0 * (inertial / 1e-2) ** (-p) * (kappa / 1e-3) ** r) + 1.0 / width)
    local = d_loc * (kappa / 1e-3) ** s
    former = local + c_d * l_eff
    got = forms.diffusivity(kappa, inertial, width, (d_loc, c_d, l_0, p, r, s, 1.0, 1.0))
    assert np.array_equal(got, former)
    got = forms.diffusivity(kappa, inertial, width, (d_loc, c_d, l_0, p, r, s, 2.0, 1.0))
    assert np.allclose(got, local + c_d * l_eff**2, rtol=1e-14)
    assert not np.allclose(got, former, rtol=1e-2)


def noiseless_cells(truth, widths):
    """D* from the law at `truth` (10 % errors) at two kappa, four I and the given widths."""
    return [
        dict(kappa=kappa, I=inertial, L=width, D=d, D_err=0.1 * d)
        for kappa in (1e-4, 1e-3)
        for inertial in (3e-3, 1e-2, 3e-2, 1e-1)
        for width in widths
        for d in [float(forms.diffusivity(kappa, inertial, width, truth))]
    ]


def fitted_on(cases, name):
    """Whether the diffusivity's fit frees `name` on these cases."""
    free = fit.free_parameters(
        "diffusivity",
        *([c[k] for c in cases] for k in ("kappa", "I")),
        [1.0] * len(cases),
        [c["L"] for c in cases],
    )
    return free[forms.names("diffusivity").index(name)]


def test_the_power_of_the_vortex_term_is_measured_where_the_cells_have_three_widths():
    """Noiseless D* of m = 1.7 in cells of three widths: the fit gives m back, m held at 1 (the
    former form) leaves chi2 far above 0, and with two widths m is not fitted."""
    cases = noiseless_cells(TRUTH["diffusivity"], (12.2, 16.6, 26.3))
    free = fit.fit_part("diffusivity", cases)
    m = forms.names("diffusivity").index("m")
    assert free.free[m] and free.params[m] == pytest.approx(1.7, rel=1e-6), free.params
    assert free.chi2 < 1e-12
    former = fit.fit_part("diffusivity", cases, held=(("m", 1.0),))
    assert former.chi2 > 1.0, former.chi2
    assert not fitted_on([c for c in cases if c["L"] != 26.3], "m")


def test_the_cut_off_is_harmonic_at_n_1_and_tends_to_the_smaller_length_as_n_grows():
    """l_eff = (l^(-n) + L^(-n))^(-1/n): l L / (l + L) bit for bit at n = 1 (the form fitted
    before n was), min(l, L) as n -> inf, between the two for any n >= 1, and l or L alone
    where the other is infinite."""
    d_loc, c_d, l_0, p, r, s, m, _ = TRUTH["diffusivity"]
    inertial = np.array([3e-3, 1e-2, 3e-2, 1e-1])
    vortex = l_0 * (inertial / forms.I_REF) ** (-p)
    harmonic = 1.0 / (1.0 / vortex + 1.0 / 16.6)
    assert np.array_equal(forms.vortex_size(1e-3, inertial, 16.6, l_0, p, r, 1.0), harmonic)
    smaller = np.minimum(vortex, 16.6)
    sharp = forms.vortex_size(1e-3, inertial, 16.6, l_0, p, r, 200.0)
    assert np.allclose(sharp, smaller, rtol=2**0.5 / 200) and np.all(sharp <= smaller)
    for n in (1.5, 3.0, 8.0):
        l_eff = forms.vortex_size(1e-3, inertial, 16.6, l_0, p, r, n)
        assert np.all(l_eff >= harmonic) and np.all(l_eff <= smaller)
        assert np.allclose(forms.vortex_size(1e-3, inertial, math.inf, l_0, p, r, n), vortex)
        assert forms.vortex_size(1e-3, 1e-2, 16.6, 1e300, p, r, n) == pytest.approx(16.6)
    # n <= 0 would be a smooth maximum, no cut-off: refused as nan, which a fit's step refuses
    for n in (0.0, -2.0):
        assert np.isnan(forms.vortex_size(1e-3, inertial, 16.6, l_0, p, r, n)).all()
    # so D* levels off at D_loc + c_D l^m past L = l, the sharper the larger n
    width = np.array([0.5, 1.0, 2.0, 4.0]) * vortex[1]
    plateau = d_loc + c_d * vortex[1] ** m
    for n, below in ((1.0, 0.45), (6.0, 0.95)):
        got = forms.diffusivity(1e-3, 1e-2, width, (d_loc, c_d, l_0, p, r, s, m, n))
        assert got[-1] / plateau > below and np.all(np.diff(got) > 0)


def test_the_plateau_is_measured_where_the_cells_have_four_widths():
    """Noiseless D* with a sharp cut-off (n_cut = 5) in cells of four widths around the vortex
    size: the fit gives n_cut back; the harmonic form (n_cut held at 1) leaves chi2 far above 0;
    with three widths n_cut is held at 1."""
    truth = TRUTH["diffusivity"].copy()
    truth[-1] = 5.0
    cases = noiseless_cells(truth, (8.0, 12.2, 16.6, 26.3))
    n = forms.names("diffusivity").index("n_cut")
    free = fit.fit_part("diffusivity", cases)
    assert free.free[n] and free.params[n] == pytest.approx(5.0, rel=1e-5), free.params
    harmonic = fit.fit_part("diffusivity", cases, held=(("n_cut", 1.0),))
    assert harmonic.chi2 > 1.0, harmonic.chi2
    assert not fitted_on([c for c in cases if c["L"] != 8.0], "n_cut")


# D* +/- error of most finished cases at kappa <= 1e-3 (summary.json of cases/, the campaign
# and the stiffness and sizes studies; one seed per row): (kappa, I, L / d, D*, error).
MEASURED = [
    (1e-3, 3e-3, 16.6, 0.775, 0.152),
    (1e-6, 1e-2, 16.6, 0.0575, 0.0046),
    (1e-5, 1e-2, 16.6, 0.067, 0.0065),
    (1e-4, 1e-2, 16.6, 0.147, 0.052),
    (1e-3, 1e-2, 12.2, 0.252, 0.059),
    (1e-3, 1e-2, 12.2, 0.305, 0.064),
    (1e-3, 1e-2, 16.6, 0.514, 0.114),
    (1e-3, 1e-2, 16.6, 0.315, 0.065),
    (1e-3, 1e-2, 20.9, 0.886, 0.218),
    (1e-3, 1e-2, 26.3, 0.796, 0.216),
    (1e-3, 1e-2, 33.1, 0.583, 0.113),
    (1e-3, 3e-2, 12.2, 0.127, 0.0144),
    (1e-3, 3e-2, 16.6, 0.122, 0.017),
    (1e-3, 3e-2, 20.9, 0.154, 0.023),
    (1e-6, 1e-1, 16.6, 0.0485, 0.0024),
    (1e-5, 1e-1, 16.6, 0.0532, 0.0021),
    (1e-4, 1e-1, 16.6, 0.0574, 0.0027),
    (1e-3, 1e-1, 12.2, 0.0664, 0.0035),
    (1e-3, 1e-1, 16.6, 0.0698, 0.0038),
    (1e-3, 1e-1, 20.9, 0.067, 0.0021),
    (1e-3, 1e-1, 26.3, 0.0664, 0.0012),
]


def test_the_fitted_diffusivity_follows_the_stiffness_study_where_the_kappa_free_form_cannot():
    """At I = 1e-2 D* falls about eightfold from kappa = 1e-3 to 1e-6, at I = 0.1 by a quarter:
    a D* without kappa gives one value per (I, L) and misses the soft grains by 85 %."""
    keys = ("kappa", "I", "L", "D", "D_err")
    cases = [dict(zip(keys, row)) for row in MEASURED]
    fitted = fit.fit_part("diffusivity", cases)
    assert fitted.free.all() and fitted.chi2_per_dof < 2.5
    kappa, inertial, width = (np.array([c[k] for c in cases]) for k in keys[:3])
    law = forms.diffusivity(kappa, inertial, width, fitted.params)
    pulls = (np.array([c["D"] for c in cases]) - law) / np.array([c["D_err"] for c in cases])
    assert np.all(np.abs(pulls) < 2.5), pulls
    d_star = forms.diffusivity(
        np.array([1e-6, 1e-3]), np.array([[1e-2], [1e-1]]), 16.6, fitted.params
    )
    assert d_star[0, 1] / d_star[0, 0] > 5 and d_star[1, 1] / d_star[1, 0] < 1.6
    # the kappa-free form, fitted at kappa = 1e-3 as before, misses the soft grains
    stiff = [c for c in cases if c["kappa"] == 1e-3]
    kappa_free = fit.fit_part("diffusivity", stiff, held=(("r", 0.0), ("s_loc", 0.0))).params
    soft = [c for c in cases if c["kappa"] < 1e-4 and c["I"] == 1e-2]
    for c in soft:
        missed = forms.diffusivity(c["kappa"], c["I"], c["L"], kappa_free) - c["D"]
        assert missed > 5 * c["D_err"], (c, missed)


def test_the_diffusivity_grows_with_the_cell_where_the_vortices_are_large_only():
    """The old closure D_0 (I / 0.01)^(-alpha) had no cell: the same D* at every width."""
    diff = TRUTH["diffusivity"]

    def growth(inertial):
        return forms.diffusivity(1e-3, inertial, 26.3, diff) / forms.diffusivity(
            1e-3, inertial, 12.2, diff
        )

    assert growth(3e-3) > growth(1e-2) > 1.2
    assert 1.0 < growth(1e-1) < 1.01
    law_small, law_large = (forms.law(1e-3, 1e-2, 1e5, TRUTH, w) for w in (12.2, 26.3))
    assert law_large["k_conv"] / law_small["k_conv"] == pytest.approx(growth(1e-2), rel=1e-12)
