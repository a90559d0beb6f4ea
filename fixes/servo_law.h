// Pure formulas of the normal-stress servo and of the fluctuating kinetic stress.
// Free functions so that unit tests can call them without a simulation.
#ifndef DRYCONV_SERVO_LAW_H
#define DRYCONV_SERVO_LAW_H

namespace dryconv {

struct CellHeight {
  double height; // H, cell size along y (the gradient direction)
  double rate;   // dH/dt
};

// One step of the height servo of Rognon & Einav, PRL 105, 218301 (2010), note [13]:
//   M Hddot = sigma_yy - sigma_target - M * damp_rate * Hdot,
// M a mass per unit area of the cell's cross-section (the paper: M = 1 in units of m/d^2).
// sigma_yy is compressive-positive, so an over-stressed cell expands. damp_rate = 0 is the
// paper's law; a positive value is used only while a dilute packing is compressed.
// Semi-implicit (symplectic) Euler over a step dt (the servo may act every n-th time step,
// dt = n times the time step): the rate is kicked, then the height drifted with the new rate.
inline CellHeight servo_kick(CellHeight cell, double sigma_yy, double sigma_target,
                             double areal_mass, double damp_rate, double dt)
{
  const double accel = (sigma_yy - sigma_target) / areal_mass;
  cell.rate = (cell.rate + dt * accel) / (1.0 + damp_rate * dt);
  return cell;
}

inline CellHeight servo_drift(CellHeight cell, double dt)
{
  cell.height += dt * cell.rate;
  return cell;
}

// The servo's own damping (`dilation_damping contacts`): the contacts' dashpots resisting the
// cell's affine dilation. The grains' velocities leave the dilation u_y = Hdot (y - y_c) / H
// out (the servo rescales y instead), so no contact feels it; were they to carry it, a contact
// of branch r = x_i - x_j would see the relative velocity (Hdot/H) r_y e_y, of normal part
// (Hdot/H) r_y n_y, and its normal and tangential dashpots (F = -gamma_n v_n - gamma_t v_t,
// hertz_contact.h) would add to the virial sum r . F in y the amount
//   -(Hdot/H) r_y^2 [gamma_n n_y^2 + gamma_t (1 - n_y^2)].
// Summed over contacts and divided by V this is -eta Hdot/H, eta the dilation viscosity; the
// law becomes M Hddot = sigma_yy - sigma_target - eta Hdot/H, i.e. a damping rate
// eta / (M H). It is, on average, the damping that images moving at dH/dt used to give the
// contacts across y alone (the crossing contacts of branch r_y are the fraction r_y / H of
// all, each seeing H/r_y times the relative velocity).
inline double dilation_viscosity_term(double gamma_n, double gamma_t, double branch_y,
                                      double normal_y)
{
  const double ny2 = normal_y * normal_y;
  return branch_y * branch_y * (gamma_n * ny2 + gamma_t * (1.0 - ny2));
}

// Mass-weighted velocity moments of the grains, summed over atoms (then over ranks), about the
// mean flow of a sheared, dilating cell: u_x = shear_rate * (y - y_c), u_y = Hdot (y - y_c) / H.
// w = v - u is what is accumulated; the mean of w (a uniform drift) is removed afterwards.
enum MomentSlot {
  MOMENT_MASS,
  MOMENT_WX,
  MOMENT_WY,
  MOMENT_WZ,
  MOMENT_WXWX,
  MOMENT_WYWY,
  MOMENT_WZWZ,
  MOMENT_WXWY,
  MOMENT_COUNT
};

inline void add_velocity_moments(double moments[MOMENT_COUNT], double mass, double wx, double wy,
                                 double wz)
{
  moments[MOMENT_MASS] += mass;
  moments[MOMENT_WX] += mass * wx;
  moments[MOMENT_WY] += mass * wy;
  moments[MOMENT_WZ] += mass * wz;
  moments[MOMENT_WXWX] += mass * wx * wx;
  moments[MOMENT_WYWY] += mass * wy * wy;
  moments[MOMENT_WZWZ] += mass * wz * wz;
  moments[MOMENT_WXWY] += mass * wx * wy;
}

struct FluctuationStress {
  double yy;      // (1/V) sum m v~_y v~_y, compressive-positive like the virial pressure
  double xy;      // (1/V) sum m v~_x v~_y (LAMMPS pressure-tensor sign)
  double kinetic; // 1/2 sum m |v~|^2
};

// Kinetic stress of the velocity fluctuations v~ = w - <w>_m (standard definition of the
// kinetic part of the granular stress tensor, e.g. GDR MiDi, EPJE 14, 341 (2004)).
inline FluctuationStress fluctuation_stress(const double moments[MOMENT_COUNT], double volume)
{
  FluctuationStress out{0.0, 0.0, 0.0};
  const double mass = moments[MOMENT_MASS];
  if (mass <= 0.0 || volume <= 0.0) return out;
  const double mx = moments[MOMENT_WX], my = moments[MOMENT_WY], mz = moments[MOMENT_WZ];
  const double xx = moments[MOMENT_WXWX] - mx * mx / mass;
  const double yy = moments[MOMENT_WYWY] - my * my / mass;
  const double zz = moments[MOMENT_WZWZ] - mz * mz / mass;
  out.yy = yy / volume;
  out.xy = (moments[MOMENT_WXWY] - mx * my / mass) / volume;
  out.kinetic = 0.5 * (xx + yy + zz);
  return out;
}

} // namespace dryconv

#endif
