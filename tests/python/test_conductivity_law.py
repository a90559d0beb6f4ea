"""The conductivity law (dryconv/studies/conductivity_law/): its relaxation form against its
limits and against the Laplace transform it is derived from, the self-diffusion D*(kappa, I, L)
against its limits in the cell's width and in kappa, against the stiffness study's D*, the
weighted least squares against data of known parameters, and the command on fabricated cases."""

import math

import numpy as np
import pytest

from dryconv.studies.conductivity_law import fit, forms
from helpers.law import TRUTH


def test_the_relaxation_gives_the_identity_at_large_tau_and_its_power_law_at_small_tau():
    tau_star, q = 0.3, 0.57
    # tau -> inf: R -> 1, approached as 1 - q tau_* / tau
    assert abs(forms.relaxation(1e12, tau_star, q) - 1.0) < 1e-11
    tau = 1e8
    assert (1.0 - forms.relaxation(tau, tau_star, q)) * tau / (q * tau_star) == pytest.approx(
        1.0, rel=1e-6
    )
    # so the closed law's convection becomes the identity (6 nu / pi) D* I tau
    params = {part: TRUTH[part] for part in TRUTH}
    law = forms.law(1e-3, 1e-2, 1e12, params, 16.6)
    identity = forms.identity_convection(1e12, 1e-2, law["nu"], law["D_star"])
    assert law["k_conv"] / identity == pytest.approx(1.0, abs=1e-9)
    # tau -> 0: R -> (tau / tau_*)^q, of logarithmic slope q
    small = np.array([1e-10, 1e-9]) * tau_star
    assert forms.relaxation(small, tau_star, q) / (small / tau_star) ** q == pytest.approx(
        1.0, abs=1e-8
    )
    slope = np.diff(np.log(forms.relaxation(small, tau_star, q))) / np.diff(np.log(small))
    assert slope[0] == pytest.approx(q, rel=1e-8)
    # q = 1 is the exponential correlation: tau / (tau + tau_*)
    tau = np.logspace(-3, 3, 7)
    assert np.allclose(forms.relaxation(tau, tau_star, 1.0), tau / (tau + tau_star), rtol=1e-14)


@pytest.mark.parametrize("q", [0.4, 0.57, 1.0])
def test_the_relaxation_is_the_laplace_transform_of_the_gamma_velocity_correlation(q):
    """int C(s) exp(-s/t_r) ds / int C(s) ds with C ~ s^(q-1) exp(-s/t_v), by quadrature
    (s = t_v w^(1/q) takes the singularity away), against (1 + t_v / t_r)^(-q)."""
    t_v = 1.0
    w = np.linspace(0.0, 60.0**q, 400001)

    def integral(rate):  # int_0^inf s^(q-1) exp(-rate s) ds / q, as a sum in w
        values = np.exp(-rate * t_v * w ** (1.0 / q))
        return ((values[1:] + values[:-1]) / 2 * np.diff(w)).sum()

    for t_r in (0.05, 1.0, 20.0):
        laplace = integral(1 / t_v + 1 / t_r) / integral(1 / t_v)
        assert laplace == pytest.approx(forms.relaxation(t_r, t_v, q), rel=1e-4)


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


def test_the_conduction_rises_from_its_quasi_static_value_by_delta():
    c_0, c_k, delta = TRUTH["conduction"][:3]
    nu, z = forms.NU_REF, 5.0
    hertz = 2 * math.pi ** (-2 / 3) * (nu * z) ** (2 / 3) * 1e-3 ** (1 / 3)
    base = forms.conduction(1e-3, 1e-2, 1e-12, nu, z, TRUTH["conduction"])
    assert base == pytest.approx(c_0 * (1 - c_k) * hertz, rel=1e-9)
    frozen = forms.conduction(1e-3, 1e-2, 1e15, nu, z, TRUTH["conduction"])
    assert frozen / base == pytest.approx(1 + delta, rel=1e-9)
    # the former form: k_0 (1 - c_I I) at kappa = 1e-3, nu = 0.62, the same rise, kappa^b
    power = TRUTH["conduction_power"]
    base = forms.power_conduction(1e-3, 1e-2, 1e-12, nu, z, power)
    assert base == pytest.approx(power[0] * (1 - power[3] * 1e-2), rel=1e-9)
    frozen = forms.power_conduction(1e-3, 1e-2, 1e15, nu, z, power)
    assert frozen / base == pytest.approx(1 + power[4], rel=1e-9)
    stiff = forms.power_conduction(1e-2, 1e-2, 1e-12, nu, 2 * z, power)
    assert stiff / base == pytest.approx(10 ** power[1], rel=1e-9)


