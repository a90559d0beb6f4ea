// Pure formulas of contact conduction with a mean gradient across periodic boundaries
// (fix heat/contact_conduction). Free functions so that unit tests can call them.
#ifndef DRYCONV_HEAT_CONDUCTION_LAW_H
#define DRYCONV_HEAT_CONDUCTION_LAW_H

#include <cmath>
#include <cstdint>
#include <limits>

namespace dryconv {

// Conductance of a smooth Hertzian contact of radius a between grains of conductivity k_s:
// phi = 2 k_s a (T_j - T_i) flows into grain i (Rognon & Einav, PRL 105, 218301 (2010), after
// Batchelor & O'Brien 1977; the paper writes phi_ij = -2 k_s a (T_j - T_i) for the flux out of i).
inline double smooth_contact_conductance(double conductivity, double contact_radius)
{
  return 2.0 * conductivity * contact_radius;
}

// Temperature difference across a contact, written with theta = T - gradient * y, the
// fluctuation about the imposed profile: T_j - T_i = gradient (y_j - y_i) + theta_j - theta_i.
// y_j is the position of the image of j that touches i, so a contact across the periodic y
// boundary sees the jump gradient * H, and a grain keeps theta when it wraps through y.
inline double contact_temperature_difference(double gradient, double dy_ji, double theta_i,
                                             double theta_j)
{
  return gradient * dy_ji + theta_j - theta_i;
}

// phi = g (T_j - T_i), the heat per unit time that flows into grain i through a contact of
// conductance g: what the conduction moves and what compute heat/fluxes measures (Eq. (1)).
inline double contact_heat_flow(double conductance, double gradient, double dy_ji, double theta_i,
                                double theta_j)
{
  return conductance * contact_temperature_difference(gradient, dy_ji, theta_i, theta_j);
}

// Advection in theta = T - G y: a grain that moves by dy = v_y dt keeps its temperature, so
// theta changes by -G v_y dt (shift = G dt).
inline double advected_theta_change(double shift, double vy)
{
  return -shift * vy;
}

// The fastest mode of the network: every mode rate lambda of M^-1 L / c is at most
// 2 max_i r_i, r_i = sum_j g_ij / (c m_i) (Gershgorin's theorem on the rows of M^-1 L).
// stiffness = dt * 2 max_i r_i bounds lambda dt for every mode of an update over dt.
inline double conduction_stiffness(double dt, double max_rate)
{
  return 2.0 * dt * max_rate;
}

// Caps on the explicit stages of one update (one stage is a pass over the contacts and a
// forward communication, about the cost of the pair's force loop). The cases' smallest tau,
// 0.01, needs 35 Euler sub-steps or 8 Chebyshev stages; at the caps one step costs 10^3 - 10^4
// times a step without heat, which is where a run stops being affordable (hours per 1000
// steps of 5000 grains). Euler may go 10 times further because it is the check of the
// Chebyshev stages on small tests; the Chebyshev cap reaches a stiffness of about 6.6e5
// (tau ~ 5e-7 in a case), Euler's 1e4 (tau ~ 4e-5). Past a cap the fix stops the run.
constexpr std::int64_t MAX_EULER_SUBSTEPS = 10000;
constexpr std::int64_t MAX_CHEBYSHEV_STAGES = 1000;

// ceil'ed count n >= 1 as an integer, saturated (a NaN too) at the largest int64: a count far
// past the caps must not wrap to a small or negative one.
inline std::int64_t saturated_count(double n)
{
  constexpr double LIMIT = 9.2e18; // below 2^63
  return n < LIMIT ? static_cast<std::int64_t>(n) : std::numeric_limits<std::int64_t>::max();
}

// Explicit Euler sub-steps for one update over dt (fix option `method euler`): the update
// theta_i += dt_s sum_j g (T_j-T_i) / (c m_i) keeps every new temperature a convex combination
// of old ones (no over-shoot: a discrete maximum principle) when dt_s max_i(r_i) <= 1. We take
// half of that bound so that no mode oscillates either: lambda dt_s <= 1, so each mode's factor
// 1 - dt_s lambda per sub-step stays in [0, 1] (at dt_s r = 1 two equal grains would swap
// temperatures at every sub-step, forever). n = ceil(stiffness), at least 1, never wrapped.
inline std::int64_t conduction_substeps(double dt, double max_rate)
{
  const double n = std::ceil(conduction_stiffness(dt, max_rate));
  return n < 1.0 ? 1 : saturated_count(n);
}

// Damped Chebyshev stages (the default, fix option `method chebyshev`): s explicit stages whose
// product is, in each mode z = lambda dt of the update, the polynomial
//   P_s(z) = (1 + T_s(w0 - w1 z)) / (1 + T_s(w0)),
// T_s the Chebyshev polynomial of degree s. This is the first-order Runge-Kutta-Chebyshev
// method (van der Houwen & Sommeijer, ZAMM 60, 479 (1980); Verwer, Hundsdorfer & Sommeijer,
// Numer. Math. 57, 157 (1990)) with its polynomial shifted by 1 so that it never goes below 0:
// as T_s >= -1 on [-1, 1], every mode's factor is in [0, 1] for z in [0, beta_s] (no mode
// oscillates or grows, as with the Euler sub-steps above), and w1 makes P_s(z) = 1 - z + O(z^2)
// (first order; P_s = 1 - z + c2 z^2 with c2 -> 1/3 instead of 1/2: a local error <= z^2 / 6).
// The damping w0 > 1 is set by T_s(w0) = 2 / PEAK - 1: beyond its first zero P_s stays below
// PEAK, so the fast modes decay by at least that factor per update. The interval grows as
// beta_s = 0.66 s^2 instead of s for Euler: 8 stages instead of 35 at stiffness 35 (tau = 0.01).
// With s = 1 it is explicit Euler with factor 1 - z on [0, 1].
struct ChebyshevStages {
  static constexpr double PEAK = 0.25;
  std::int64_t stages = 1; // s
  double u = 0.0;          // w0 = cosh(u): T_j(w0) = cosh(j u)
  double w0 = 1.0, w1 = 1.0;
  double ts = 1.0; // T_s(w0) = 2 / PEAK - 1
};

inline ChebyshevStages chebyshev_stages_of(std::int64_t s)
{
  ChebyshevStages c;
  c.stages = s;
  c.ts = 2.0 / ChebyshevStages::PEAK - 1.0;
  c.u = std::acosh(c.ts) / s;
  c.w0 = std::cosh(c.u);
  // T_s'(cosh u) = s sinh(s u) / sinh(u); P_s'(0) = -1 gives w1 = (1 + T_s(w0)) / T_s'(w0)
  const double slope = s == 1 ? 1.0 : s * std::sinh(s * c.u) / std::sinh(c.u);
  c.w1 = (1.0 + c.ts) / slope;
  return c;
}

// beta_s: the largest z with w0 - w1 z >= -1, where P_s is still in [0, 1].
inline double chebyshev_interval(const ChebyshevStages &c)
{
  return (1.0 + c.w0) / c.w1;
}

// The fewest stages whose interval holds every mode, beta_s >= stiffness, searched up to
// max_stages; past them (never a loop of more) the count is estimated from beta_s growing as
// s^2: s = ceil(max_stages sqrt(stiffness / beta_max)) > max_stages, saturated.
inline std::int64_t chebyshev_stage_count(double stiffness,
                                          std::int64_t max_stages = MAX_CHEBYSHEV_STAGES)
{
  for (std::int64_t s = 1; s <= max_stages; s++)
    if (chebyshev_interval(chebyshev_stages_of(s)) >= stiffness) return s;
  const double beta_max = chebyshev_interval(chebyshev_stages_of(max_stages));
  const std::int64_t s =
      saturated_count(std::ceil(static_cast<double>(max_stages) * std::sqrt(stiffness / beta_max)));
  return s > max_stages ? s : max_stages + 1;
}

// The stages of an update of `stiffness`, for counts within the cap (the fix checks first).
inline ChebyshevStages chebyshev_stages(double stiffness)
{
  return chebyshev_stages_of(chebyshev_stage_count(stiffness));
}

// The smallest capacity whose update fits within a cap: the stiffness of a field is
// unit_stiffness / c (unit_stiffness: conduction_stiffness at c = 1), so Euler needs
// c >= unit_stiffness / MAX_EULER_SUBSTEPS and Chebyshev c >= unit_stiffness / beta_MAX (the
// counts grow as 1/c and 1/sqrt(c)).
inline double smallest_euler_capacity(double unit_stiffness)
{
  return unit_stiffness / static_cast<double>(MAX_EULER_SUBSTEPS);
}

inline double smallest_chebyshev_capacity(double unit_stiffness)
{
  return unit_stiffness / chebyshev_interval(chebyshev_stages_of(MAX_CHEBYSHEV_STAGES));
}

// T_j(w0) for w0 = cosh(u) >= 1
inline double chebyshev_at_w0(const ChebyshevStages &c, std::int64_t j)
{
  return std::cosh(j * c.u);
}

// The stages, in the fix, for Y' = F(Y) over dt (F affine: conduction plus the gradient's jump
// across the boundary), from Y_0 = theta:
//   Y_1 = Y_0 + (w1 / w0) dt F(Y_0),
//   Y_j = mu_j w0 Y_{j-1} + nu_j Y_{j-2} + mu_j w1 dt F(Y_{j-1}),  j = 2 .. s,
//   mu_j = 2 T_{j-1}(w0) / T_j(w0), nu_j = -T_{j-2}(w0) / T_j(w0)  (mu_j w0 + nu_j = 1),
//   theta_new = (Y_0 + T_s(w0) Y_s) / (1 + T_s(w0)).
// Each Y_j is the steady state plus T_j(W) / T_j(w0) times the departure from it, which is at
// most 1 in every mode: the three-term recurrence is internally stable for any s (unlike s
// Euler steps of sizes 1/roots, which amplify the fast modes in between).
struct ChebyshevStage {
  double keep, previous, flux; // Y_j = keep Y_{j-1} + previous Y_{j-2} + flux dt F(Y_{j-1})
};

inline ChebyshevStage chebyshev_stage(const ChebyshevStages &c, std::int64_t j)
{
  if (j == 1) return {1.0, 0.0, c.w1 / c.w0};
  const double tj = chebyshev_at_w0(c, j);
  const double mu = 2.0 * chebyshev_at_w0(c, j - 1) / tj;
  const double nu = -chebyshev_at_w0(c, j - 2) / tj;
  return {mu * c.w0, nu, mu * c.w1};
}

// P_s(z), for tests and for the accuracy statement: the factor of mode z = lambda dt.
inline double chebyshev_factor(const ChebyshevStages &c, double z)
{
  const double w = c.w0 - c.w1 * z;
  const double tw =
      std::fabs(w) <= 1.0
          ? std::cos(c.stages * std::acos(w))
          : (w > 0.0 ? std::cosh(c.stages * std::acosh(w))
                     : (c.stages % 2 ? -1.0 : 1.0) * std::cosh(c.stages * std::acosh(-w)));
  return (1.0 + tw) / (1.0 + c.ts);
}

// Relaxation rate of the temperature difference of two isolated grains in contact:
// d(T_1 - T_2)/dt = -g (1/(c m_1) + 1/(c m_2)) (T_1 - T_2).
inline double two_grain_relaxation_rate(double conductance, double capacity, double mass_1,
                                        double mass_2)
{
  return conductance * (1.0 / (capacity * mass_1) + 1.0 / (capacity * mass_2));
}

} // namespace dryconv

#endif
