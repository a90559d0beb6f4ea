// Pure formulas of the rolling and twisting contact torques (fix contact/torques); their Hertz
// stiffnesses are in hertz_contact.h.
// Free functions so that unit tests can call them without a simulation.
#ifndef DRYCONV_CONTACT_TORQUE_LAW_H
#define DRYCONV_CONTACT_TORQUE_LAW_H

#include <cmath>

#include "hertz_contact.h" // the stiffnesses and caps of the torques

namespace dryconv {

// One step of an elastic-plastic spring-dashpot torque (the EPSD model of Ai, Chen, Rotter &
// Ooi, Powder Technol. 206, 269 (2011), used here for rolling and for twisting):
//   angle += rate dt;  M_spring = -k angle, capped at |M_spring| <= cap (then the elastic angle
//   is reset to -M_spring / k: the excess rotation is plastic and dissipates);
//   M_dashpot = -gamma rate while the spring is elastic, 0 while it slides.
// N components (3 for rolling, 1 for twisting). Returns true when the cap was reached.
//
// Energies of the step (TorqueEnergy): held = k |angle|^2 / 2 before it (the angle it starts
// from at this step's k); stored = |M_spring|^2 / (2 k) = k |angle|^2 / 2 after it;
// dissipated = gamma |rate|^2 dt by the dashpot (the work of its torque over the turned angle
// rate dt), or cap * slip at the cap, slip = |angle + rate dt| - cap / k the plastic part of
// the turned angle (the work of the capped torque over it).
//
// dt = 0 (a run's setup: the torques of the stored angles) is the limit dt -> 0+ of a step. A
// spring that slid in the last step sits on its cap to round-off, and LIGGGHTS moves the grains
// by an ulp between runs (x -> lamda -> x in write_restart and in the setup), so "k |angle| >
// cap" would switch the dashpot by the last bit (measured: 4e-3 torques of 2 of 300 grains).
// On the cap (to SETUP_CAP_TOLERANCE), the spring slides as the step would: if it is being
// loaded, angle . rate >= 0 (Ai et al.'s plastic loading condition).
constexpr double SETUP_CAP_TOLERANCE = 1e-9;

struct TorqueEnergy {
  double held = 0.0;
  double stored = 0.0;
  double dissipated = 0.0;
};

// The step, for a setup (AT_SETUP, dt = 0) or a real step. Written without branches (both
// outcomes computed, one selected), so that the fix's contact loop runs it in SIMD lanes: in a
// dense sheared flow a quarter of the springs slide (27 % of rolling, 27 % of twisting springs
// in the bench state), so a branch on the cap would mispredict often. Each outcome is the
// arithmetic of its own branch, term by term: same bits.
template <int N, bool AT_SETUP>
inline bool spring_dashpot_step(double *angle, const double *rate, double stiffness, double dashpot,
                                double cap, double dt, double *torque, TorqueEnergy *energy)
{
  double turned[N];
  double angle_sq = 0.0, held_sq = 0.0, rate_sq = 0.0, loading = 0.0;
  for (int k = 0; k < N; k++) {
    held_sq += angle[k] * angle[k];
    turned[k] = angle[k] + rate[k] * dt;
    angle_sq += turned[k] * turned[k];
    loading += turned[k] * rate[k];
    rate_sq += rate[k] * rate[k];
  }
  const double spring_sq = stiffness * stiffness * angle_sq, cap_sq = cap * cap;
  bool sliding = spring_sq > cap_sq;
  if (AT_SETUP && std::fabs(spring_sq - cap_sq) <= SETUP_CAP_TOLERANCE * cap_sq)
    sliding = loading >= 0.0;
  // At the cap: the elastic angle back on the cap, no dashpot. angle = 0 only on a zero cap
  // (coefficient 0): no torque.
  const double norm = std::sqrt(angle_sq);
  const bool turned_some = angle_sq > 0.0;
  const double ratio = cap / (turned_some ? stiffness * norm : 1.0);
  const double scale = turned_some ? ratio : 0.0;
  for (int k = 0; k < N; k++) {
    const double capped = turned[k] * scale;
    angle[k] = sliding ? capped : turned[k];
    torque[k] = sliding ? -stiffness * capped : -stiffness * turned[k] - dashpot * rate[k];
  }
  if (energy) {
    energy->held = 0.5 * stiffness * held_sq;
    const double elastic = scale * norm; // cap / k, without a second division
    // on the cap at a setup the slip is round-off of either sign: keep it >= 0
    const double slip = norm - elastic;
    energy->stored = sliding ? 0.5 * cap * elastic : 0.5 * stiffness * angle_sq;
    energy->dissipated = sliding ? cap * (slip > 0.0 ? slip : 0.0) : dashpot * rate_sq * dt;
  }
  return sliding;
}

template <int N>
inline bool spring_dashpot_torque(double *angle, const double *rate, double stiffness,
                                  double dashpot, double cap, double dt, double *torque,
                                  TorqueEnergy *energy = nullptr)
{
  return dt == 0.0 ? spring_dashpot_step<N, true>(angle, rate, stiffness, dashpot, cap, dt, torque,
                                                  energy)
                   : spring_dashpot_step<N, false>(angle, rate, stiffness, dashpot, cap, dt, torque,
                                                   energy);
}

// Keeps an accumulated rolling angle in the tangent plane of a contact whose normal turned, by
// removing its normal part. Its length shrinks by O(|dn|^2) per step (dn ~ omega dt ~ 1e-4
// here), far below the plastic slip at the cap.
inline void project_onto_plane(double *angle, const double *normal)
{
  const double along = angle[0] * normal[0] + angle[1] * normal[1] + angle[2] * normal[2];
  for (int k = 0; k < 3; k++) angle[k] -= along * normal[k];
}

} // namespace dryconv

#endif