def test_at_fixed_nu_z_the_conduction_goes_as_kappa_to_one_third_times_its_closure():
    """k_cond / [C_0 (1 - c_k kappa'^(1/3))] = 2 pi^(-2/3) (nu z)^(2/3) kappa^(1/3) [tau factor]:
    kappa^(1/3) exactly at fixed nu z (c_k = 0: k_cond itself), the product nu z alone, and
    the stiffness study's estimate (grid_cases.hertz_closure) as the scale."""
    from dryconv.studies.grid_cases import hertz_closure

    cond = TRUTH["conduction"]
    kappa = np.array([1e-6, 1e-5, 1e-4, 1e-3, 1e-2])
    closure = cond[0] * (1 - cond[1] * (kappa / 1e-3) ** (1 / 3))
    for tau in (1e-3, 1.0, 1e5):
        k = forms.conduction(kappa, 3e-2, tau, 0.6, 4.0, cond) / closure
        assert np.allclose(k / kappa ** (1 / 3), k[0] / kappa[0] ** (1 / 3), rtol=1e-12)
    no_fall = np.array([cond[0], 0.0, *cond[2:]])
    k = forms.conduction(kappa, 3e-2, 10.0, 0.6, 4.0, no_fall)
    assert np.allclose(k[1:] / k[:-1], 10 ** (1 / 3), rtol=1e-12)
    # only nu z enters: nu doubled and z halved is the same k_cond
    twice = forms.conduction(kappa, 3e-2, 10.0, 1.2, 2.0, cond)
    assert np.allclose(twice, forms.conduction(kappa, 3e-2, 10.0, 0.6, 4.0, cond), rtol=1e-14)
    # at tau -> 0 with C = 1 it is the estimate the stiffness study divides by
    unit = np.array([1.0, 0.0, 0.0, 1.0, 0.0])
    for kap, nu, z in ((1e-6, 0.587, 3.74), (1e-2, 0.843, 7.36)):
        q = forms.conduction(kap, 0.1, 1.0, nu, z, unit)
        ratio, _ = hertz_closure((q, 0.0), (nu, 0.0), (z, 0.0), kap)
        assert ratio == pytest.approx(1.0, rel=1e-12)


def test_the_coordination_rises_as_kappa_to_one_third_and_falls_linearly_with_i():
    z_j, a_z, beta_z, c_z = coord = TRUTH["coordination"]
    kappa = np.array([1e-6, 1e-4, 1e-2])
    # I = 0: z - z_J = c_z (kappa / 1e-3)^(1/3), the jamming scaling of Hertzian grains
    rise = forms.coordination(kappa, 0.0, coord) - z_j
    assert np.allclose(rise, c_z * (kappa / 1e-3) ** (1 / 3), rtol=1e-12)
    # at each kappa z is linear in I, of slope -z_J a_z kappa'^(-beta_z): steeper when softer
    inertial = np.array([0.0, 0.01, 0.1])
    z = forms.coordination(kappa[:, None], inertial, coord)
    slopes = (z[:, 2] - z[:, 0]) / 0.1
    assert np.allclose((z[:, 1] - z[:, 0]) / 0.01, slopes, rtol=1e-10)
    assert np.allclose(slopes, -z_j * a_z * (kappa / 1e-3) ** (-beta_z), rtol=1e-10)
    assert slopes[0] < slopes[1] < slopes[2] < 0


WIDTHS = (12.2, 26.3, 60.0)  # the synthetic cells' widths in d, one per seed


