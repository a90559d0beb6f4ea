#include "fix_contact_torques.h"

#include <cmath>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "mpi.h"
#include "neigh_list.h"
#include "pair_gran.h"
#include "update.h"

#include "contact_torque_law.h"
#include "granular_pair_access.h"
#include "input_parsing.h"

using namespace LAMMPS_NS;

namespace {
// Our slots in a contact's history: the rolling angle (3) then the twisting angle (1). Seen
// from the other grain, the rolling angle (a vector of omega_i - omega_j) changes sign (newton
// flag "1"); the twist angle, (omega_i - omega_j).n with n = (x_i - x_j)/r, does not ("0").
const int ROLLING_SLOTS = 3;
const int TWISTING_SLOTS = 1;
const double DEFAULT_DAMPING = 0.3;
const double TWIST_FRICTION_FACTOR = 3.0 * M_PI / 16.0;
const double INERTIA_FACTOR = 0.4;  // I = 2/5 m R^2 for a solid sphere
enum {
  OUT_CONTACTS, OUT_ROLLING_SLIDING, OUT_TWISTING_SLIDING, OUT_STORED, OUT_DISSIPATED,
  OUT_EXCHANGED, OUT_COUNT
};

// Pass 2 of apply_torques: the geometry of n contacts, one column per quantity. Free of
// branches and aliasing (restrict), so that the compiler runs it in SIMD lanes.
void contact_geometry(int n, double twice_eta, const double *__restrict rsq,
                      const double *__restrict radsum, const double *__restrict radius_product,
                      const double *__restrict inertia_product,
                      const double *__restrict inertia_sum, double *__restrict rinv,
                      double *__restrict reff, double *__restrict overlap,
                      double *__restrict a3, double *__restrict damping_scale)
{
  for (int k = 0; k < n; k++) {
    const double r = std::sqrt(rsq[k]);
    // One division gives 1/r, R* = R_i R_j / (R_i + R_j) and I_eff = I_i I_j / (I_i + I_j).
    const double inv = 1.0 / (r * radsum[k] * inertia_sum[k]);
    rinv[k] = radsum[k] * inertia_sum[k] * inv;
    const double r_star = radius_product[k] * r * inertia_sum[k] * inv;
    const double inertia_eff = inertia_product[k] * r * radsum[k] * inv;
    const double delta = radsum[k] - r;
    const double a = dryconv::hertz_contact_radius(r_star, delta);
    const double a_cubed = a * a * a;
    reff[k] = r_star;
    overlap[k] = delta;
    a3[k] = a_cubed;
    // gamma = 2 eta sqrt(k I_eff) with k = c a^3: one square root serves both dashpots.
    damping_scale[k] = twice_eta * std::sqrt(inertia_eff * a_cubed);
  }
}

bool parse_yes_no(dryconv::ArgCursor &cur, const char *key)
{
  const std::string word = cur.value(key);
  if (word == "yes") return true;
  if (word == "no") return false;
  cur.fail(std::string("'") + key + "' must be 'yes' or 'no', got '" + word + "'");
}
}  // namespace

FixContactTorques::FixContactTorques(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), rolling_(true), twisting_(true), rolling_coefficient_(-1.0),
    twisting_coefficient_(-1.0), damping_ratio_(DEFAULT_DAMPING), ntypes_(0), pair_(nullptr),
    history_offset_(-1), sliding_contacts_{0.0, 0.0}, contacts_(0.0), stored_energy_(0.0),
    dissipated_energy_(0.0), exchanged_energy_(0.0), seen_a_step_(false)
{
  if (igroup != 0) dryconv::fix_fail(error, this, "the group must be 'all'");
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  while (cur.more()) {
    const std::string key = cur.keyword();
    if (key == "rolling") {
      rolling_ = parse_yes_no(cur, "rolling");
    } else if (key == "twisting") {
      twisting_ = parse_yes_no(cur, "twisting");
    } else if (key == "rolling_coefficient") {
      rolling_coefficient_ = dryconv::parse_real(cur, "rolling_coefficient", 0.0, true);
    } else if (key == "twisting_coefficient") {
      twisting_coefficient_ = dryconv::parse_real(cur, "twisting_coefficient", 0.0, true);
    } else if (key == "damping") {
      damping_ratio_ = dryconv::parse_real(cur, "damping", 0.0, true);
      if (damping_ratio_ > 1.0) cur.fail("'damping' (fraction of critical) must be in [0, 1]");
    } else {
      cur.fail_unknown("'rolling', 'twisting', 'rolling_coefficient', 'twisting_coefficient' or "
                       "'damping'");
    }
  }
  if (!rolling_ && !twisting_)
    dryconv::fix_fail(error, this, "both torques are off: leave the fix out instead");

  vector_flag = 1;
  size_vector = OUT_COUNT;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;  // the cumulative energies [5], [6]
}

