// The servo law and the fluctuating kinetic stress against closed forms.
#include <cmath>

#include <gtest/gtest.h>

#include "servo_law.h"

using dryconv::CellHeight;

namespace {

// A cell whose stress rises linearly as it is compressed: sigma(H) = target + K (H0 - H).
// The paper's law M Hddot = sigma - target is then a harmonic oscillator about H0 with
// angular frequency sqrt(K / M).
struct LinearCell {
  double target, stiffness, rest_height;
  double stress(double height) const { return target + stiffness * (rest_height - height); }
};

CellHeight advance(CellHeight cell, const LinearCell &law, double mass, double damp, double dt,
                   long steps)
{
  for (long n = 0; n < steps; n++) {
    cell = dryconv::servo_kick(cell, law.stress(cell.height), law.target, mass, damp, dt);
    cell = dryconv::servo_drift(cell, dt);
  }
  return cell;
}

} // namespace

TEST(ServoLaw, UndampedServoOscillatesWithTheHarmonicPeriod)
{
  const LinearCell law{1.0, 4.0, 10.0};
  const double mass = 1.0, amplitude = 0.1;
  const double period = 2.0 * M_PI * std::sqrt(mass / law.stiffness);
  const long steps = 20000;
  const double dt = period / steps;
  // Symplectic Euler: after one period the oscillator is back where it started, to O(dt^2).
  CellHeight cell = advance({law.rest_height + amplitude, 0.0}, law, mass, 0.0, dt, steps);
  EXPECT_NEAR(cell.height, law.rest_height + amplitude, 1e-4 * amplitude);
  // Half a period later it is at the other turning point.
  cell = advance(cell, law, mass, 0.0, dt, steps / 2);
  EXPECT_NEAR(cell.height, law.rest_height - amplitude, 1e-3 * amplitude);
}

TEST(ServoLaw, DampedServoDecaysAtHalfTheDampingRate)
{
  const LinearCell law{1.0, 100.0, 10.0};
  const double mass = 1.0, damp = 0.5, amplitude = 0.1;
  const double period = 2.0 * M_PI / std::sqrt(law.stiffness / mass - 0.25 * damp * damp);
  const long steps = 20000;
  const double dt = period / steps;
  const int periods = 4;
  CellHeight cell =
      advance({law.rest_height + amplitude, 0.0}, law, mass, damp, dt, periods * steps);
  // Hddot + damp Hdot + (K/M)(H - H0) = 0: the envelope decays as exp(-damp t / 2); the phase
  // shift of a damped oscillator started at rest is small for damp << omega.
  const double expected = amplitude * std::exp(-0.5 * damp * periods * period);
  EXPECT_NEAR(cell.height - law.rest_height, expected, 2e-3 * amplitude);
}

TEST(ServoLaw, ServoSettlesOnTheTargetStress)
{
  const LinearCell law{2.5, 30.0, 7.0};
  CellHeight cell = advance({9.0, 0.0}, law, 1.0, 2.0, 1e-3, 40000);
  EXPECT_NEAR(law.stress(cell.height), law.target, 1e-9);
  EXPECT_NEAR(cell.rate, 0.0, 1e-9);
}

TEST(ServoLaw, OverstressedCellExpands)
{
  const CellHeight cell = dryconv::servo_kick({5.0, 0.0}, 1.2, 1.0, 1.0, 0.0, 0.01);
  EXPECT_GT(cell.rate, 0.0);
  EXPECT_DOUBLE_EQ(cell.rate, 0.01 * 0.2);
}

// eta's term of one contact: r_y^2 [gamma_n n_y^2 + gamma_t (1 - n_y^2)] (servo_law.h).
TEST(DilationViscosity, AxialAndTransverseContacts)
{
  const double gamma_n = 3.0, gamma_t = 0.7, r = 1.1;
  // along y: the dilation compresses the contact, the normal dashpot alone resists
  EXPECT_DOUBLE_EQ(dryconv::dilation_viscosity_term(gamma_n, gamma_t, r, 1.0), r * r * gamma_n);
  EXPECT_DOUBLE_EQ(dryconv::dilation_viscosity_term(gamma_n, gamma_t, -r, -1.0), r * r * gamma_n);
  // in the x-z plane: no relative velocity at all
  EXPECT_EQ(dryconv::dilation_viscosity_term(gamma_n, gamma_t, 0.0, 0.0), 0.0);
  // at 45 degrees: half the relative velocity normal, half tangential
  const double c = std::sqrt(0.5);
  EXPECT_NEAR(dryconv::dilation_viscosity_term(gamma_n, gamma_t, r * c, c),
              0.25 * r * r * (gamma_n + gamma_t), 1e-15);
}

TEST(DilationViscosity, IsotropicAverageIsAFifthAndTwoFifteenths)
{
  // Over isotropic directions n_y is uniform in [-1, 1]: <n_y^4> = 1/5, <n_y^2 (1 - n_y^2)> =
  // 2/15, so <term> = r^2 (gamma_n / 5 + 2 gamma_t / 15). Midpoint rule, error O(1/n^2).
  const double gamma_n = 2.0, gamma_t = 0.5, r = 0.9;
  const int n = 200000;
  double sum = 0.0;
  for (int k = 0; k < n; k++) {
    const double ny = -1.0 + (k + 0.5) * 2.0 / n;
    sum += dryconv::dilation_viscosity_term(gamma_n, gamma_t, r * ny, ny);
  }
  EXPECT_NEAR(sum / n, r * r * (gamma_n / 5.0 + 2.0 * gamma_t / 15.0), 1e-9);
}

TEST(FluctuationStress, MatchesAHandSumOverThreeGrains)
{
  const double mass[3] = {1.0, 2.0, 0.5};
  const double w[3][3] = {{0.1, -0.2, 0.05}, {-0.3, 0.4, 0.0}, {0.2, 0.1, -0.1}};
  double moments[dryconv::MOMENT_COUNT] = {0.0};
  for (int i = 0; i < 3; i++)
    dryconv::add_velocity_moments(moments, mass[i], w[i][0], w[i][1], w[i][2]);

  // Mass-weighted mean, then the sums of m (w - mean)(w - mean) by hand.
  double total = 3.5, mean[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) mean[k] += mass[i] * w[i][k] / total;
  double yy = 0.0, xy = 0.0, ke = 0.0;
  for (int i = 0; i < 3; i++) {
    const double f[3] = {w[i][0] - mean[0], w[i][1] - mean[1], w[i][2] - mean[2]};
    yy += mass[i] * f[1] * f[1];
    xy += mass[i] * f[0] * f[1];
    ke += 0.5 * mass[i] * (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  }
  const double volume = 8.0;
  const dryconv::FluctuationStress s = dryconv::fluctuation_stress(moments, volume);
  EXPECT_NEAR(s.yy, yy / volume, 1e-15);
  EXPECT_NEAR(s.xy, xy / volume, 1e-15);
  EXPECT_NEAR(s.kinetic, ke, 1e-15);
}

TEST(FluctuationStress, UniformDriftCarriesNoKineticStress)
{
  double moments[dryconv::MOMENT_COUNT] = {0.0};
  for (int i = 0; i < 5; i++) dryconv::add_velocity_moments(moments, 1.0 + i, 0.3, -0.7, 0.2);
  const dryconv::FluctuationStress s = dryconv::fluctuation_stress(moments, 1.0);
  EXPECT_NEAR(s.yy, 0.0, 1e-14);
  EXPECT_NEAR(s.xy, 0.0, 1e-14);
  EXPECT_NEAR(s.kinetic, 0.0, 1e-14);
}
