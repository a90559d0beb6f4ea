"""The heat fix's schemes written again from their formulas (fixes/heat_conduction_law.h):
the Euler sub-steps, the damped Chebyshev stages, a mode's factor per update, the exact
evolution of a frozen network."""

import math

import numpy as np


CHEBYSHEV_PEAK = 0.25  # heat_conduction_law.h: ChebyshevStages::PEAK


def euler_substeps(dt, rate):
    """The fix's Euler sub-steps (heat_conduction_law.h): ceil(2 dt rate), at least 1."""
    return max(1, math.ceil(2.0 * dt * rate))


def chebyshev_stages(stiffness):
    """The fix's damped Chebyshev stages (heat_conduction_law.h, written again here from the
    formulas): the fewest s with beta_s = (1 + w0) / w1 >= stiffness, T_s(w0) = 2 / PEAK - 1,
    w1 = (1 + T_s(w0)) / T_s'(w0). Returns (s, w0, w1, T_s(w0))."""
    ts = 2.0 / CHEBYSHEV_PEAK - 1.0
    s = 1
    while True:
        u = math.acosh(ts) / s
        w0 = math.cosh(u)
        slope = 1.0 if s == 1 else s * math.sinh(s * u) / math.sinh(u)
        w1 = (1.0 + ts) / slope
        if (1.0 + w0) / w1 >= stiffness:
            return s, w0, w1, ts
        s += 1


def update_factor(method, z, stiffness):
    """The factor of mode z = lambda dt per update over dt: (1 - z / n)^n for n Euler
    sub-steps, (1 + T_s(w0 - w1 z)) / (1 + T_s(w0)) for s Chebyshev stages."""
    if method == "euler":
        n = max(1, math.ceil(stiffness))
        return (1.0 - z / n) ** n
    s, w0, w1, ts = chebyshev_stages(stiffness)
    w = np.clip(w0 - w1 * z, -1.0, None)
    tw = np.where(
        w <= 1.0,
        np.cos(s * np.arccos(np.clip(w, -1.0, 1.0))),
        np.cosh(s * np.arccosh(np.maximum(w, 1.0))),
    )
    return (1.0 + tw) / (1.0 + ts)


def euler_evolution(net, weights, u0, h, steps, capacity):
    """theta after `steps` explicit steps h of m_i c dtheta_i/dt = sum_j w_ij (theta_j - theta_i)
    (G = 0): M^-1/2 V (1 - h lambda / c)^n V^T M^1/2 u0, exact to round-off."""
    lam, vec = net.modes(weights)
    s = np.sqrt(net.mass)
    return (vec @ ((1.0 - h * lam / capacity) ** steps * (vec.T @ (s * u0)))) / s
