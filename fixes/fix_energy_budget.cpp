#include "fix_energy_budget.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "mpi.h"
#include "neigh_list.h"
#include "pair_gran.h"
#include "update.h"

#include "granular_pair_access.h"
#include "input_parsing.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;
using namespace dryconv::layout::energy_budget;
namespace torques_layout = dryconv::layout::contact_torques;

namespace {
const int X = 0, Y = 1, Z = 2;
const int SLOTS = 4;      // our history slots: the spring xi of the last step, its k_t
const int PAIR_SHEAR = 0; // the pair's own slots: shearx, sheary, shearz (hertz, history)
const int PAIR_SLOTS = 3;
const double INERTIA_FACTOR = 0.4; // I = 2/5 m R^2 (fix nve/sphere)
// fix contact/torques: its springs' energy now, what its dashpots and caps dissipated, what its
// springs gained other than by the rotation (0-based indices of its compute_vector).
const int TORQUE_ENERGY = torques_layout::OUT_STORED;
const int TORQUE_DISSIPATED = torques_layout::OUT_DISSIPATED;
const int TORQUE_SOURCE = torques_layout::OUT_EXCHANGED;

inline double dot3(const double *a, const double *b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
} // namespace

FixEnergyBudget::FixEnergyBudget(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), shear_rate_(0.0), pair_(nullptr), history_offset_(-1), ntypes_(0),
      comm_h_rate_{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, local_{0.0}, power_now_{0.0}, max_{0.0},
      virial_xy_(0.0), virial_yy_(0.0), kinetic_pred_(0.0), sigma_yy_prev_local_(0.0),
      height_prev_(0.0), pending_volume_change_(0.0), tilt_prev_(0.0), tilt_started_(false),
      started_(false), integrated_(false), correction_weight_(1.0), torques_(nullptr),
      torque_u0_(0.0), torque_d0_(0.0), torque_s0_(0.0), torque_state_(0),
      gathered_step_(-1), out_{0.0}
{
  if (igroup != 0) dryconv::fix_fail(error, this, "the group must be 'all'");
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  while (cur.more()) {
    const std::string key = cur.keyword();
    if (key == "shear_rate") {
      shear_rate_ = dryconv::parse_real(cur, "shear_rate", -HUGE_VAL, true);
    } else {
      cur.fail_unknown("'shear_rate'");
    }
  }
  vector_flag = 1;
  size_vector = O_COUNT;
  global_freq = 1;
  extvector = 0;
  comm_forward = 6; // full-step v and omega of the ghosts
}

int FixEnergyBudget::setmask()
{
  return FixConst::POST_FORCE | FixConst::END_OF_STEP;
}

int FixEnergyBudget::n_history_extra()
{
  return SLOTS;
}

bool FixEnergyBudget::history_args(char **args)
{
  // The spring seen from the other grain changes sign like the pair's shear ("1"); k_t does not.
  static char names[SLOTS][16] = {"budgetXiX", "budgetXiY", "budgetXiZ", "budgetKt"};
  static char flips[SLOTS][2] = {"1", "1", "1", "0"};
  for (int k = 0; k < SLOTS; k++) {
    args[2 * k] = names[k];
    args[2 * k + 1] = flips[k];
  }
  return true;
}

void FixEnergyBudget::init()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) dryconv::fix_fail(error, this, "needs a granular pair style (pair_style gran ...)");
  if (!atom->omega_flag || !atom->radius_flag || !atom->rmass_flag)
    dryconv::fix_fail(error, this, "needs atom_style granular (radius, mass, omega)");
  if (!comm->ghost_velocity) dryconv::fix_fail(error, this, "needs 'communicate single vel yes'");
  if (force->newton_pair)
    dryconv::fix_fail(error, this, "needs 'newton off' (as the shear history does)");
  // The contact law replayed here is `model hertz tangential history` with default options,
  // whose only history is the spring (shearx, sheary, shearz) in the first three slots.
  if (pair_->dnum_pair() != PAIR_SLOTS)
    dryconv::fix_fail(error, this,
                      "expects 'pair_style gran model hertz tangential history' "
                      "with default options (3 history values of the pair)");
  history_offset_ = dryconv::extra_history_offset(this, pair_, error);