def synthetic_cases(rng, noise=1.0):
    """Cases drawn from the law at TRUTH: every (I, kappa) of a grid, three seeds in cells of
    the three WIDTHS at kappa = 1e-3, 15 tau; relative errors of 0.3 % (q_cond), 0.05 % (nu and
    z), 10 % (D*), 3 % (r), and noise of `noise` times them."""
    taus = np.logspace(-2, 5, 15)
    cases = []
    for inertial in (3e-3, 1e-2, 3e-2, 1e-1):
        for kappa in (1e-6, 1e-5, 1e-4, 1e-3, 1e-2):
            for width in WIDTHS if kappa == 1e-3 else WIDTHS[1:2]:
                law = forms.law(kappa, inertial, taus, TRUTH, width)
                nu, d_star, z = float(law["nu"]), float(law["D_star"]), float(law["z"])
                nu_err, d_err, z_err = 5e-4 * nu, 0.1 * d_star, 5e-4 * z
                cond_err = 3e-3 * law["k_cond"]
                k_cond = law["k_cond"] + noise * cond_err * rng.standard_normal(len(taus))
                x = (taus, inertial, k_cond, np.full(len(taus), taus[-1]))
                r = forms.relaxation_model(x, TRUTH["relaxation"])
                r_err = 0.03 * r + 2e-3
                r_noisy = r + noise * r_err * rng.standard_normal(len(taus))
                points = [
                    dict(
                        tau=t,
                        k_cond=k_cond[n],
                        k_cond_err=cond_err[n],
                        k_conv=law["k_conv"][n],
                        k_conv_err=0.1 * law["k_conv"][n],
                        tau_max=taus[-1],
                        r=r_noisy[n] if n < len(taus) - 1 else math.nan,
                        r_err=r_err[n] if n < len(taus) - 1 else math.nan,
                    )
                    for n, t in enumerate(taus)
                ]
                cases.append(
                    dict(
                        variant=None,
                        I=inertial,
                        kappa=kappa,
                        L=width,
                        nu=nu + noise * nu_err * rng.standard_normal(),
                        nu_err=nu_err,
                        z=z + noise * z_err * rng.standard_normal(),
                        z_err=z_err,
                        D=d_star + noise * d_err * rng.standard_normal(),
                        D_err=d_err,
                        points=points,
                    )
                )
    return cases


def held_by_three_widths(part):
    """The parameters the synthetic cases' three WIDTHS leave at their start: n_cut (a fourth
    width), whose start is TRUTH's harmonic 1."""
    held = np.zeros(len(forms.names(part)), bool)
    if part == "diffusivity":
        held[forms.names(part).index("n_cut")] = True
        assert TRUTH[part][held] == forms.start(part)[held]
    return held


def test_the_fit_recovers_the_parameters_of_data_drawn_from_the_law():
    fits = fit.fit_all(synthetic_cases(np.random.default_rng(7)))
    for part, f in fits.items():
        if part in forms.ALTERNATIVES:  # the former conduction: not the law the data follow
            continue
        assert np.array_equal(f.free, ~held_by_three_widths(part)), part
        pulls = (f.params - TRUTH[part])[f.free] / f.errors[f.free]
        assert np.all(np.abs(pulls) < 3.0), (part, f.params, TRUTH[part], f.errors)
        # honest errors give chi2 / dof = 1 within its spread sqrt(2 / dof)
        assert abs(f.chi2_per_dof - 1.0) < 4 * math.sqrt(2.0 / f.dof), (part, f.chi2_per_dof)


def test_the_hertz_conduction_and_z_recover_their_parameters_where_the_power_form_cannot():
    """Exact synthetic data (the cases' nu and z from the closures at TRUTH): the Hertz form and
    z(kappa, I) come back from the fits' starting values to 1e-6; the former power of kappa,
    fitted to the same q_cond, misses the soft grains by percents (z's fall with I there)."""
    cases = synthetic_cases(np.random.default_rng(5), noise=0.0)
    for part in ("conduction", "coordination"):
        assert not np.allclose(forms.start(part), TRUTH[part], rtol=1e-2)
        f = fit.fit_part(part, cases)
        assert f.free.all() and f.chi2 < 1e-12, (part, f.chi2)
        assert np.allclose(f.params, TRUTH[part], rtol=1e-6), (part, f.params, TRUTH[part])
    power = fit.fit_part("conduction_power", cases)
    soft = [c for c in cases if c["kappa"] == 1e-6]
    kappa, inertial, tau, nu, z, k_cond = (
        np.array([p[k] if k in p else c[k] for c in soft for p in c["points"]])
        for k in ("kappa", "I", "tau", "nu", "z", "k_cond")
    )
    missed = forms.power_conduction(kappa, inertial, tau, nu, z, power.params) / k_cond - 1
    assert np.abs(missed).max() > 0.03 and power.chi2_per_dof > 100, (missed, power.chi2)


