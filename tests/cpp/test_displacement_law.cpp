// The displacement step, the moments of fix displacement/y and Eq. (3) for a non-conducting
// field, against hand sums and closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "displacement_law.h"
#include "heat_conduction_law.h"
#include "heat_flux_law.h"

namespace {
const double TOL = 1e-14; // relative: a few round-offs of sums over three grains

double sums_of(const double *mass, const double *dy, const double *vy, int n, double *sums)
{
  for (int k = 0; k < dryconv::DISPLACEMENT_SUMS; k++) sums[k] = 0.0;
  for (int i = 0; i < n; i++) dryconv::add_displacement_sums(sums, mass[i], dy[i], vy[i]);
  return sums[dryconv::SUM_MASS];
}
} // namespace

TEST(DisplacementLaw, ThetaOfUnitGradientIsMinusTheDisplacementBitForBit)
{
  // fix heat/contact_conduction advects theta by advected_theta_change(G dt, v_y); with G = 1
  // the two integrations are each other's negatives exactly, step after step.
  const double dt = 3.7e-3, gradient = 1.0;
  double dy = 0.0, theta = 0.0;
  for (int step = 0; step < 1000; step++) {
    const double vy = std::sin(0.37 * step) * 1.3;
    dy += dryconv::displacement_step(dt, vy);
    theta += dryconv::advected_theta_change(gradient * dt, vy);
    ASSERT_EQ(theta, -dy);
  }
}

TEST(DisplacementLaw, ConstantVelocityGivesVelocityTimesTime)
{
  const double dt = 0.25, vy = -1.5; // both exact in binary: so is every partial sum
  double dy = 0.0;
  for (int step = 0; step < 64; step++) dy += dryconv::displacement_step(dt, vy);
  EXPECT_EQ(dy, vy * 64 * dt);
}

TEST(DisplacementLaw, MomentsOfThreeGrainsMatchHandSums)
{
  const double mass[3] = {1.0, 2.0, 3.0}, dy[3] = {0.5, -1.0, 2.0}, vy[3] = {0.1, 0.3, -0.2};
  double sums[dryconv::DISPLACEMENT_SUMS];
  sums_of(mass, dy, vy, 3, sums);
  const dryconv::DisplacementStatistics s = dryconv::displacement_statistics(sums);
  // by hand: M = 6, sum m dy = 0.5 - 2 + 6 = 4.5, sum m dy^2 = 0.25 + 2 + 12 = 14.25,
  // sum m vy = 0.1 + 0.6 - 0.6 = 0.1, sum m dy vy = 0.05 - 0.6 - 1.2 = -1.75,
  // sum dy^2 = 0.25 + 1 + 4 = 5.25
  const double mean = 4.5 / 6.0, mean_square = 14.25 / 6.0;
  EXPECT_NEAR(s.mean, mean, TOL);
  EXPECT_NEAR(s.mean_square, mean_square, TOL);
  EXPECT_NEAR(s.variance, mean_square - mean * mean, TOL);
  EXPECT_NEAR(s.mean_square_number, 5.25 / 3.0, TOL);
  EXPECT_NEAR(s.covariance_vy, -1.75 / 6.0 - mean * (0.1 / 6.0), TOL);
}

TEST(DisplacementLaw, NoGrainsGiveZeros)
{
  double sums[dryconv::DISPLACEMENT_SUMS] = {0.0};
  const dryconv::DisplacementStatistics s = dryconv::displacement_statistics(sums);
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_EQ(s.variance, 0.0);
  EXPECT_EQ(s.mean_square_number, 0.0);
  EXPECT_EQ(s.covariance_vy, 0.0);
}

TEST(DisplacementLaw, CovarianceIsHalfTheRateOfTheVariance)
{
  // Grains drifting at constant, different v_y: Var(dy)(t) = t^2 Var(v), so (1/2) dVar/dt =
  // t Var(v) = Cov(dy, v).
  const double mass[3] = {1.0, 1.5, 0.5}, vy[3] = {0.2, -0.1, 0.7};
  const double t = 3.0, h = 1e-4;
  double dy[3], sums[dryconv::DISPLACEMENT_SUMS];
  auto variance_at = [&](double time) {
    for (int i = 0; i < 3; i++) dy[i] = vy[i] * time;
    sums_of(mass, dy, vy, 3, sums);
    return dryconv::displacement_statistics(sums).variance;
  };
  const double rate = (variance_at(t + h) - variance_at(t - h)) / (2.0 * h); // exact: quadratic
  variance_at(t);
  const double covariance = dryconv::displacement_statistics(sums).covariance_vy;
  EXPECT_NEAR(0.5 * rate, covariance, 1e-9 * std::fabs(covariance));
}

TEST(DisplacementLaw, Eq3OfANonConductingFieldIsTheCovarianceTimesMassPerVolume)
{
  // compute heat/fluxes forms q_conv_eq3 = c Cov_m(theta, v) M / V in units of -k_s G; with
  // theta = -G dy that is tau (M/V) Cov_m(dy, v) (k_s = 1, tau = c).
  const double mass[3] = {1.0, 2.0, 3.0}, dy[3] = {0.5, -1.0, 2.0}, vy[3] = {0.1, 0.3, -0.2};
  const double gradient = 2.5, capacity = 40.0, volume = 7.0;
  double sums[dryconv::DISPLACEMENT_SUMS];
  const double total_mass = sums_of(mass, dy, vy, 3, sums);
  double m_theta = 0.0, m_theta_vy = 0.0, m_vy = 0.0;
  for (int i = 0; i < 3; i++) {
    const double theta = -gradient * dy[i];
    m_theta += mass[i] * theta;
    m_theta_vy += mass[i] * theta * vy[i];
    m_vy += mass[i] * vy[i];
  }
  const double q_eq3 = dryconv::in_solid_units(
      capacity * (m_theta_vy - m_theta * m_vy / total_mass) / volume, 1.0, gradient);
  const double covariance = dryconv::displacement_statistics(sums).covariance_vy;
  EXPECT_NEAR(q_eq3 / capacity, dryconv::eq3_flux_per_tau(total_mass / volume, covariance),
              TOL * std::fabs(q_eq3 / capacity));
  // a growing spread (Cov(dy, v) > 0) carries heat from hot to cold (q > 0); here the spread
  // shrinks, and the flux has the other sign
  EXPECT_LT(covariance, 0.0);
  EXPECT_LT(q_eq3, 0.0);
}
