// Pure formulas of the heat flux densities of Rognon & Einav, PRL 105, 218301 (2010), Eqs. (1)
// and (3), as sums that compute heat/fluxes accumulates.
#ifndef DRYCONV_HEAT_FLUX_LAW_H
#define DRYCONV_HEAT_FLUX_LAW_H

namespace dryconv {

// Eq. (1), conduction: one contact's term of sum_c phi_c r_c,y, with phi_c = g (T_j - T_i) the
// heat going from j to i along r_c = x_i - x_j (whose y part is -dy_ji).
inline double conduction_flux_term(double conductance, double temperature_jump_ji, double dy_ji)
{
  return conductance * temperature_jump_ji * (-dy_ji);
}

// Eq. (1), convection: one grain's term of sum_i m_i c T_i v_y,i.
inline double convection_flux_term(double mass, double capacity, double temperature, double vy)
{
  return mass * capacity * temperature * vy;
}

// Fluxes in units of q_s = k_s G, counted positive from hot to cold (Fourier's law in a
// continuous solid gives q_y = -k_s G, i.e. 1).
inline double in_solid_units(double flux_y, double conductivity, double gradient)
{
  return flux_y / (-conductivity * gradient);
}

} // namespace dryconv

#endif
