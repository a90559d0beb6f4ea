// Pure formulas of fix displacement/y: the grains' y displacement as the heat fields advect it,
// its moments, and what Eq. (3) of Rognon & Einav, PRL 105, 218301 (2010) makes of them.
//
// A grain that does not conduct keeps its temperature, so theta_i = T_i - G y_i = -G dy_i, dy_i
// its y displacement since the heat started (unwrapped through the periodic boundary, without
// the servo's affine rescale of y: fix heat/contact_conduction's advect()). Eq. (3),
// q_conv = rho c nu Cov(T~, v~_y), then becomes q_conv / (q_s tau) = rho nu Cov(dy, v_y)
// (units d = m = sigma_yy = k_s = 1, so tau = c and q_s = G), and Cov(dy, v_y) is
// (1/2) d Var(dy)/dt: the convective flux of a non-conducting field is the self-diffusion.
#ifndef DRYCONV_DISPLACEMENT_LAW_H
#define DRYCONV_DISPLACEMENT_LAW_H

namespace dryconv {

// One step's y displacement: dt times v_y at the half step (what velocity Verlet moved y by).
// fix heat/contact_conduction advects theta by advected_theta_change(G dt, v_y) = -(G dt) v_y,
// so with G = 1 theta = -dy holds bit for bit.
inline double displacement_step(double dt, double vy)
{
  return dt * vy;
}

// The sums over grains behind the statistics (reduced over ranks as one array).
enum DisplacementSum {
  SUM_MASS,    // sum m
  SUM_M_DY,    // sum m dy
  SUM_M_DY2,   // sum m dy^2
  SUM_M_VY,    // sum m v_y
  SUM_M_DY_VY, // sum m dy v_y
  SUM_COUNT,   // number of grains
  SUM_DY2,     // sum dy^2
  DISPLACEMENT_SUMS
};

inline void add_displacement_sums(double *sums, double mass, double dy, double vy)
{
  sums[SUM_MASS] += mass;
  sums[SUM_M_DY] += mass * dy;
  sums[SUM_M_DY2] += mass * dy * dy;
  sums[SUM_M_VY] += mass * vy;
  sums[SUM_M_DY_VY] += mass * dy * vy;
  sums[SUM_COUNT] += 1.0;
  sums[SUM_DY2] += dy * dy;
}

struct DisplacementStatistics {
  double mean = 0.0;               // <dy>, mass-weighted
  double mean_square = 0.0;        // <dy^2>, mass-weighted
  double variance = 0.0;           // <dy^2> - <dy>^2, mass-weighted
  double mean_square_number = 0.0; // <dy^2>, each grain counted once
  double covariance_vy = 0.0;      // <dy v_y> - <dy><v_y>, mass-weighted: (1/2) d variance/dt
};

// The statistics of the summed grains (all zero for no grains). The variance and covariance
// are formed from the centred sums, as compute heat/fluxes forms Eq. (3)'s covariance.
inline DisplacementStatistics displacement_statistics(const double *sums)
{
  DisplacementStatistics s;
  const double mass = sums[SUM_MASS];
  if (!(mass > 0.0) || !(sums[SUM_COUNT] > 0.0)) return s;
  s.mean = sums[SUM_M_DY] / mass;
  s.mean_square = sums[SUM_M_DY2] / mass;
  s.variance = (sums[SUM_M_DY2] - sums[SUM_M_DY] * s.mean) / mass;
  s.mean_square_number = sums[SUM_DY2] / sums[SUM_COUNT];
  s.covariance_vy = (sums[SUM_M_DY_VY] - sums[SUM_M_DY] * sums[SUM_M_VY] / mass) / mass;
  return s;
}

// Eq. (3) of Rognon & Einav (2010) for a field that does not conduct (theta = -G dy):
// q_conv / (q_s tau) = rho nu Cov(dy, v_y), rho nu = M / V the grains' mass per cell volume
// (6 nu / pi for grains of density 6 / pi).
inline double eq3_flux_per_tau(double mass_per_volume, double covariance_vy)
{
  return mass_per_volume * covariance_vy;
}

} // namespace dryconv

#endif
