// fix ID all heat/contact_conduction gradient G capacity C1 [C2 ...] [conductivity K] [every N]
//                                    [method chebyshev|euler]
//
// Heat conduction through smooth Hertzian contacts, phi = 2 K a (T_j - T_i) into grain i, with
// dT_i/dt = sum_j phi_ij / (c m_i) (Rognon & Einav, PRL 105, 218301 (2010)), for one or more
// independent temperature fields on the same grains, one per heat capacity C_k (one per thermal
// number tau: heat does not act on the motion, so every tau can ride one trajectory).
// A mean gradient G along y is held across the periodic boundary: each field is stored as
// theta = T - G y, the fluctuation about the imposed profile (heat_conduction_law.h), in a
// fix property/atom "ID_theta" (vector, one column per field; dump it as f_ID_theta[k]).
// The grains start at theta = 0, i.e. T = G y, when the fix is created; moving by dy, a grain
// keeps T, so its theta falls by G dy (advect()). The servo's affine rescaling of y (the cell
// breathing by ~1e-3 H) is not a grain motion: theta is kept, T follows the rescaled profile.
// Fields whose thermal time is shorter than the step are updated in explicit stages on the
// contacts of the step, so every tau is stable at the mechanical time step: damped Chebyshev
// stages (default; about sqrt(1.5 dt 2 max r) of them) or Euler sub-steps (`method euler`;
// dt 2 max r of them), both with every mode's factor in [0, 1] (heat_conduction_law.h), at most
// MAX_CHEBYSHEV_STAGES or MAX_EULER_SUBSTEPS of them: a field that needs more (a capacity too
// small for the step) stops the run, in its setup when the first update already would, naming
// the smallest capacity that runs. With `every N` the conduction is applied every N steps over
// the N dt since the last one, on the contacts of that step (the advection still every step);
// the compute heat/fluxes collects fresh contacts when it needs them.
//
// Global vector (its names in output_layouts.h): [k] for k = 1..n, the total heat
// sum_i m_i C_k theta_i of field k (it changes by -G C_k P_y dt per step, so it is conserved
// when the total y-momentum P_y is zero); [n+1] the largest number of sub-steps (stages) used
// this step; [n+2] the heat per unit capacity that advection has added since the fix was
// created, sum over steps of -G sum_i m_i v_y,i dt (so [k] - C_k [n+2] stays constant:
// conduction only moves heat between grains).
#ifndef DRYCONV_FIX_HEAT_CONTACT_CONDUCTION_H
#define DRYCONV_FIX_HEAT_CONTACT_CONDUCTION_H

#include <cstdint>
#include <string>
#include <vector>

#include "fix.h"
#include "heat_conduction_law.h"

namespace LAMMPS_NS {

class FixHeatContactConduction : public Fix {
 public:
  FixHeatContactConduction(class LAMMPS *lmp, int narg, char **arg);
  void post_create() override;
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void post_integrate() override;
  void post_force(int vflag) override;
  double compute_vector(int index) override;
  void write_restart(FILE *fp) override;
  int pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc) override;
  void unpack_comm(int n, int first, double *buf) override;
  void restart(char *buf) override;

  // Read access for compute heat/fluxes: the contacts of the last step and the fields.
  int field_count() const { return static_cast<int>(capacity_.size()); }
  double capacity(int k) const { return capacity_[k]; }
  double gradient() const { return gradient_; }
  double conductivity() const { return conductivity_; }
  void ensure_current_contacts(); // the contact list below is of this step after this call
  size_t contact_count() const { return contact_i_.size(); }
  int contact_i(size_t c) const { return contact_i_[c]; }
  int contact_j(size_t c) const { return contact_j_[c]; }
  double contact_conductance(size_t c) const { return contact_g_[c]; }
  double contact_dy(size_t c) const { return contact_dy_[c]; }
  // theta of field k of grain i (owned or ghost), after refresh_ghosts() for ghosts
  double theta(int i, int k) const;
  void refresh_ghosts();

 private:
  double &theta_at(int i, int k);
  void advect();
  void collect_contacts();
  void prepare_work_columns();
  double fastest_grain_rate();
  // How one field is advanced over an update: its number of stages, and their coefficients.
  struct FieldSchedule {
    std::int64_t stages = 1;
    bool chebyshev = false; // false: `stages` Euler sub-steps
    dryconv::ChebyshevStages cheb;
    double euler_step = 0.0;      // interval / stages / capacity
    double chebyshev_scale = 0.0; // interval / capacity
  };
  std::vector<std::int64_t> stage_counts(double interval, double rate);
  std::int64_t schedule_fields(double interval, double rate);
  void conduct(std::int64_t stages_max);
  template <int N>
  void conduction_substep(const int *fields, std::int64_t stage);

  double gradient_;
  double conductivity_;
  int every_;
  bool chebyshev_; // method chebyshev (default) or euler
  std::vector<double> capacity_;
  std::vector<FieldSchedule> schedule_;
  std::string theta_id_;
  class FixPropertyAtom *theta_;
  class PairGran *pair_;

  // The contacts of this step: owned grain i, its partner j (owned or ghost), the conductance
  // and y_j - y_i of the touching image; the owned_pairs_ first have an owned j.
  std::vector<int> contact_i_, contact_j_;
  std::vector<double> contact_g_, contact_dy_;
  size_t owned_pairs_ = 0;
  struct GhostContact {
    int i, j;
    double g, dy;
  };
  std::vector<GhostContact> ghost_contacts_; // collect_contacts()'s scratch
  std::vector<double> inverse_mass_;
  std::vector<double> work_;       // field k of grain i (owned or ghost) at k * work_stride_ + i
  std::vector<double> grain_rate_; // sum_j g_ij per owned grain, reused
  size_t work_stride_ = 0;
  std::vector<double> previous_; // Y_{j-2} of the Chebyshev stages, field k at k * nlocal + i
  std::vector<double> flux_;     // per owned grain and field of a sub-step, reused
  std::vector<int> comm_fields_; // the fields the next forward communication sends
  bigint contacts_step_;         // the step whose contacts the list holds
  bigint last_conduction_step_;
  std::int64_t substeps_used_;
  double advected_per_capacity_; // this rank's grains, cumulative
};

} // namespace LAMMPS_NS

#endif
