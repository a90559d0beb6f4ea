"""Weighted least squares of a nonlinear model, with the parameters' errors (numpy only).

minimize chi2(theta) = sum_i ((y_i - f(x_i, theta)) / sigma_i)^2 by Levenberg-Marquardt
(Press et al., Numerical Recipes, 3rd ed., section 15.5.2: the diagonal of J^T W J scaled by a
damping factor), the Jacobian by central differences. The covariance of the free parameters is
(J^T W J)^-1 at the minimum (ibid. Eq. 15.5.15), which is their error when the sigma_i are the
points' true standard errors; `scaled_errors` multiplies it by sqrt(chi2/dof) when that exceeds
1, the usual allowance for errors that are too small or a model that is not exact (as
dryconv/studies/grid_report.py does for the stiffness exponent). Parameters can be held fixed.
"""

import math

import numpy as np


class Fit:
    """The result: `params` (all, fixed ones included), `errors` (0 for fixed ones),
    `covariance` (over all parameters; zero rows and columns for fixed ones), chi2, dof."""

    def __init__(self, params, covariance, chi2, dof, free):
        self.params = np.asarray(params, dtype=float)
        self.covariance = covariance
        self.errors = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
        self.chi2 = float(chi2)
        self.dof = int(dof)
        self.free = np.asarray(free, dtype=bool)

    @property
    def chi2_per_dof(self):
        return self.chi2 / self.dof if self.dof > 0 else float("nan")

    @property
    def scale(self):
        """sqrt(chi2/dof) when above 1, else 1 (and 1 without degrees of freedom)."""
        ratio = self.chi2_per_dof
        return math.sqrt(ratio) if ratio > 1.0 else 1.0

    @property
    def scaled_errors(self):
        return self.errors * self.scale

    @property
    def scaled_covariance(self):
        return self.covariance * self.scale**2


def jacobian(model, x, params, free):
    """d model / d params (free columns only) by central differences."""
    base = np.asarray(params, dtype=float)
    columns = []
    for k in np.flatnonzero(free):
        h = 1e-6 * max(abs(base[k]), 1e-3)
        up, down = base.copy(), base.copy()
        up[k] += h
        down[k] -= h
        with np.errstate(invalid="ignore", over="ignore"):  # inf - inf: refused below
            columns.append((np.asarray(model(x, up)) - np.asarray(model(x, down))) / (2 * h))
    jac = np.array(columns).T
    if not np.all(np.isfinite(jac)):  # refused here, before numpy's matmul warns of it
        raise ValueError("the model's derivatives are not finite at the parameters reached")
    return jac


def weighted_least_squares(model, x, y, sigma, start, free=None, max_iterations=500):
    """Fit `model(x, params)` to y +/- sigma from `start`; `free` (booleans, default all)
    marks the parameters that are fitted. Raises ValueError when there are fewer points than
    free parameters, a sigma is not positive, or the free parameters are not all determined
    by the data (a singular J^T W J)."""
    y = np.asarray(y, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    params = np.array(start, dtype=float)
    free = np.ones(len(params), bool) if free is None else np.asarray(free, dtype=bool)
    dof = len(y) - int(free.sum())
    if dof < 0:
        raise ValueError(f"{len(y)} points for {int(free.sum())} free parameters")
    if not np.all(sigma > 0) or not np.all(np.isfinite(y)):
        raise ValueError("every point needs a finite value and a positive error")

    def chi2_of(p):
        # a trial step may overflow the model (a power of a far exponent): it is refused as
        # chi^2 = inf below, so numpy's warning would only be noise
        with np.errstate(over="ignore", invalid="ignore"):
            value = float((((y - np.asarray(model(x, p))) / sigma) ** 2).sum())
        return value if math.isfinite(value) else math.inf

    chi2 = chi2_of(params)
    if not math.isfinite(chi2):
        raise ValueError("the model is not finite at the start values")
    damping = 1e-3
    for _ in range(max_iterations):
        jac = jacobian(model, x, params, free) / sigma[:, None]
        residual = (y - np.asarray(model(x, params))) / sigma
        alpha = jac.T @ jac
        beta = jac.T @ residual
        improved = False
        while damping < 1e12:
            try:
                step = np.linalg.solve(alpha + damping * np.diag(np.diag(alpha)), beta)
            except np.linalg.LinAlgError:
                damping *= 10
                continue
            trial = params.copy()
            trial[free] += step
            trial_chi2 = chi2_of(trial)
            if trial_chi2 < chi2:
                improved = chi2 - trial_chi2 > 1e-12 * max(chi2, 1e-300)
                params, chi2 = trial, trial_chi2
                damping = max(damping * 0.3, 1e-12)
                break
            damping *= 10
        if not improved:
            break
    jac = jacobian(model, x, params, free) / sigma[:, None]
    alpha = jac.T @ jac
    if not np.all(np.isfinite(alpha)):  # J finite, J^T J not: derivatives too large to square
        raise ValueError("the model's derivatives are not finite at the fitted parameters")
    if np.linalg.matrix_rank(alpha) < len(alpha):
        raise ValueError("the data do not determine every free parameter (singular J^T W J)")
    covariance = np.zeros((len(params), len(params)))
    index = np.flatnonzero(free)
    covariance[np.ix_(index, index)] = np.linalg.inv(alpha)
    return Fit(params, covariance, chi2, dof, free)


def power_fit(points):
    """q = A x1^b1 x2^b2 ... by weighted least squares in logs, from points [((x1, ...), (q,
    err))]: ([b1, ...], [their errors]), the errors scaled up by the residuals' chi^2 per degree
    of freedom when above 1 (scatter beyond the block errors counts). Where a point's error is
    unknown (nan: one seed of the correlation length) the fit is unweighted and its errors come
    from the scatter alone. None with too few points or lengths that do not vary apart."""
    pts = [(x, v) for x, v in points if v[0] > 0]
    n_par = 1 + (len(pts[0][0]) if pts else 0)
    if len(pts) < n_par + 1:
        return None
    a = np.array([[1.0] + [math.log(xi) for xi in x] for x, _ in pts])
    y = np.log([v for _, (v, _) in pts])
    known = not any(math.isnan(e) for _, (_, e) in pts)
    w = np.array([(v / e) ** 2 if known and e > 0 else 1.0 for _, (v, e) in pts])
    normal = a.T @ (w[:, None] * a)
    if np.linalg.cond(normal) > 1e12:
        return None
    cov = np.linalg.inv(normal)
    coef = cov @ a.T @ (w * y)
    fit = Fit(coef, cov, (w * (y - a @ coef) ** 2).sum(), len(pts) - n_par, np.ones(n_par, bool))
    errors = fit.scaled_errors if known else fit.errors * math.sqrt(fit.chi2_per_dof)
    return [float(c) for c in coef[1:]], [float(e) for e in errors[1:]]
