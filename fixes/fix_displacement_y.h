// fix ID group displacement/y
//
// The y displacement dy_i of every grain of the group since the fix was defined, integrated as
// fix heat/contact_conduction advects theta: dy += dt v_y in post_integrate, right after the
// drift, with the v_y that moved the grain (before Domain::pbc shifts the v_y of a grain that
// wraps through y by the image velocity). So dy is unwrapped through the periodic y boundary and
// leaves out the servo's affine rescale of y, and a field that does not conduct has
// theta_i = -G dy_i (displacement_law.h). It measures the self-diffusion along y, and with it
// Eq. (3) of Rognon & Einav, PRL 105, 218301 (2010) for tau -> infinity, independently of the
// heat fields.
//
// dy is per-atom state: it moves with the grains across ranks, is written to restart files and,
// with a fix of the same ID and style defined after read_restart, continues from them (from a
// restart without this fix's data, and for grains created later, dy starts at 0).
//
// Global vector (f_ID[1..], names in output_layouts.h; mass-weighted over the group unless
// said):
//   1 dy_mean           <dy>
//   2 dy2_mean          <dy^2>
//   3 dy_variance       <dy^2> - <dy>^2
//   4 dy2_mean_number   <dy^2>, each grain counted once
//   5 dy_vy_covariance  <dy v_y> - <dy><v_y> = (1/2) d[3]/dt, with the v_y of now
//   6 q_eq3_per_tau     (M/V) [5], M the group's mass, V the cell volume: Eq. (3)'s
//                       q_conv / (q_s tau) of a field that does not conduct, i.e.
//                       c_fluxes[3] / tau of compute heat/fluxes (for group all)
// Per-atom vector (f_ID): dy (0 outside the group).
#ifndef DRYCONV_FIX_DISPLACEMENT_Y_H
#define DRYCONV_FIX_DISPLACEMENT_Y_H

#include "fix.h"

#include "displacement_law.h"

namespace LAMMPS_NS {

class FixDisplacementY : public Fix {
 public:
  FixDisplacementY(class LAMMPS *lmp, int narg, char **arg);
  ~FixDisplacementY() override;
  int setmask() override;
  void init() override;
  void post_integrate() override;
  double compute_vector(int index) override;

  void grow_arrays(int nmax) override;
  void copy_arrays(int i, int j, int delflag) override;
  void set_arrays(int i) override;
  int pack_exchange(int i, double *buf) override;
  int unpack_exchange(int nlocal, double *buf) override;
  int pack_restart(int i, double *buf) override;
  void unpack_restart(int nlocal, int nth) override;
  int size_restart(int nlocal) override;
  int maxsize_restart() override;
  double memory_usage() override;

 private:
  double *dy_; // per atom, owned by this fix (vector_atom points to it)
};

} // namespace LAMMPS_NS

#endif
