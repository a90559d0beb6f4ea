// The Hertz contact quantities (fixes/hertz_contact.h) against closed forms.
#include <cmath>

#include <gtest/gtest.h>

#include "hertz_contact.h"

TEST(HertzContact, TheTwoShearModuliAreDifferentQuantities)
{
  // Equal grains, G = Y / (2 (1 + nu)): Johnson's twisting G* = G/2, Mindlin's = G / (2 (2 - nu))
  const double y = 341.25, nu = 0.3, g = y / (2.0 * (1.0 + nu));
  EXPECT_NEAR(dryconv::johnson_effective_shear_modulus(y, nu, y, nu), 0.5 * g, 1e-12);
  EXPECT_NEAR(dryconv::mindlin_effective_shear_modulus(y, nu, y, nu), g / (2.0 * (2.0 - nu)),
              1e-12);
  // with nu = 0 Mindlin's is half of Johnson's (1/G* = 2/G_i + 2/G_j)
  EXPECT_NEAR(dryconv::mindlin_effective_shear_modulus(y, 0.0, y, 0.0),
              0.5 * dryconv::johnson_effective_shear_modulus(y, 0.0, y, 0.0), 1e-12);
}

TEST(HertzContact, EffectiveRadiusAndStiffnesses)
{
  EXPECT_DOUBLE_EQ(dryconv::effective_radius(0.5, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(dryconv::effective_radius(1.0, 3.0), 0.75);
  const double ystar = 187.5, reff = 0.25, delta = 1e-3;
  const double a = dryconv::hertz_contact_radius(reff, delta);
  EXPECT_NEAR(a, std::sqrt(reff * delta), 1e-15);
  // k_n delta is the force 4/3 Y* a^3 / R*, and a F_n = 4/3 Y* R* delta^2
  EXPECT_NEAR(dryconv::hertz_normal_stiffness(ystar, a) * delta,
              dryconv::hertz_normal_force(ystar, reff, a), 1e-12);
  EXPECT_NEAR(dryconv::hertz_normal_force_times_radius(ystar, reff, delta),
              a * dryconv::hertz_normal_force(ystar, reff, a), 1e-12);
  EXPECT_DOUBLE_EQ(dryconv::mindlin_tangential_stiffness(70.0, 0.5), 280.0);
  EXPECT_DOUBLE_EQ(dryconv::hertz_damping_stiffness(187.5, 0.5), 187.5);
  // U_n = 8/15 Y* sqrt(R*) delta^5/2
  EXPECT_NEAR(dryconv::hertz_elastic_energy_at(ystar, reff, delta),
              8.0 / 15.0 * ystar * std::sqrt(reff) * std::pow(delta, 2.5), 1e-15);
}
