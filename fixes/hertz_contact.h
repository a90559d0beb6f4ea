// The Hertz contact of two elastic spheres: the effective moduli and radius, the contact radius
// and the stiffnesses that our fixes (energy/budget, contact/torques, heat/contact_conduction)
// need. Pure functions, one place: the pair style's own law (LIGGGHTS 3.8's
// `pair_style gran model hertz tangential history`, installed headers normal_model_hertz.h and
// tangential_model_history.h, coefficients from global_properties.cpp of
// CFDEMproject/LIGGGHTS-PUBLIC) and the twisting of a circular contact (Johnson, Contact
// Mechanics, 1985), with the two shear moduli named apart: they are different quantities.
#ifndef DRYCONV_HERTZ_CONTACT_H
#define DRYCONV_HERTZ_CONTACT_H

#include <cmath>

namespace dryconv {

// --- effective material constants of a pair of grains ------------------------------------------

// 1/Y* = (1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j (global_properties.cpp, createYeff; Johnson's E*).
inline double effective_youngs_modulus(double yi, double nui, double yj, double nuj)
{
  return 1.0 / ((1.0 - nui * nui) / yi + (1.0 - nuj * nuj) / yj);
}

// Mindlin's G* of the tangential spring, k_t = 8 G* a (global_properties.cpp, createGeff):
// 1/G* = 2 (2 - nu_i)(1 + nu_i)/Y_i + 2 (2 - nu_j)(1 + nu_j)/Y_j = (2 - nu_i)/G_i + (2 - nu_j)/G_j
// with G = Y/(2(1+nu)).
inline double mindlin_effective_shear_modulus(double yi, double nui, double yj, double nuj)
{
  return 1.0 / (2.0 * (2.0 - nui) * (1.0 + nui) / yi + 2.0 * (2.0 - nuj) * (1.0 + nuj) / yj);
}

// Johnson's G* of a twisted circular contact, M = 16/3 G* a^3 theta (Contact Mechanics, 1985,
// torsion of a circular contact without slip): 1/G* = 1/G_i + 1/G_j, G = Y/(2(1+nu)).
inline double johnson_effective_shear_modulus(double yi, double nui, double yj, double nuj)
{
  return 1.0 / (2.0 * (1.0 + nui) / yi + 2.0 * (1.0 + nuj) / yj);
}

// R* = R_i R_j / (R_i + R_j) (pair_gran_base.h).
inline double effective_radius(double ri, double rj)
{
  return ri * rj / (ri + rj);
}

// beta = ln(e) / sqrt(ln(e)^2 + pi^2) (global_properties.cpp, createBetaEff); <= 0, 0 for e = 1.
inline double damping_beta(double restitution)
{
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + M_PI * M_PI);
}

// --- one contact at overlap delta --------------------------------------------------------------

// Contact radius a = sqrt(R* delta) (normal_model_hertz.h's sqrtval).
inline double hertz_contact_radius(double reff, double overlap)
{
  return std::sqrt(reff * overlap);
}

// k_n = 4/3 Y* a: the elastic normal force is k_n delta = 4/3 Y* sqrt(R*) delta^3/2
// (normal_model_hertz.h; the paper's F_n = E a^3 / d with Y* = 3E/16, see cases/params.py).
inline double hertz_normal_stiffness(double ystar, double contact_radius)
{
  return 4.0 / 3.0 * ystar * contact_radius;
}

// F_n = 4/3 Y* a^3 / R*, the same force written with a.
inline double hertz_normal_force(double ystar, double reff, double contact_radius)
{
  return 4.0 / 3.0 * ystar * contact_radius * contact_radius * contact_radius / reff;
}

// a F_n = 4/3 Y* R* delta^2 (with a^2 = R* delta: no square root), the scale of the torque caps.
inline double hertz_normal_force_times_radius(double ystar, double reff, double overlap)
{
  return 4.0 / 3.0 * ystar * reff * overlap * overlap;
}

// S_n = 2 Y* a, the normal stiffness that sets the normal damping (normal_model_hertz.h).
inline double hertz_damping_stiffness(double ystar, double contact_radius)
{
  return 2.0 * ystar * contact_radius;
}

// k_t = S_t = 8 G* a with Mindlin's G* (normal_model_hertz.h; tangential_model_history.h uses
// it as the spring's stiffness).
inline double mindlin_tangential_stiffness(double mindlin_gstar, double contact_radius)
{
  return 8.0 * mindlin_gstar * contact_radius;
}

// Elastic energy of the Hertz normal spring: U = int_0^delta F(s) ds with F = k delta^3/2,
// i.e. 2/5 F delta = 8/15 Y* sqrt(R*) delta^5/2.
inline double hertz_elastic_energy(double elastic_force, double overlap)
{
  return 0.4 * elastic_force * overlap;
}

// Elastic torque stiffnesses of a circular contact of radius a (Johnson, Contact Mechanics,
// 1985): tilting it, M = 4/3 E* a^3 theta with E* = Y*; twisting it without slip,
// M = 16/3 G* a^3 theta with Johnson's G*.
inline double rolling_stiffness(double ystar, double contact_radius)
{
  return 4.0 / 3.0 * ystar * contact_radius * contact_radius * contact_radius;
}

inline double twisting_stiffness(double johnson_gstar, double contact_radius)
{
  return 16.0 / 3.0 * johnson_gstar * contact_radius * contact_radius * contact_radius;
}

// The pair's Hertz contact at overlap delta (normal_model_hertz.h), with its damping:
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
// (both >= 0 since beta <= 0), m* = m_i m_j / (m_i + m_j) (pair_gran_base.h).
struct HertzContact {
  double kn;      // F_n elastic / delta
  double kt;      // tangential stiffness
  double gamma_n; // normal damping coefficient: F_n damping = -gamma_n v_n
  double gamma_t; // tangential damping coefficient: F_t damping = -gamma_t v_t,rel
};

inline HertzContact hertz_contact(double ystar, double mindlin_gstar, double beta, double reff,
                                  double meff, double overlap)
{
  const double sqrt_five_sixths = 0.91287092917527685576161630466800355658790782499663875;
  const double a = hertz_contact_radius(reff, overlap);
  const double sn = hertz_damping_stiffness(ystar, a);
  const double st = mindlin_tangential_stiffness(mindlin_gstar, a);
  HertzContact c;
  c.kn = hertz_normal_stiffness(ystar, a);
  c.kt = st;
  c.gamma_n = -2.0 * sqrt_five_sixths * beta * std::sqrt(sn * meff);
  c.gamma_t = -2.0 * sqrt_five_sixths * beta * std::sqrt(st * meff);
  return c;
}

// U_n of the pair's elastic normal spring at `overlap` (> 0).
inline double hertz_elastic_energy_at(double ystar, double reff, double overlap)
{
  const double kn = hertz_normal_stiffness(ystar, hertz_contact_radius(reff, overlap));
  return hertz_elastic_energy(kn * overlap, overlap);
}

} // namespace dryconv

#endif