def test_the_fit_recovers_the_exact_parameters_of_noiseless_data_and_profiles_l_0():
    cases = synthetic_cases(np.random.default_rng(3), noise=0.0)
    fits = fit.fit_all(cases)
    for part, f in fits.items():
        if part in forms.ALTERNATIVES:
            continue
        assert np.allclose(f.params, TRUTH[part], rtol=1e-5), (part, f.params, TRUTH[part])
    # the profile of chi2 in l_0 is lowest at the truth and rises on either side
    grid = TRUTH["diffusivity"][2] * np.array([0.5, 0.8, 1.0, 1.25, 2.0])
    curve = fit.profile("diffusivity", "l_0", grid, cases, fits)
    deltas = [delta for _, delta in curve]
    assert len(curve) == 5 and abs(deltas[2]) < 1e-6
    assert deltas[0] > deltas[1] > 0 and deltas[4] > deltas[3] > 0
    # and so is that in r, the vortex size's power of kappa
    curve = fit.profile(
        "diffusivity", "r", TRUTH["diffusivity"][4] * np.array([0.5, 1, 2]), cases, fits
    )
    assert abs(curve[1][1]) < 1e-6 and curve[0][1] > 0 and curve[2][1] > 0


def test_the_allowed_range_of_a_profile_is_interpolated_and_open_where_the_grid_ends():
    curve = [(1.0, 9.0), (10.0, 3.0), (100.0, 0.0), (1000.0, 0.5), (1e4, 0.8)]
    low, high = fit.allowed(curve, 1.0)
    assert low == pytest.approx(10.0 ** (1 + 2 / 3), rel=1e-12) and high is None
    # delta = 0.6: 2.4 / 3 of the way up from 10 in log value, 1 / 3 of the way from 1000
    low, high = fit.allowed(curve, 0.6)
    assert low == pytest.approx(10.0 ** (1 + 2.4 / 3)) and high == pytest.approx(
        10.0 ** (3 + 1 / 3)
    )
    assert fit.allowed(curve, -1.0) == (None, None)


def test_the_powers_of_kappa_are_fitted_only_where_kappa_varies():
    """With cases at one kappa the local walk's s_loc and the vortex size's r stay at their
    start (kappa / KAPPA_REF = 1 leaves them undetermined); with two kappa both are fitted."""
    names = forms.names("diffusivity")
    widths, inertials = [12.2, 16.6, 20.9], [3e-3, 1e-2, 0.1]
    one = dict(
        zip(names, fit.free_parameters("diffusivity", [1e-3] * 3, inertials, [1.0] * 3, widths))
    )
    assert not one["s_loc"] and not one["r"]
    two = dict(
        zip(
            names,
            fit.free_parameters("diffusivity", [1e-4, 1e-3, 1e-3], inertials, [1.0] * 3, widths),
        )
    )
    assert two["s_loc"] and two["r"]


def test_a_profile_range_says_when_no_value_is_allowed():
    """tables.span: both sides open is every value of the grid when one is within the level and
    none when no value is (the l_0 sentence said "every" for both before)."""
    from dryconv.studies.conductivity_law import tables

    flat = [(1.0, 0.5), (10.0, 0.2), (100.0, 0.4)]
    steep = [(1.0, 9.0), (10.0, 6.0), (100.0, 8.0)]
    assert tables.span(fit.allowed(flat, 1.0), flat, 1.0, "l_0", " d") == "every l_0 of the grid"
    assert tables.span(fit.allowed(steep, 4.0), steep, 4.0, "l_0", " d") == "no l_0 of the grid"
    assert tables.span((2.0, None), flat, 1.0, "r") == "r >= 2"
    assert tables.span((None, 30.0), flat, 1.0, "l_0", " d") == "l_0 <= 30 d"
    assert tables.span((2.0, 30.0), flat, 1.0, "l_0", " d") == "2 <= l_0 <= 30 d"


def test_the_law_refuses_stiffnesses_it_was_not_fitted_on():
    """Below kappa = 1e-7 the coordination closure heads to z = 0 (forms' docstring): law()
    refuses kappa beyond the fitted 1e-6 ... 1e-2 by more than a factor 2, in one line."""
    for kappa in (1e-8, np.array([1e-3, 0.1])):
        with pytest.raises(ValueError, match="outside"):
            forms.law(kappa, 1e-2, 1.0, TRUTH)
    assert np.all(np.isfinite(forms.law(np.array([5e-7, 2e-2]), 0.1, 1.0, TRUTH)["k_eff"]))
