// fix ID all energy/budget [shear_rate G]
//
// The energy budget of the sheared, stress-controlled cell, every term measured on its own so
// that its closure is a test: the work the cell's boundaries do on the grains equals the change
// of the energy the grains store plus the energy their contacts dissipate,
//
//   W_shear + W_dil + W_remap + W_image + W_lag + S_kt
//       = Delta (K + U_n + U_t + U_r) + D_n + D_t + D_slide + D_proj + D_r,
//
// with W_dil the energy the servo's rescales of y put into the normal springs, measured per
// contact ([22]); -int sigma_yy dV ([2]) is the same to the viscous, tangential and kinetic
// parts of sigma_yy, which a rescale of positions does not work against.
//
// Fluctuating velocities are c = v - G (y - y_c) e_x (G the imposed shear rate, y_c the cell
// centre), stored energies are evaluated at full steps (after final_integrate) and the powers
// are integrated by the trapezoidal rule, which is what velocity Verlet's kicks amount to
// (energy_budget_law.h). Per contact, the fix recomputes the forces of `pair_style gran model
// hertz tangential history` from the same coefficients and replays the pair's tangential
// spring step from the previous spring, which it keeps in 4 extra slots of the contact history
// (so it must be defined before the first run, and restarts must come from runs that had it).
// The full-step velocities of ghost grains come from a forward communication of our own, with
// the image velocity shift of `fix deform ... remap v` the mean of the two half steps around
// the full step. The fix costs nothing when absent; present, it adds two contact loops and one
// forward communication per step (+76 % on 1000 grains, one rank).
//
// What the budget does not see: velocities or positions set between two runs (`velocity`,
// `set`, `displace_atoms`), forces of other fixes (gravity, walls), other contact models. Its
// checks [19] and [20] stay at round-off only while the forces are those of the pair alone.
//
// Global vector (f_ID[1..]): the 28 terms, checks and sums named and described in
// output_layouts.h (dryconv::layout::energy_budget), e.g. [1] W_shear, [15] residual, [16] W_in.
#ifndef DRYCONV_FIX_ENERGY_BUDGET_H
#define DRYCONV_FIX_ENERGY_BUDGET_H

#include <vector>

#include "fix.h"

#include "energy_budget_law.h"
#include "output_layouts.h"

namespace LAMMPS_NS {

class FixEnergyBudget : public Fix {
 public:
  FixEnergyBudget(class LAMMPS *lmp, int narg, char **arg);
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_force(int vflag) override;
  void end_of_step() override;
  int n_history_extra() override;
  bool history_args(char **args) override;
  double compute_vector(int index) override;
  int pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc) override;
  void unpack_comm(int n, int first, double *buf) override;

 private:
  // Local (this rank's) sums; global values are their sums over ranks.
  enum Local {
    L_DIL,
    L_REMAP,
    L_K,
    L_UN,
    L_UT,
    L_SLIDE,
    L_PROJ,
    L_SOURCE,
    L_E0,
    L_DIL_EXACT,
    L_SPRING_PAIR,
    L_UN0,
    L_LAG,
    L_COUNT
  };
  enum Power { P_SHEAR, P_IMAGE, P_DN, P_DT, P_SPRING, P_NORMAL, P_ATOMS, P_COUNT };
  enum Max { M_FORCE_ERR, M_FORCE, M_SPRING_ERR, M_COUNT };

  struct ContactRecord {
    int i, j;
    double share;     // 1, or 1/2 for a contact with a ghost (newton off: seen twice)
    double n[3];      // unit normal (x_i - x_j)/r
    double ri, rj;    // lever arms R - delta/2 (surface_model_default.h)
    double elastic;   // elastic normal force k_n delta
    double damp_n;    // normal damping force along n, -gamma_n v_n (half-step v)
    double damp_t[3]; // tangential damping force, -gamma_t v_t (0 while sliding)
    double spring[3]; // k_t xi (the spring's force on i is minus this)
    double force[3];  // total pair force on i
    int image_y;      // which y-image of the cell j is in (0 inside)
  };

  // This rank's sums over the touching contacts of a contact pass.
  struct ContactSums {
    double un = 0.0, ut = 0.0;   // U_n, U_t
    double vxy = 0.0, vyy = 0.0; // sum_c F_x r_y, F_y r_y
    double spring_err = 0.0;     // largest mismatch of the replayed spring
  };
  struct Constants;

  void contact_pass(bool advance);
  double image_tilt_lag(bool advance);
  void correct_image_shift_powers();
  double half_step_kinetic_energy() const;
  ContactSums contact_loop(bool advance, double scale, double tilt_extra,
                           std::vector<double> &f_rec);
  void release_spring(double *slots, const double *shear, double share, bool advance);
  ContactRecord replay_contact(int i, int j, const double *del, double rsq, double share,
                               const Constants &k, double reff, const double *shear, double *slots,
                               bool advance, double &spring_err);
  void check_forces(const std::vector<double> &f_rec);
  void full_step_pass(bool setup);
  void relative_velocity(const ContactRecord &c, const double *vi, const double *wi,
                         const double *vj, const double *wj, double *vt, double &vn) const;
  void gather();

  double shear_rate_;
  class PairGran *pair_;
  int history_offset_;
  int ntypes_;
  struct Constants {
    double ystar = 0.0, mindlin_gstar = 0.0, beta = 0.0, mu = 0.0;
  };
  std::vector<Constants> constants_;
  static double elastic_energy(const Constants &k, double reff, double radsum, double dist_sq);
  std::vector<ContactRecord> records_;
  std::vector<double> full_velocity_; // v, omega at full step of owned and ghost grains
  double comm_h_rate_[6];             // image velocity rates used by the last forward comm

  double local_[L_COUNT];
  dryconv::TrapezoidIntegral power_[P_COUNT];
  double power_now_[P_COUNT];
  double max_[M_COUNT];
  double virial_xy_, virial_yy_; // this rank's sum_c F_x r_y, F_y r_y (this step)
  double kinetic_pred_;          // this rank's K at the next half step, predicted
  double sigma_yy_prev_local_;   // this rank's share of sigma_yy at the last full step
  double height_prev_;
  double pending_volume_change_; // dV of a servo move since the last full step
  double tilt_prev_;             // the box tilt xy the ghosts had at the last pass
  bool tilt_started_;
  bool started_;
  bool integrated_;          // fix nve/sphere moves the grains
  double correction_weight_; // trapezoid weight (in dt) of the last full-step power

  class Fix *torques_;
  double torque_u0_, torque_d0_, torque_s0_;
  int torque_state_;

  bigint gathered_step_;
  double out_[dryconv::layout::energy_budget::O_COUNT];
};

} // namespace LAMMPS_NS

#endif
