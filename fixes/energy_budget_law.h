// Pure formulas of the energy budget of a granular contact (fix energy/budget).
// Free functions so that unit tests can call them without a simulation.
//
// They restate what LIGGGHTS 3.8 computes for `pair_style gran model hertz tangential history`
// (installed headers /usr/include/liggghts/normal_model_hertz.h, tangential_model_history.h,
// surface_model_default.h, pair_gran_base.h; coefficients from global_properties.cpp of
// CFDEMproject/LIGGGHTS-PUBLIC), so that the energy the fix books per contact is the energy the
// pair's forces actually exchange.
#ifndef DRYCONV_ENERGY_BUDGET_LAW_H
#define DRYCONV_ENERGY_BUDGET_LAW_H

#include <cmath>

#include "hertz_contact.h"

namespace dryconv {

// --- one step of the incremental tangential spring (tangential_model_history.h) ----------------

// The pair, each step (shearupdate), with xi the spring (history "shear"), v_t the tangential
// relative velocity of the contact points, n the contact normal and F_n the normal force
// INCLUDING its damping part:
//   xi_a = xi_old + v_t dt;             (a: loaded)
//   xi_b = xi_a - (xi_a . n) n;         (b: projected onto the new tangent plane, not rotated)
//   if k_t |xi_b| > mu |F_n|:  xi = xi_b mu |F_n| / (k_t |xi_b|),  F_t = -k_t xi  (sliding: the
//                                                                  damping is then dropped)
//   else:                      xi = xi_b,  F_t = -k_t xi - gamma_t v_t       (the Coulomb test
//                                                                  ignores the damping force)
// Energy of the spring U_t = 1/2 k_t |xi|^2, with k_t the stiffness of this step. Over one step,
// with f = k_t xi the spring force before (old) and after, the work the grains do on it is taken
// as the trapezoid W = (f_old + f) / 2 . (v_t dt) (what velocity Verlet's half-kicks with the
// two forces amount to), and W = Delta U_t + projection + sliding - source EXACTLY, with
//   source     = 1/2 (k_t - k_t,old) xi . xi_old   the energy the spring gains because k_t
//                                                  changes with the overlap at fixed xi: the
//                                                  incremental spring is not conservative;
//   projection = 1/2 (xi_a - xi_b) . (f + f_old) = 1/2 k_t,old (xi_old . n)^2 >= 0, lost by
//                                                  projecting instead of rotating;
//   sliding    = 1/2 (xi_b - xi) . (f + f_old)     the Coulomb slip times the mean spring force.
// (Algebra: Delta U_t = 1/2 (xi - xi_old).(f + f_old) + source; v_t dt = xi_a - xi_old;
// v_t . n = 0 because v_t is tangential.)
struct SpringStep {
  double xi[3]; // the spring after the step (what the pair stores)
  bool sliding;
  double work;          // W
  double energy_change; // Delta U_t
  double source;
  double projection;
  double slide;
};

inline SpringStep spring_step(const double xi_old[3], double kt_old, const double vt[3],
                              const double n[3], double dt, double kt, double mu,
                              double normal_force)
{
  SpringStep s;
  double xa[3], xb[3];
  for (int d = 0; d < 3; d++) xa[d] = xi_old[d] + vt[d] * dt;
  const double along = xa[0] * n[0] + xa[1] * n[1] + xa[2] * n[2];
  for (int d = 0; d < 3; d++) xb[d] = xa[d] - along * n[d];
  const double mag = std::sqrt(xb[0] * xb[0] + xb[1] * xb[1] + xb[2] * xb[2]);
  const double shear_force = kt * mag;
  const double friction_force = mu * std::fabs(normal_force);
  s.sliding = shear_force > friction_force;
  for (int d = 0; d < 3; d++) s.xi[d] = xb[d];
  if (s.sliding) {
    if (mag != 0.0) {
      // the pair's arithmetic: F_t = -k_t xi_b ratio, then xi = -F_t / k_t
      const double ratio = friction_force / shear_force;
      for (int d = 0; d < 3; d++) s.xi[d] = -(-(kt * xb[d]) * ratio) / kt;
    }
  }
  double f_sum[3], xi_dot_old = 0.0, u = 0.0, u_old = 0.0;
  for (int d = 0; d < 3; d++) {
    f_sum[d] = kt * s.xi[d] + kt_old * xi_old[d];
    xi_dot_old += s.xi[d] * xi_old[d];
    u += s.xi[d] * s.xi[d];
    u_old += xi_old[d] * xi_old[d];
  }
  s.energy_change = 0.5 * kt * u - 0.5 * kt_old * u_old;
  s.source = 0.5 * (kt - kt_old) * xi_dot_old;
  s.work = 0.0;
  s.projection = 0.0;
  s.slide = 0.0;
  for (int d = 0; d < 3; d++) {
    s.work += 0.5 * f_sum[d] * vt[d] * dt;
    s.projection += 0.5 * (xa[d] - xb[d]) * f_sum[d];
    s.slide += 0.5 * (xb[d] - s.xi[d]) * f_sum[d];
  }
  return s;
}

// --- time integrals consistent with velocity Verlet --------------------------------------------

// Velocity Verlet (fix nve/sphere) kicks with F^k over [t_k - dt/2, t_k + dt/2], so the kinetic
// energy obeys exactly  K^{k+1/2} - K^{k-1/2} = dt sum_i F_i^k . v_i^k  with v^k the full-step
// velocity, and  K^N - K^0 = dt [P^0/2 + P^1 + ... + P^{N-1} + P^N/2] + O(dt^2 |F|^2/m) at the
// two ends, P^k = sum_i F_i^k . v_i^k. The work of each force is therefore booked with its
// power at full steps, integrated by the trapezoidal rule. Several runs chain: each starts a
// new trapezoid from its setup power.
class TrapezoidIntegral {
 public:
  // A run starts: the setup power P^0 (whatever was integrated before is kept).
  void start(double power, double dt)
  {
    banked_ = value();
    sum_ = 0.0;
    first_half_ = 0.5 * dt * power;
    last_half_ = first_half_;
  }
  // A step ends with power P^k.
  void add(double power, double dt)
  {
    sum_ += dt * power;
    last_half_ = 0.5 * dt * power;
  }
  // A correction of the integral already taken (e.g. of a past power, now known better).
  void correct(double energy) { sum_ += energy; }
  double value() const { return banked_ + sum_ - last_half_ + first_half_; }

 private:
  double banked_ = 0.0, sum_ = 0.0, first_half_ = 0.0, last_half_ = 0.0;
};

} // namespace dryconv

#endif