  ntypes_ = atom->ntypes;
  const std::vector<dryconv::PairMaterial> materials =
      dryconv::pair_materials(modify, style, ntypes_, true);
  constants_.assign(materials.size(), Constants());
  for (size_t k = 0; k < materials.size(); k++) {
    const dryconv::PairMaterial &m = materials[k];
    Constants &c = constants_[k];
    c.ystar = dryconv::effective_youngs_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    c.mindlin_gstar =
        dryconv::mindlin_effective_shear_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    c.beta = dryconv::damping_beta(m.restitution);
    c.mu = m.friction;
  }
  if (force->nktv2p != 1.0)
    dryconv::fix_fail(error, this, "expects units in which nktv2p = 1 (units si)");

  // W_remap compares the kinetic energy after the next half step of fix nve/sphere with its
  // prediction; without that integrator (a frozen packing) nothing moves between the two.
  integrated_ = false;
  for (int k = 0; k < modify->nfix; k++)
    if (std::strcmp(modify->fix[k]->style, "nve/sphere") == 0) {
      if (modify->fix[k]->igroup != 0)
        dryconv::fix_fail(error, this, "expects fix nve/sphere on group all");
      integrated_ = true;
    }

  // The rolling and twisting springs of our contact torques, when there are some.
  torques_ = nullptr;
  for (int k = 0; k < modify->nfix; k++)
    if (std::strcmp(modify->fix[k]->style, "contact/torques") == 0) torques_ = modify->fix[k];
  torque_state_ = 0;
  if (torques_) torque_state_ = torques_->size_vector > TORQUE_DISSIPATED ? 1 : -1;
}

void FixEnergyBudget::setup(int /*vflag*/)
{
  if (!started_) {
    std::fill(local_, local_ + L_COUNT, 0.0);
    height_prev_ = domain->boxhi[Y] - domain->boxlo[Y];
  }
  contact_pass(false);
  full_step_pass(true);
  if (!started_) {
    local_[L_E0] = local_[L_K] + local_[L_UN] + local_[L_UT];
    local_[L_UN0] = local_[L_UN];
    if (torque_state_ == 1) {
      torque_u0_ = torques_->compute_vector(TORQUE_ENERGY);
      torque_d0_ = torques_->compute_vector(TORQUE_DISSIPATED);
      if (torques_->size_vector > TORQUE_SOURCE)
        torque_s0_ = torques_->compute_vector(TORQUE_SOURCE);
    }
    started_ = true;
  }
}

void FixEnergyBudget::post_force(int /*vflag*/)
{
  contact_pass(true);
}

void FixEnergyBudget::end_of_step()
{
  full_step_pass(false);
}

// At the forces of step k: the pair has just computed them from the half-step velocities
// v^{k-1/2} (what atom->v holds now) and advanced its springs. Recompute every contact's forces
// as the pair did, replay its spring step, book the spring's energy terms, keep what the
// full-step pass needs.
void FixEnergyBudget::contact_pass(bool advance)
{
  gathered_step_ = -1;
  const double tilt_extra = image_tilt_lag(advance);
  if (advance && !records_.empty()) correct_image_shift_powers();
  for (int d = 0; d < 6; d++) comm_h_rate_[d] = domain->h_rate[d];

  // A servo move (fix stress/servo rescales y about the centre) since the last full step.
  const double height = domain->boxhi[Y] - domain->boxlo[Y];
  const bool moved = advance && height != height_prev_;
  const double scale = height / height_prev_;
  if (moved) pending_volume_change_ += (height - height_prev_) * domain->xprd * domain->zprd;
  height_prev_ = height;

  // Kinetic energy of the fluctuations at this half step, now, against its prediction at the
  // last full step: what the remapping in between (rescale, wraps through y) changed.
  if (advance) local_[L_REMAP] += half_step_kinetic_energy() - kinetic_pred_;

  std::vector<double> f_rec(3 * static_cast<size_t>(atom->nlocal), 0.0);
  const ContactSums sums = contact_loop(advance, moved ? scale : 0.0, tilt_extra, f_rec);
  local_[L_UN] = sums.un;
  local_[L_UT] = sums.ut;
  virial_xy_ = sums.vxy;
  virial_yy_ = sums.vyy;
  check_forces(f_rec);
  max_[M_SPRING_ERR] = advance ? sums.spring_err : 0.0;
}

