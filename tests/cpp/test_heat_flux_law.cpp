// Sign conventions of the heat flux terms.
#include <gtest/gtest.h>

#include "heat_conduction_law.h"
#include "heat_flux_law.h"

TEST(HeatFluxLaw, FourierConductionInASolidIsOneQs)
{
  // A column of grains 1 apart along y, T = G y: each contact carries g G downwards.
  const double gradient = 3.0, conductance = 0.5;
  const double term = dryconv::conduction_flux_term(conductance, gradient * 1.0, 1.0);
  EXPECT_DOUBLE_EQ(term, -conductance * gradient); // heat goes down the gradient
  // per unit volume of one contact per unit cell, and conductance = k: q = q_s
  EXPECT_DOUBLE_EQ(dryconv::in_solid_units(term, conductance, gradient), 1.0);
}

TEST(HeatFluxLaw, HotGrainsMovingDownConvectHeatFromHotToCold)
{
  // G > 0: the top is hot. A grain hotter than the mean (T > 0) moving down (vy < 0).
  const double q = dryconv::convection_flux_term(1.0, 2.0, 0.5, -0.1);
  EXPECT_LT(q, 0.0);
  EXPECT_GT(dryconv::in_solid_units(q, 1.0, 1.0), 0.0);
}

TEST(HeatFluxLaw, MeasuredAndConductedHeatShareTheContactsJump)
{
  // Two grains 0.3 apart in y (j above i), theta_i = 0.2, theta_j = -0.1, G = 2: T_j - T_i =
  // 2 * 0.3 - 0.1 - 0.2 = 0.3. The conduction moves g * 0.3 into i; the flux density sums
  // phi r_y with r_y = y_i - y_j = -0.3.
  const double g = 1.5, gradient = 2.0, dy = 0.3, theta_i = 0.2, theta_j = -0.1;
  const double jump = dryconv::contact_temperature_difference(gradient, dy, theta_i, theta_j);
  EXPECT_NEAR(jump, 0.3, 1e-15);
  const double flow = dryconv::contact_heat_flow(g, gradient, dy, theta_i, theta_j);
  EXPECT_EQ(flow, g * jump);
  EXPECT_EQ(dryconv::conduction_flux_term(g, jump, dy), flow * (-dy));
  // heat flows from the hotter j (above) into i: downwards, a negative term along y
  EXPECT_GT(flow, 0.0);
  EXPECT_LT(dryconv::conduction_flux_term(g, jump, dy), 0.0);
}
