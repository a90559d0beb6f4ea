// compute ID all heat/fluxes HEAT_FIX_ID
//
// The heat flux densities along y of Rognon & Einav, PRL 105, 218301 (2010), for every field of
// a fix heat/contact_conduction, in units of q_s = k_s G, positive from hot to cold:
//   q_cond     = (1/V) sum_c phi_c r_c,y                      Eq. (1), each contact once
//   q_conv     = (1/V) sum_i m_i c T_i v_y,i                  Eq. (1), T_i = G (y_i - y_c) +
//   theta_i q_conv_eq3 = rho c nu Cov(T~, v~_y) = (c/V) sum_i m_i (theta_i - <theta>)(v_y,i -
//   <v_y>)
//                (mass-weighted means)                        Eq. (3)
//   STD(T~)    = standard deviation of theta over the grains (temperature units)
// with y_c the centre of the cell (the origin is immaterial while sum m v_y = 0, which
// Lees-Edwards shear conserves). Global vector (its names in output_layouts.h): 4 values per
// field k, [4k+1 .. 4k+4] = q_cond, q_conv, q_conv_eq3, STD(T~); then [4n+1] = STD(v_y), the
// standard deviation of the grains' y velocity. Computed only when asked for (thermo, fix
// print): free on other steps.
#ifndef DRYCONV_COMPUTE_HEAT_FLUXES_H
#define DRYCONV_COMPUTE_HEAT_FLUXES_H

#include <string>
#include <vector>

#include "compute.h"

namespace LAMMPS_NS {

class ComputeHeatFluxes : public Compute {
 public:
  ComputeHeatFluxes(class LAMMPS *lmp, int &iarg, int narg, char **arg);
  ~ComputeHeatFluxes() override;
  void init() override;
  void compute_vector() override;

 private:
  std::string heat_id_;
  class FixHeatContactConduction *heat_;
};

} // namespace LAMMPS_NS

#endif