// Lees-Edwards images: fix deform tilts the box at the end of a step, so the ghosts of step k
// sit at the tilt of step k-1 while their velocities carry the tilt rate of step k. Steadily
// that is a constant lag, but the first step of a run does not advance the images (its setup
// placed them at the current tilt) and a later run's setup advances them without time passing.
// Returns the image displacement beyond what the image velocity accounts for.
double FixEnergyBudget::image_tilt_lag(bool advance)
{
  double tilt_extra = 0.0;
  if (tilt_started_) {
    tilt_extra = domain->xy - tilt_prev_;
    if (advance) tilt_extra -= domain->h_rate[5] * update->dt;
    // a flip of the box changes the tilt by a multiple of L_x: the same images
    tilt_extra -= domain->xprd * std::round(tilt_extra / domain->xprd);
  }
  tilt_prev_ = domain->xy;
  tilt_started_ = true;
  return tilt_extra;
}

// The image velocities the ghosts got for this step's forces (fix deform may change h_rate at
// the end of a step, the servo dH/dt at the start of one): the full-step ghost velocities of
// the last full-step pass took the shift of the forces before it, while the full-step velocity
// is the mean of the two half steps around it. When the shift changed, correct that pass's
// powers by the half change of the shift (they are linear in it).
void FixEnergyBudget::correct_image_shift_powers()
{
  const double dh5 = 0.5 * (domain->h_rate[5] - comm_h_rate_[5]);
  const double dh1 = 0.5 * (domain->h_rate[1] - comm_h_rate_[1]);
  if (dh5 == 0.0 && dh1 == 0.0) return;
  double dp[P_COUNT] = {0.0};
  for (const ContactRecord &c : records_) {
    if (c.image_y == 0) continue;
    // the ghost is j: the relative velocity v_i - v_j changes by -n (dh5, dh1, 0)
    const double ds[3] = {-c.image_y * dh5, -c.image_y * dh1, 0.0};
    const double ds_n = dot3(ds, c.n);
    const double ds_t[3] = {ds[0] - ds_n * c.n[0], ds[1] - ds_n * c.n[1], ds[2] - ds_n * c.n[2]};
    dp[P_DN] += c.share * (-c.damp_n * ds_n);
    dp[P_DT] += c.share * (-dot3(c.damp_t, ds_t));
    dp[P_SPRING] += c.share * dot3(c.spring, ds_t);
    dp[P_NORMAL] += c.share * (-c.elastic * ds_n);
    const double nonelastic_y = c.force[Y] - c.elastic * c.n[Y];
    dp[P_IMAGE] += c.share * (c.force[X] * (-ds[X]) + nonelastic_y * (-ds[Y]));
  }
  for (int k = 0; k < P_COUNT; k++) power_[k].correct(correction_weight_ * update->dt * dp[k]);
}

// This rank's kinetic energy of the fluctuations at the half step that atom->v holds, the
// positions taken back to the half step (fix nve/sphere drifted them by dt v).
double FixEnergyBudget::half_step_kinetic_energy() const
{
  double **x = atom->x, **v = atom->v;
  const double *rmass = atom->rmass;
  const double dt = update->dt;
  const double y_centre = 0.5 * (domain->boxlo[Y] + domain->boxhi[Y]);
  double kinetic = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    const double y_mid = x[i][Y] - (integrated_ ? 0.5 * dt * v[i][Y] : 0.0);
    const double cx = v[i][X] - shear_rate_ * (y_mid - y_centre);
    kinetic += 0.5 * rmass[i] * (cx * cx + v[i][Y] * v[i][Y] + v[i][Z] * v[i][Z]);
  }
  return kinetic;
}