int FixContactTorques::setmask()
{
  return FixConst::POST_FORCE;
}

int FixContactTorques::n_history_extra()
{
  return (rolling_ ? ROLLING_SLOTS : 0) + (twisting_ ? TWISTING_SLOTS : 0);
}

bool FixContactTorques::history_args(char **args)
{
  static char names[4][16] = {"rollingAngleX", "rollingAngleY", "rollingAngleZ", "twistAngle"};
  static char flips[4][2] = {"1", "1", "1", "0"};
  int slot = 0;
  for (int k = rolling_ ? 0 : 3; k < (twisting_ ? 4 : 3); k++, slot++) {
    args[2 * slot] = names[k];
    args[2 * slot + 1] = flips[k];
  }
  return true;
}

void FixContactTorques::init()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) dryconv::fix_fail(error, this, "needs a granular pair style (pair_style gran ...)");
  if (!atom->omega_flag || !atom->torque_flag || !atom->radius_flag || !atom->rmass_flag)
    dryconv::fix_fail(error, this, "needs atom_style granular (radius, mass, omega, torque)");
  if (!comm->ghost_velocity)
    dryconv::fix_fail(error, this, "needs 'communicate single vel yes': ghost grains must carry "
                                   "their angular velocity");
  history_offset_ = dryconv::extra_history_offset(this, pair_, error);

  ntypes_ = atom->ntypes;
  auto *youngs = dryconv::material_table(modify, style, "youngsModulus", false, ntypes_);
  auto *poisson = dryconv::material_table(modify, style, "poissonsRatio", false, ntypes_);
  auto *friction = dryconv::material_table(modify, style, "coefficientFriction", true, ntypes_);
  constants_.assign(ntypes_ * ntypes_, ContactConstants());
  for (int i = 0; i < ntypes_; i++) {
    for (int j = 0; j < ntypes_; j++) {
      const double yi = youngs->compute_vector(i), yj = youngs->compute_vector(j);
      const double ni = poisson->compute_vector(i), nj = poisson->compute_vector(j);
      const double mu = friction->compute_array(i, j);
      ContactConstants &c = constants_[i * ntypes_ + j];
      // Y* as the pair's (contact_torque_law.h); 1/G* = 1/G_i + 1/G_j, G = Y / (2 (1 + nu)).
      c.ystar = dryconv::effective_youngs(yi, ni, yj, nj);
      const double gstar = 1.0 / (2.0 * (1.0 + ni) / yi + 2.0 * (1.0 + nj) / yj);
      // Stiffnesses per a^3 (contact_torque_law.h) and their square roots for the dashpots.
      c.rolling_stiffness = dryconv::rolling_stiffness(c.ystar, 1.0);
      c.twisting_stiffness = dryconv::twisting_stiffness(gstar, 1.0);
      c.rolling_sqrt_stiffness = std::sqrt(c.rolling_stiffness);
      c.twisting_sqrt_stiffness = std::sqrt(c.twisting_stiffness);
      c.rolling_cap = rolling_coefficient_ >= 0.0 ? rolling_coefficient_ : mu;
      c.twisting_cap =
          twisting_coefficient_ >= 0.0 ? twisting_coefficient_ : TWIST_FRICTION_FACTOR * mu;
    }
  }
}

void FixContactTorques::setup(int /*vflag*/)
{
  // The setup forces act on the stored angles; only real steps advance them.
  apply_torques(false);
}

void FixContactTorques::post_force(int /*vflag*/)
{
  apply_torques(true);
}

