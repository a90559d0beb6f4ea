"""Warm-up detection and error bars against series whose answer is known."""

import numpy as np
import pytest

from dryconv.read.stats import (
    block_standard_error,
    covariance_diffusivity,
    linear_fit,
    mser_truncation,
    replica_mean,
)


def ar1(n, phi, rng):
    """An AR(1) series x_t = phi x_{t-1} + e_t, unit innovations."""
    x = np.empty(n)
    x[0] = rng.normal() / np.sqrt(1 - phi**2)
    e = rng.normal(size=n)
    for t in range(1, n):
        x[t] = phi * x[t - 1] + e[t]
    return x


def test_block_error_matches_the_ar1_closed_form():
    # Var(mean) of AR(1) for large n: sigma_e^2 / ((1 - phi)^2 n)
    rng = np.random.default_rng(3)
    n, phi = 2**16, 0.9
    expected = 1.0 / ((1 - phi) * np.sqrt(n))
    err, block = block_standard_error(ar1(n, phi, rng))
    assert err == pytest.approx(expected, rel=0.25)
    assert block > 1
    # The naive error ignores correlation and is far too small.
    naive = ar1(n, phi, rng).std() / np.sqrt(n)
    assert naive < 0.4 * expected


def test_block_error_of_independent_samples_is_the_naive_one():
    rng = np.random.default_rng(4)
    x = rng.normal(size=4096)
    err, _ = block_standard_error(x)
    assert err == pytest.approx(1.0 / 64.0, rel=0.2)


def test_mser_cuts_an_initial_transient():
    rng = np.random.default_rng(5)
    t = np.arange(2000)
    x = 0.05 * rng.normal(size=t.size) + np.where(t < 400, 1.0 - t / 400.0, 0.0)
    start = mser_truncation(x)
    assert 300 <= start <= 500
    assert mser_truncation(0.05 * rng.normal(size=2000)) < 200


def test_linear_fit_recovers_slope_and_r2():
    x = np.linspace(0, 1, 11)
    slope, intercept, r2 = linear_fit(x, 2.0 * x - 1.0)
    assert (slope, intercept, r2) == pytest.approx((2.0, -1.0, 1.0))


def test_one_replica_keeps_its_own_error():
    assert replica_mean([0.3], [0.01]) == (0.3, 0.01, 1)


def test_replica_error_takes_the_scatter_when_block_errors_are_too_small():
    values, errors = [1.0, 1.2, 0.8], [1e-4] * 3
    mean, err, n = replica_mean(values, errors)
    assert (mean, n) == (pytest.approx(1.0), 3)
    assert err == pytest.approx(np.std(values, ddof=1) / np.sqrt(3))


def test_replica_error_keeps_the_block_errors_when_replicas_agree_by_chance():
    mean, err, _ = replica_mean([2.0, 2.0], [0.3, 0.4])
    assert mean == 2.0 and err == pytest.approx(0.25)  # sqrt(0.09 + 0.16) / 2


def test_replica_error_covers_the_truth_although_each_block_error_is_2_6_times_too_small():
    # Replicas with true scatter s, each reporting s / 2.6 (as block averaging did at
    # I = 1e-2): the mean of 3 lies within 2 replica errors of the truth 84 % of the time
    # here (Student t with 2 degrees of freedom gives 81.6 % for the scatter alone; the max
    # with the block errors adds a little), against 2 * 0.385 = 0.77 true standard errors,
    # P(|Z| < 0.77) = 56 %, with the combined block errors alone.
    rng = np.random.default_rng(5)
    s, trials = 1.0, 4000
    inside = inside_blocks = 0
    for _ in range(trials):
        values = rng.normal(0.0, s, 3)
        mean, err, _ = replica_mean(values, [s / 2.6] * 3)
        inside += abs(mean) <= 2 * err
        inside_blocks += abs(mean) <= 2 * np.sqrt(3) * (s / 2.6) / 3
    assert 0.80 < inside / trials < 0.95
    assert inside_blocks / trials < 0.65


def test_diffusivity_of_a_random_walk_is_its_covariance_over_the_shear_rate():
    """A walk of steps of variance 2 D dt: Cov(dy, v_y) scatters around D, so D_yy = D /
    gammadot within the block error; the summary's and the per-window estimator are this one."""
    from dryconv.read.stress_fluctuations import window_diffusivity
    from dryconv.summary.diffusion import diffusion_estimates

    rng = np.random.default_rng(5)
    strain = np.arange(0.0, 20.0, 0.01)
    covariance = 0.9e-3 + 0.3e-3 * ar1(len(strain), 0.8, rng)  # D = 0.9e-3 d^2 per time
    d_yy, err = covariance_diffusivity(covariance, 3e-3)
    assert abs(d_yy - 0.3) < 3 * err and 0 < err < 0.02
    variance = 2.0 * np.cumsum(covariance) * 0.01 / 3e-3
    summary = diffusion_estimates(strain, covariance, variance, 3e-3)
    table = {"strain": strain, "dy_vy_covariance": covariance}
    assert (summary["D_yy"], summary["D_yy_err"]) == (d_yy, err)
    assert window_diffusivity(table, 3e-3, 0.0, 20.0) == (d_yy, err)