// U_n of a pair at distance sqrt(dist_sq), 0 when it does not overlap.
double FixEnergyBudget::elastic_energy(const Constants &k, double reff, double radsum,
                                       double dist_sq)
{
  const double overlap = radsum - std::sqrt(dist_sq);
  return overlap > 0.0 ? dryconv::hertz_elastic_energy_at(k.ystar, reff, overlap) : 0.0;
}

// Every listed pair of the pair style: the normal springs' energy the servo's rescale
// (scale != 0) and the images' tilt lag put in, the springs of contacts that opened, and the
// records, energies and virial of the contacts that touch. f_rec: the recomputed forces.
FixEnergyBudget::ContactSums FixEnergyBudget::contact_loop(bool advance, double scale,
                                                           double tilt_extra,
                                                           std::vector<double> &f_rec)
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double height = domain->boxhi[Y] - domain->boxlo[Y];
  NeighList *list = pair_->list;
  double **history = pair_->listgranhistory->firstdouble;
  const int dnum = pair_->dnum();
  records_.clear();
  ContactSums sums;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      double *hist = &history[i][dnum * jj];
      const double *shear = hist + PAIR_SHEAR;
      double *slots = hist + history_offset_;
      const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double rsq = dot3(del, del);
      const double radsum = radius[i] + radius[j];
      const double share = j < nlocal ? 1.0 : 0.5;
      const Constants &k = constants_[(type[i] - 1) * ntypes_ + (type[j] - 1)];
      const double reff = dryconv::effective_radius(radius[i], radius[j]);
      const double energy = elastic_energy(k, reff, radsum, rsq); // U_n now
      if (scale != 0.0) {
        // The rescale multiplied the y-branch of every pair by `scale`: the normal springs'
        // energy before it, from the same pair (W_dil,exact).
        const double pre_sq = del[0] * del[0] + del[1] * del[1] / (scale * scale) + del[2] * del[2];
        local_[L_DIL_EXACT] += share * (energy - elastic_energy(k, reff, radsum, pre_sq));
      }
      if (tilt_extra != 0.0 && j >= nlocal) {
        // W_lag: the extra image displacement n tilt_extra in x (n the y-image of the ghost)
        // changed r_x by -n tilt_extra with no grain moving; the normal spring's energy before
        const int image = static_cast<int>(std::floor((x[j][Y] - domain->boxlo[Y]) / height));
        if (image != 0) {
          const double rx = del[0] + image * tilt_extra;
          const double pre_sq = rx * rx + del[1] * del[1] + del[2] * del[2];
          local_[L_LAG] += share * (energy - elastic_energy(k, reff, radsum, pre_sq));
        }
      }
      if (rsq >= radsum * radsum) {
        release_spring(slots, shear, share, advance);
        continue;
      }
      const ContactRecord c =
          replay_contact(i, j, del, rsq, share, k, reff, shear, slots, advance, sums.spring_err);
      records_.push_back(c);
      sums.un += share * energy;
      sums.ut += share * 0.5 * slots[3] * dot3(shear, shear); // slots[3]: this step's k_t
      sums.vxy += share * c.force[X] * del[Y];
      sums.vyy += share * c.force[Y] * del[Y];
      for (int d = 0; d < 3; d++) f_rec[3 * i + d] += c.force[d];
      if (j < nlocal)
        for (int d = 0; d < 3; d++) f_rec[3 * j + d] -= c.force[d];
    }
  }
  return sums;
}

// Out of contact: the pair's spring (zero, or a stale value it keeps until the next neighbour
// build) is what a new contact would start from. A contact that has just opened had k_t > 0 at
// its last step: its spring energy went with k_t -> 0 (the source term, which books k_t's
// changes at fixed xi).
void FixEnergyBudget::release_spring(double *slots, const double *shear, double share, bool advance)
{
  if (advance && slots[3] > 0.0) local_[L_SOURCE] -= share * 0.5 * slots[3] * dot3(slots, slots);
  for (int d = 0; d < 3; d++) slots[d] = shear[d];
  slots[3] = 0.0;
}