void FixContactTorques::apply_torques(bool advance)
{
  NeighList *list = pair_->list;
  double **history = pair_->listgranhistory->firstdouble;
  const int dnum = pair_->dnum();
  const double dt = advance ? update->dt : 0.0;
  const int nslots = n_history_extra();

  // What a contact reads of its grains, one cache line per grain instead of four arrays
  // (x, radius, rmass, omega), for the owned grains and the ghosts.
  const int nall = atom->nlocal + atom->nghost;
  if (static_cast<int>(grains_.size()) < nall) grains_.resize(nall + nall / 4);
  {
    const double *x = atom->x[0], *omega = atom->omega[0];  // LAMMPS arrays: contiguous
    const double *radius = atom->radius, *rmass = atom->rmass;
    Grain *g = grains_.data();
    for (int i = 0; i < nall; i++) {
      g[i].x[0] = x[3 * i];
      g[i].x[1] = x[3 * i + 1];
      g[i].x[2] = x[3 * i + 2];
      g[i].radius = radius[i];
      g[i].inertia = INERTIA_FACTOR * rmass[i] * radius[i] * radius[i];
      g[i].omega[0] = omega[3 * i];
      g[i].omega[1] = omega[3 * i + 1];
      g[i].omega[2] = omega[3 * i + 2];
    }
  }

  // Three passes over blocks of contacts (small enough to stay in the L1 cache), so that the
  // square roots and the division of a contact (a chain of four, which stalled the single
  // loop) run for many contacts at once, in SIMD lanes:
  // 1. collect the contacts (pairs the pair style flagged that overlap now);
  // 2. their geometry: 1/r, R*, delta, a^3 and the dashpot scale (contact_geometry);
  // 3. the spring-dashpots and the torques, in the order of the neighbour list (torque_block).
  // The arithmetic of each contact is the single loop's, term by term: same bits.
  ContactBuffer &b = buffer_;
  const Grain *g = grains_.data();
  TorqueSums sums;
  int n = 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int *touched = pair_->listgranhistory->firstneigh[i];
    const int jnum = list->numneigh[i];
    if (n + jnum > BLOCK) {
      torque_block(n, dt, sums);
      n = 0;
    }
    b.reserve(n + jnum);
    const Grain gi = g[i];
    double *history_i = history[i] + history_offset_;
    // The pair flags every contact it has seen since the list was built; the history of the
    // others is zero (LIGGGHTS clears it at each rebuild). Their indices first, without a
    // branch (about 60 % of the listed pairs are flagged: a branch would be unpredictable).
    int *flagged = b.flagged.data();
    int m = 0;
    for (int jj = 0; jj < jnum; jj++) {
      flagged[m] = jj;
      m += touched[jj] != 0;
    }
    for (int f = 0; f < m; f++) {
      const int jj = flagged[f];
      const int j = jlist[jj] & NEIGHMASK;
      const Grain &gj = g[j];
      double *slots = history_i + dnum * jj;
      const double dx = gi.x[0] - gj.x[0], dy = gi.x[1] - gj.x[1], dz = gi.x[2] - gj.x[2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = gi.radius + gj.radius;
      if (rsq >= radsum * radsum) {
        // Out of contact: the springs are unloaded (a new contact starts from zero).
        for (int k = 0; k < nslots; k++) slots[k] = 0.0;
        continue;
      }
      b.i[n] = i;
      b.j[n] = j;
      b.slots[n] = slots;
      b.del[0][n] = dx;
      b.del[1][n] = dy;
      b.del[2][n] = dz;
      b.wrel[0][n] = gi.omega[0] - gj.omega[0];
      b.wrel[1][n] = gi.omega[1] - gj.omega[1];
      b.wrel[2][n] = gi.omega[2] - gj.omega[2];
      b.rsq[n] = rsq;
      b.radsum[n] = radsum;
      b.radius_product[n] = gi.radius * gj.radius;
      b.inertia_product[n] = gi.inertia * gj.inertia;
      b.inertia_sum[n] = gi.inertia + gj.inertia;
      n++;
    }
  }
  torque_block(n, dt, sums);

  contacts_ = sums.contacts;
  sliding_contacts_[0] = sums.rolling_sliding;
  sliding_contacts_[1] = sums.twisting_sliding;
  // [6]: what the springs hold at the start of this step (the last step's angles at this
  // step's stiffness, in this step's contacts) less what they held at the end of the last one.
  // Also between runs (grains displaced), but not at the first call of this fix (after a
  // read_restart, [4] of the last step is not in memory: the setup's [4] starts the count).
  if (seen_a_step_) exchanged_energy_ += sums.held - stored_energy_;
  seen_a_step_ = true;
  stored_energy_ = sums.stored;
  dissipated_energy_ += sums.dissipated;
}

