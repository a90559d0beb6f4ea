// Pure formulas of contact conduction with a mean gradient across periodic boundaries
// (fix heat/contact_conduction). Free functions so that unit tests can call them.
#ifndef DRYCONV_HEAT_CONDUCTION_LAW_H
#define DRYCONV_HEAT_CONDUCTION_LAW_H

#include <cmath>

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

// Advection in theta = T - G y: a grain that moves by dy = v_y dt keeps its temperature, so
// theta changes by -G v_y dt (shift = G dt).
inline double advected_theta_change(double shift, double vy)
{
  return -shift * vy;
}

// Explicit sub-steps for one mechanical step dt: the update theta_i += dt_s sum_j g (T_j-T_i) /
// (c m_i) keeps every new temperature a convex combination of old ones (no over-shoot: a
// discrete maximum principle) when dt_s max_i(r_i) <= 1, r_i = sum_j g_ij / (c m_i). We take
// half of that bound so that no mode oscillates either: every mode rate lambda of the network
// is at most 2 max_i r_i (Gershgorin's theorem on the rows of M^-1 L), so each mode's factor
// 1 - dt_s lambda per sub-step stays in [0, 1] (at dt_s r = 1 two equal grains would swap
// temperatures at every sub-step, forever).
inline int conduction_substeps(double dt, double max_rate)
{
  const double limit = 0.5;
  const double n = std::ceil(dt * max_rate / limit);
  return n < 1.0 ? 1 : static_cast<int>(n);
}

// Relaxation rate of the temperature difference of two isolated grains in contact:
// d(T_1 - T_2)/dt = -g (1/(c m_1) + 1/(c m_2)) (T_1 - T_2).
inline double two_grain_relaxation_rate(double conductance, double capacity, double mass_1,
                                        double mass_2)
{
  return conductance * (1.0 / (capacity * mass_1) + 1.0 / (capacity * mass_2));
}

}  // namespace dryconv

#endif