// One touching contact: its forces as the pair computed them (surface_model_default.h and
// normal_model_hertz.h), the pair's spring step replayed from our slots (its energy terms
// booked, its mismatch with the pair's spring into spring_err), and our slots set to the
// pair's spring and this step's k_t.
FixEnergyBudget::ContactRecord FixEnergyBudget::replay_contact(int i, int j, const double *del,
                                                               double rsq, double share,
                                                               const Constants &k, double reff,
                                                               const double *shear, double *slots,
                                                               bool advance, double &spring_err)
{
  double **v = atom->v, **omega = atom->omega;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const double radsum = radius[i] + radius[j];
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double n[3] = {del[0] * rinv, del[1] * rinv, del[2] * rinv};
  const double overlap = radsum - r;
  const double meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
  const dryconv::HertzContact h =
      dryconv::hertz_contact(k.ystar, k.mindlin_gstar, k.beta, reff, meff, overlap);
  const double vr[3] = {v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]};
  const double vn = dot3(vr, n);
  const double vt[3] = {vr[0] - vn * n[0], vr[1] - vn * n[1], vr[2] - vn * n[2]};
  const double cri = radius[i] - 0.5 * overlap, crj = radius[j] - 0.5 * overlap;
  const double wr[3] = {(cri * omega[i][0] + crj * omega[j][0]) * rinv,
                        (cri * omega[i][1] + crj * omega[j][1]) * rinv,
                        (cri * omega[i][2] + crj * omega[j][2]) * rinv};
  const double vtr[3] = {vt[0] - (del[2] * wr[1] - del[1] * wr[2]),
                         vt[1] - (del[0] * wr[2] - del[2] * wr[0]),
                         vt[2] - (del[1] * wr[0] - del[0] * wr[1])};
  const double elastic = h.kn * overlap;
  const double damp_n = -h.gamma_n * vn;
  const double normal_force = damp_n + elastic;

  bool sliding;
  double spring_scale = 1.0;
  if (advance) {
    const dryconv::SpringStep s =
        dryconv::spring_step(slots, slots[3], vtr, n, update->dt, h.kt, k.mu, normal_force);
    const double diff[3] = {s.xi[0] - shear[0], s.xi[1] - shear[1], s.xi[2] - shear[2]};
    const double scale_xi =
        k.mu * std::fabs(normal_force) / h.kt + std::sqrt(dot3(shear, shear)) + 1e-300;
    spring_err = std::max(spring_err, std::sqrt(dot3(diff, diff)) / scale_xi);
    sliding = s.sliding;
    local_[L_SLIDE] += share * s.slide;
    local_[L_PROJ] += share * s.projection;
    local_[L_SOURCE] += share * s.source;
    local_[L_SPRING_PAIR] += share * s.work;
  } else {
    // setup: the pair applies the Coulomb test to the stored spring without moving it
    const double mag = std::sqrt(dot3(shear, shear));
    const double cap = k.mu * std::fabs(normal_force);
    sliding = h.kt * mag > cap;
    if (sliding) spring_scale = mag != 0.0 ? cap / (h.kt * mag) : 0.0;
  }

  ContactRecord c;
  c.i = i;
  c.j = j;
  c.share = share;
  c.ri = cri;
  c.rj = crj;
  c.damp_n = damp_n;
  c.elastic = elastic;
  for (int d = 0; d < 3; d++) {
    c.n[d] = n[d];
    c.damp_t[d] = sliding ? 0.0 : -h.gamma_t * vtr[d];
    c.spring[d] = h.kt * shear[d] * spring_scale;
    c.force[d] = normal_force * n[d] - c.spring[d] + c.damp_t[d];
  }
  c.image_y = 0;
  if (j >= atom->nlocal) {
    const double height = domain->boxhi[Y] - domain->boxlo[Y];
    c.image_y = static_cast<int>(std::floor((atom->x[j][Y] - domain->boxlo[Y]) / height));
  }
  for (int d = 0; d < 3; d++) slots[d] = shear[d];
  slots[3] = h.kt;
  return c;
}