void FixContactTorques::torque_block(int n, double dt, TorqueSums &sums)
{
  ContactBuffer &b = buffer_;
  contact_geometry(n, 2.0 * damping_ratio_, b.rsq.data(), b.radsum.data(),
                   b.radius_product.data(), b.inertia_product.data(), b.inertia_sum.data(),
                   b.rinv.data(), b.reff.data(), b.overlap.data(), b.a3.data(),
                   b.damping_scale.data());
  const bool one_type = ntypes_ == 1;
  if (!one_type) {
    const int *type = atom->type;
    for (int k = 0; k < n; k++)
      b.pair_type[k] = (type[b.i[k]] - 1) * ntypes_ + (type[b.j[k]] - 1);
  }
  (one_type ? spring_constants<true> : spring_constants<false>)(
      n, constants_.data(), b.pair_type.data(), b.del[0].data(), b.del[1].data(),
      b.del[2].data(), b.wrel[0].data(), b.wrel[1].data(), b.wrel[2].data(), b.rinv.data(),
      b.reff.data(), b.overlap.data(), b.a3.data(), b.damping_scale.data(), b.normal[0].data(),
      b.normal[1].data(), b.normal[2].data(), b.spin.data(), b.roll_rate[0].data(),
      b.roll_rate[1].data(), b.roll_rate[2].data(), b.roll_stiffness.data(),
      b.roll_dashpot.data(), b.roll_cap.data(), b.twist_stiffness.data(),
      b.twist_dashpot.data(), b.twist_cap.data());

  // Pass 3b: what needs the contact's history, one contact after the other.
  double *__restrict torque = atom->torque[0];  // contiguous, 3 per grain
  const int nlocal = atom->nlocal;
  const int twist_slot = rolling_ ? ROLLING_SLOTS : 0;
  const int *ci = b.i.data(), *cj = b.j.data();
  double *const *cslots = b.slots.data();
  const double *__restrict nx = b.normal[0].data(), *__restrict ny = b.normal[1].data();
  const double *__restrict nz = b.normal[2].data(), *__restrict spin_k = b.spin.data();
  const double *__restrict rx = b.roll_rate[0].data(), *__restrict ry = b.roll_rate[1].data();
  const double *__restrict rz = b.roll_rate[2].data();
  const double *__restrict kr = b.roll_stiffness.data(), *__restrict gr = b.roll_dashpot.data();
  const double *__restrict cr = b.roll_cap.data(), *__restrict kt = b.twist_stiffness.data();
  const double *__restrict gt = b.twist_dashpot.data(), *__restrict ct = b.twist_cap.data();
  // Local sums: the compiler cannot keep members in registers across the stores to torque[]
  // and to the history (they might alias).
  double contacts = sums.contacts, rolling_sliding = sums.rolling_sliding;
  double twisting_sliding = sums.twisting_sliding;
  double held = sums.held, stored = sums.stored, dissipated = sums.dissipated;
  dryconv::TorqueEnergy energy;
  for (int k = 0; k < n; k++) {
    const int i = ci[k], j = cj[k];
    double *slots = cslots[k];
    // A contact with a ghost is seen from both of its owners: count each view as a half.
    const double share = (j < nlocal) ? 1.0 : 0.5;
    contacts += share;
    const double normal[3] = {nx[k], ny[k], nz[k]};
    double moment[3] = {0.0, 0.0, 0.0};
    if (rolling_) {
      const double roll_rate[3] = {rx[k], ry[k], rz[k]};
      double angle[3] = {slots[0], slots[1], slots[2]};
      dryconv::project_onto_plane(angle, normal);
      const bool sliding = dryconv::spring_dashpot_torque<3>(angle, roll_rate, kr[k], gr[k],
                                                             cr[k], dt, moment, &energy);
      for (int d = 0; d < ROLLING_SLOTS; d++) slots[d] = angle[d];
      rolling_sliding += sliding * share;
      held += energy.held * share;
      stored += energy.stored * share;
      dissipated += energy.dissipated * share;
    }
    if (twisting_) {
      double twist, angle = slots[twist_slot];
      const double spin = spin_k[k];
      const bool sliding = dryconv::spring_dashpot_torque<1>(&angle, &spin, kt[k], gt[k], ct[k],
                                                             dt, &twist, &energy);
      slots[twist_slot] = angle;
      twisting_sliding += sliding * share;
      held += energy.held * share;
      stored += energy.stored * share;
      dissipated += energy.dissipated * share;
      for (int d = 0; d < 3; d++) moment[d] += twist * normal[d];
    }
    // A pure couple: equal and opposite on the two grains (newton off: j only if owned).
    for (int d = 0; d < 3; d++) torque[3 * i + d] += moment[d];
    if (j < nlocal)
      for (int d = 0; d < 3; d++) torque[3 * j + d] -= moment[d];
  }
  sums.contacts = contacts;
  sums.rolling_sliding = rolling_sliding;
  sums.twisting_sliding = twisting_sliding;
  sums.held = held;
  sums.stored = stored;
  sums.dissipated = dissipated;
}

