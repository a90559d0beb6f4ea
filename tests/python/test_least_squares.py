"""Weighted least squares (dryconv/read/least_squares.py) on data of known parameters: the
fit returns them, its errors scale as the points' errors and their number, match the scatter of
fits over noise realisations, and are scaled when the stated errors are too small."""

import math
import warnings

import numpy as np
import pytest

from dryconv.read.least_squares import weighted_least_squares


def power_law(x, p):
    return p[0] * x ** (-p[1])


def test_the_errors_scale_as_the_points_errors_and_their_number():
    x = np.logspace(-2.5, -1, 8)
    y = power_law(x, [0.28, 0.63])
    sigma = 0.1 * y
    one = weighted_least_squares(power_law, x, y, sigma, [0.5, 1.0])
    assert np.allclose(one.params, [0.28, 0.63], rtol=1e-6) and one.chi2 < 1e-12
    three = weighted_least_squares(power_law, x, y, 3 * sigma, [0.5, 1.0])
    assert np.allclose(three.errors, 3 * one.errors, rtol=1e-5)
    twice = weighted_least_squares(
        power_law, np.tile(x, 2), np.tile(y, 2), np.tile(sigma, 2), [0.5, 1.0]
    )
    assert np.allclose(twice.errors, one.errors / math.sqrt(2), rtol=1e-5)
    # a fixed parameter has no error and keeps its value
    fixed = weighted_least_squares(power_law, x, y, sigma, [0.5, 0.63], free=[True, False])
    assert fixed.params[1] == 0.63 and fixed.errors[1] == 0 and fixed.dof == len(x) - 1


def test_the_errors_are_the_scatter_of_the_fits_and_too_small_errors_are_scaled():
    rng = np.random.default_rng(3)
    x = np.logspace(-2.5, -1, 8)
    truth = np.array([0.28, 0.63])
    sigma = 0.1 * power_law(x, truth)
    fits = [
        weighted_least_squares(
            power_law, x, power_law(x, truth) + sigma * rng.standard_normal(len(x)), sigma, truth
        )
        for _ in range(600)
    ]
    scatter = np.std([f.params for f in fits], axis=0)
    reported = np.mean([f.errors for f in fits], axis=0)
    assert np.allclose(scatter, reported, rtol=0.12), (scatter, reported)
    # data twice as noisy as their stated errors: chi2/dof near 4, errors scaled near 2 times
    noisy = [
        weighted_least_squares(
            power_law,
            x,
            power_law(x, truth) + 2 * sigma * rng.standard_normal(len(x)),
            sigma,
            truth,
        )
        for _ in range(300)
    ]
    assert np.mean([f.chi2_per_dof for f in noisy]) == pytest.approx(4.0, rel=0.15)
    f = noisy[0]
    assert np.allclose(f.scaled_errors, f.errors * max(1.0, math.sqrt(f.chi2_per_dof)))


def test_an_underdetermined_fit_is_refused():
    x = np.array([1e-2, 1e-2, 1e-2])
    with pytest.raises(ValueError, match="determine"):
        weighted_least_squares(power_law, x, power_law(x, [0.3, 0.6]), 0.01 * x, [0.5, 1.0])
    with pytest.raises(ValueError, match="points"):
        weighted_least_squares(power_law, x[:1], [1.0], [0.1], [0.5, 1.0])


def test_a_fit_whose_derivatives_are_not_finite_is_refused():
    """A model finite at its best parameters but not beside them (as a power of a far exponent
    overflows in a profile's refit): the fit says so in one line instead of failing inside
    numpy's linear algebra."""

    def edge(x, p):
        with np.errstate(invalid="ignore"):
            return np.where(p[0] == 1.0, x, np.inf)

    x = np.array([1.0, 2.0, 3.0])
    with warnings.catch_warnings():  # and without numpy's RuntimeWarning on the way
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="not finite"):
            weighted_least_squares(edge, x, x, 0.1 * x, [1.0])


def test_derivatives_too_large_to_square_are_refused():
    """Finite derivatives of 1e200 whose J^T J overflows: the fit refuses the end point's
    curvature instead of returning an infinite covariance."""
    x = np.array([1.0, 2.0, 3.0])
    with np.errstate(over="ignore"), pytest.raises(ValueError, match="not finite at the fitted"):
        weighted_least_squares(lambda x, p: p[0] * 1e200 * x, x, 1e-10 + 0 * x, 0.1 * x, [1e-210])