// The largest difference between the pair's force on a grain and the one recomputed here
// (M_FORCE_ERR), against the largest force (M_FORCE).
void FixEnergyBudget::check_forces(const std::vector<double> &f_rec)
{
  double **f = atom->f;
  double force_err = 0.0, force_max = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    double diff = 0.0, mag = 0.0;
    for (int d = 0; d < 3; d++) {
      diff += (f_rec[3 * i + d] - f[i][d]) * (f_rec[3 * i + d] - f[i][d]);
      mag += f[i][d] * f[i][d];
    }
    force_err = std::max(force_err, std::sqrt(diff));
    force_max = std::max(force_max, std::sqrt(mag));
  }
  max_[M_FORCE_ERR] = force_err;
  max_[M_FORCE] = force_max;
}

// Relative velocity of the contact points of record c: v_t,rel (tangential, with the grains'
// spins, as surface_model_default.h) and v_n.
void FixEnergyBudget::relative_velocity(const ContactRecord &c, const double *vi, const double *wi,
                                        const double *vj, const double *wj, double *vt,
                                        double &vn) const
{
  const double vr[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
  vn = dot3(vr, c.n);
  // v_t,rel = v_t + n x (R_i' omega_i + R_j' omega_j)
  const double s[3] = {c.ri * wi[0] + c.rj * wj[0], c.ri * wi[1] + c.rj * wj[1],
                       c.ri * wi[2] + c.rj * wj[2]};
  vt[0] = vr[0] - vn * c.n[0] + (c.n[1] * s[2] - c.n[2] * s[1]);
  vt[1] = vr[1] - vn * c.n[1] + (c.n[2] * s[0] - c.n[0] * s[2]);
  vt[2] = vr[2] - vn * c.n[2] + (c.n[0] * s[1] - c.n[1] * s[0]);
}

// At the end of step k: velocities are at the full step v^k. Power of each force with them
// (the work velocity Verlet's kicks do, energy_budget_law.h), energies, stresses.
void FixEnergyBudget::full_step_pass(bool setup)
{
  gathered_step_ = -1;
  const double dt = update->dt;
  double **x = atom->x, **v = atom->v, **omega = atom->omega, **f = atom->f;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int nlocal = atom->nlocal, nall = atom->nlocal + atom->nghost;
  const double height = domain->boxhi[Y] - domain->boxlo[Y];
  const double y_centre = 0.5 * (domain->boxlo[Y] + domain->boxhi[Y]);
  const double volume = domain->xprd * domain->yprd * domain->zprd;
  const double g = shear_rate_;

  full_velocity_.assign(6 * static_cast<size_t>(nall), 0.0);
  for (int i = 0; i < nlocal; i++)
    for (int d = 0; d < 3; d++) {
      full_velocity_[6 * i + d] = v[i][d];
      full_velocity_[6 * i + 3 + d] = omega[i][d];
    }
  comm->forward_comm_fix(this);

  double p_dn = 0.0, p_dt = 0.0, p_spring = 0.0, p_image = 0.0, p_normal = 0.0;
  for (const ContactRecord &c : records_) {
    const double *vi = &full_velocity_[6 * c.i], *vj = &full_velocity_[6 * c.j];
    double vt[3], vn;
    relative_velocity(c, vi, vi + 3, vj, vj + 3, vt, vn);
    p_dn += c.share * (-c.damp_n * vn);
    p_dt += c.share * (-dot3(c.damp_t, vt));
    p_spring += c.share * dot3(c.spring, vt);
    p_normal += c.share * (-c.elastic * vn);
    if (c.image_y != 0) {
      // the ghost's velocity carries n (h_xy, h_y) (the Lees-Edwards and dilation image shift);
      // the streaming profile accounts for n G H of it in x
      // in y, the image shift dH/dt is one the grains do not have (the servo moves them by
      // rescaling y, not through v): the pair's relative velocity then holds -n dH/dt that no
      // grain moves with. For the elastic normal force this only hides part of dU_n/dt (U_n is
      // measured from the overlaps, which follow the real motion); the damping and tangential
      // forces do work on it that no stored or dissipated term books
      const double extra[3] = {c.image_y * (comm_h_rate_[5] - g * height),
                               c.image_y * comm_h_rate_[1], 0.0};
      const double nonelastic_y = c.force[Y] - c.elastic * c.n[Y];
      p_image += c.share * (c.force[X] * extra[X] + nonelastic_y * extra[Y]);
    }
  }

  double kinetic = 0.0, mcxcy = 0.0, mcycy = 0.0, kinetic_pred = 0.0, p_atoms = 0.0;
  double **torque = atom->torque;
  for (int i = 0; i < nlocal; i++) {
    const double m = rmass[i];
    const double cx = v[i][X] - g * (x[i][Y] - y_centre);
    const double inertia = INERTIA_FACTOR * m * radius[i] * radius[i];
    kinetic += 0.5 * m * (cx * cx + v[i][Y] * v[i][Y] + v[i][Z] * v[i][Z]) +
               0.5 * inertia * dot3(omega[i], omega[i]);
    mcxcy += m * cx * v[i][Y];
    p_atoms += f[i][X] * cx + f[i][Y] * v[i][Y] + f[i][Z] * v[i][Z] + dot3(torque[i], omega[i]) -
               g * m * cx * v[i][Y];
    mcycy += m * v[i][Y] * v[i][Y];
    // the half step that fix nve/sphere will make (none without it), as the reference of
    // W_remap
    const double half = integrated_ ? 0.5 * dt / m : 0.0;
    const double vh[3] = {v[i][X] + half * f[i][X], v[i][Y] + half * f[i][Y],
                          v[i][Z] + half * f[i][Z]};
    const double cxh = vh[X] - g * (x[i][Y] + (integrated_ ? 0.5 * dt * vh[Y] : 0.0) - y_centre);
    kinetic_pred += 0.5 * m * (cxh * cxh + vh[Y] * vh[Y] + vh[Z] * vh[Z]);
  }
  kinetic_pred_ = kinetic_pred;
  local_[L_K] = kinetic;

  const double sigma_yy = (virial_yy_ + mcycy) / volume;
  if (!setup && pending_volume_change_ != 0.0)
    local_[L_DIL] -= 0.5 * (sigma_yy_prev_local_ + sigma_yy) * pending_volume_change_;
  pending_volume_change_ = 0.0;
  sigma_yy_prev_local_ = sigma_yy;

  power_now_[P_SHEAR] = g * (-virial_xy_ - mcxcy);
  power_now_[P_IMAGE] = p_image;
  power_now_[P_DN] = p_dn;
  power_now_[P_DT] = p_dt;
  power_now_[P_SPRING] = p_spring;
  power_now_[P_NORMAL] = p_normal;
  power_now_[P_ATOMS] = p_atoms;
  correction_weight_ = setup ? 0.5 : 1.0;
  for (int k = 0; k < P_COUNT; k++) {
    if (setup)
      power_[k].start(power_now_[k], dt);
    else
      power_[k].add(power_now_[k], dt);
  }
}

int FixEnergyBudget::pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc)
{
  // as AtomVecSphere::pack_comm_vel with `fix deform ... remap v`: an image's velocity gets
  // the box's rate of change for the images it crossed
  double dv[3] = {0.0, 0.0, 0.0};
  if (pbc_flag && domain->deform_vremap) {
    const double *h = comm_h_rate_;
    dv[0] = pbc[0] * h[0] + pbc[5] * h[5] + pbc[4] * h[4];
    dv[1] = pbc[1] * h[1] + pbc[3] * h[3];
    dv[2] = pbc[2] * h[2];
  }
  int m = 0;
  for (int a = 0; a < n; a++) {
    const double *u = &full_velocity_[6 * static_cast<size_t>(list[a])];
    for (int d = 0; d < 3; d++) buf[m++] = u[d] + dv[d];
    for (int d = 3; d < 6; d++) buf[m++] = u[d];
  }
  return 6;
}