// Pass 3a: the contact normal, the relative rotation rates and the springs' stiffnesses,
// dashpots and caps of a block, column by column. Static, with restrict arguments: with one
// grain type, the compiler runs it in SIMD lanes.
template <bool ONE_TYPE>
void FixContactTorques::spring_constants(
    int n, const ContactConstants *table, const int *__restrict pair_type,
    const double *__restrict dx, const double *__restrict dy, const double *__restrict dz,
    const double *__restrict wx, const double *__restrict wy, const double *__restrict wz,
    const double *__restrict rinv_k, const double *__restrict reff_k,
    const double *__restrict overlap_k, const double *__restrict a3_k,
    const double *__restrict damping_k, double *__restrict nx, double *__restrict ny,
    double *__restrict nz, double *__restrict spin_k, double *__restrict rx,
    double *__restrict ry, double *__restrict rz, double *__restrict kr,
    double *__restrict gr, double *__restrict cr, double *__restrict kt,
    double *__restrict gt, double *__restrict ct)
{
  const ContactConstants only = table[0];
  for (int k = 0; k < n; k++) {
    const ContactConstants &c = ONE_TYPE ? only : table[pair_type[k]];
    const double rinv = rinv_k[k], reff = reff_k[k], overlap = overlap_k[k], a3 = a3_k[k];
    const double normal[3] = {dx[k] * rinv, dy[k] * rinv, dz[k] * rinv};
    // a F_n = a 4/3 Y* a^3 / R* = 4/3 Y* R* delta^2 (hertz_normal_force with a^2 = R* delta)
    const double a_force = 4.0 / 3.0 * c.ystar * reff * overlap * overlap;
    const double spin = wx[k] * normal[0] + wy[k] * normal[1] + wz[k] * normal[2];
    nx[k] = normal[0];
    ny[k] = normal[1];
    nz[k] = normal[2];
    spin_k[k] = spin;
    rx[k] = wx[k] - spin * normal[0];
    ry[k] = wy[k] - spin * normal[1];
    rz[k] = wz[k] - spin * normal[2];
    kr[k] = c.rolling_stiffness * a3;
    gr[k] = c.rolling_sqrt_stiffness * damping_k[k];
    cr[k] = c.rolling_cap * a_force;
    kt[k] = c.twisting_stiffness * a3;
    gt[k] = c.twisting_sqrt_stiffness * damping_k[k];
    ct[k] = c.twisting_cap * a_force;
  }
}

void FixContactTorques::ContactBuffer::reserve(int size)
{
  if (size <= static_cast<int>(rsq.size())) return;
  const size_t grown = 2 * static_cast<size_t>(size);  // amortised: few regrowths per run
  i.resize(grown);
  j.resize(grown);
  flagged.resize(grown);
  pair_type.resize(grown);
  slots.resize(grown);
  for (std::vector<double> *column : {&rsq, &radsum, &radius_product, &inertia_product,
                                      &inertia_sum, &rinv, &reff, &overlap, &a3,
                                      &damping_scale, &spin, &roll_stiffness, &roll_dashpot,
                                      &roll_cap, &twist_stiffness, &twist_dashpot, &twist_cap})
    column->resize(grown);
  for (int d = 0; d < 3; d++)
    for (std::vector<double> *column : {&del[d], &wrel[d], &normal[d], &roll_rate[d]})
      column->resize(grown);
}

double FixContactTorques::compute_vector(int index)
{
  // 1: contacts; 2, 3: fractions of them whose rolling, twisting spring is at its cap;
  // 4: energy stored in the springs; 5, 6: energy dissipated, and gained other than by the
  // rotation, since the fix was created (fix_contact_torques.h).
  double local[OUT_COUNT] = {contacts_, sliding_contacts_[0], sliding_contacts_[1],
                             stored_energy_, dissipated_energy_, exchanged_energy_};
  double global[OUT_COUNT];
  MPI_Allreduce(local, global, OUT_COUNT, MPI_DOUBLE, MPI_SUM, world);
  if (index == OUT_ROLLING_SLIDING || index == OUT_TWISTING_SLIDING)
    return global[OUT_CONTACTS] > 0.0 ? global[index] / global[OUT_CONTACTS] : 0.0;
  return global[index];
}

void FixContactTorques::write_restart(FILE *fp)
{
  // Called on every rank; rank 0 writes the sum, as LAMMPS fixes with a global state do.
  const double local[2] = {dissipated_energy_, exchanged_energy_};
  double total[2];
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0) {
    const int size = sizeof(total);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(total, sizeof(double), 2, fp);
  }
}

void FixContactTorques::restart(char *buf)
{
  // The sums are kept on rank 0 only, so that the ranks still add up to them.
  double total[2];
  std::memcpy(total, buf, sizeof(total));
  dissipated_energy_ = comm->me == 0 ? total[0] : 0.0;
  exchanged_energy_ = comm->me == 0 ? total[1] : 0.0;
}