void FixEnergyBudget::unpack_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int d = 0; d < 6; d++) full_velocity_[6 * static_cast<size_t>(i) + d] = buf[m++];
}

void FixEnergyBudget::gather()
{
  enum { N_LOCAL = L_COUNT, N_ALL = L_COUNT + P_COUNT };
  double local[N_ALL], global[N_ALL];
  for (int k = 0; k < L_COUNT; k++) local[k] = local_[k];
  for (int k = 0; k < P_COUNT; k++) local[N_LOCAL + k] = power_[k].value();
  MPI_Allreduce(local, global, N_ALL, MPI_DOUBLE, MPI_SUM, world);
  double maxima[M_COUNT];
  MPI_Allreduce(max_, maxima, M_COUNT, MPI_DOUBLE, MPI_MAX, world);
  const double *p = global + N_LOCAL;

  double torque_u = 0.0, torque_d = 0.0, torque_s = 0.0;
  if (torque_state_ == 1) {
    torque_u = torques_->compute_vector(TORQUE_ENERGY);
    torque_d = torques_->compute_vector(TORQUE_DISSIPATED) - torque_d0_;
    // what the torque springs gain at a fixed angle (k ~ a^3 changing with the overlap,
    // the angle's normal part dropped, opening contacts): f_torques[6]
    if (torques_->size_vector > TORQUE_SOURCE)
      torque_s = torques_->compute_vector(TORQUE_SOURCE) - torque_s0_;
  }
  double *o = out_;
  o[O_SHEAR] = p[P_SHEAR];
  o[O_DIL] = global[L_DIL];
  o[O_REMAP] = global[L_REMAP];
  o[O_IMAGE] = p[P_IMAGE];
  o[O_K] = global[L_K];
  o[O_UN] = global[L_UN];
  o[O_UT] = global[L_UT];
  o[O_UR] = torque_u;
  o[O_DN] = p[P_DN];
  o[O_DT] = p[P_DT];
  o[O_SLIDE] = global[L_SLIDE];
  o[O_PROJ] = global[L_PROJ];
  o[O_SOURCE] = global[L_SOURCE] + torque_s;
  o[O_DR] = torque_d;
  o[O_LAG] = global[L_LAG];
  o[O_ATOM_POWER] = p[P_ATOMS];
  o[O_DIL_EXACT] = global[L_DIL_EXACT];
  o[O_WIN] = o[O_SHEAR] + o[O_DIL_EXACT] + o[O_REMAP] + o[O_IMAGE] + o[O_LAG];
  o[O_STORED] = o[O_K] + o[O_UN] + o[O_UT] + o[O_UR] - (global[L_E0] + torque_u0_);
  o[O_DISSIPATED] = o[O_DN] + o[O_DT] + o[O_SLIDE] + o[O_PROJ] + o[O_DR];
  o[O_RESIDUAL] = o[O_WIN] + o[O_SOURCE] - o[O_STORED] - o[O_DISSIPATED];
  o[O_FORCE_ERR] = maxima[M_FORCE] > 0.0 ? maxima[M_FORCE_ERR] / maxima[M_FORCE] : 0.0;
  o[O_SPRING_ERR] = maxima[M_SPRING_ERR];
  o[O_TORQUES] = torque_state_;
  o[O_SPRING_GRAINS] = p[P_SPRING];
  o[O_SPRING_PAIR] = global[L_SPRING_PAIR];
  o[O_NORMAL_GRAINS] = p[P_NORMAL];
  o[O_UN0] = global[L_UN0];
  gathered_step_ = update->ntimestep;
}

double FixEnergyBudget::compute_vector(int index)
{
  if (gathered_step_ != update->ntimestep) gather();
  return index >= 0 && index < O_COUNT ? out_[index] : 0.0;
}
