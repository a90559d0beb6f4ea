#include "fix_contact_torques.h"

#include <algorithm>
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
#include "neighbor.h"
#include "pair_gran.h"
#include "update.h"

#include "contact_torque_law.h"
#include "granular_pair_access.h"
#include "input_parsing.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;
using namespace dryconv::layout::contact_torques;

namespace {
// Our slots in a contact's history: the rolling angle (3) then the twisting angle (1). Seen
// from the other grain, the rolling angle (a vector of omega_i - omega_j) changes sign (newton
// flag "1"); the twist angle, (omega_i - omega_j).n with n = (x_i - x_j)/r, does not ("0").
const int ROLLING_SLOTS = 3;
const int TWISTING_SLOTS = 1;
const double DEFAULT_DAMPING = 0.3;
const double TWIST_FRICTION_FACTOR = 3.0 * M_PI / 16.0;
const double INERTIA_FACTOR = 0.4; // I = 2/5 m R^2 for a solid sphere
enum { ROLL, TWIST };              // the two springs' columns in a ContactBlock
using Block = FixContactTorques::ContactBlock;
using Constants = FixContactTorques::ContactConstants;

// The kernel of a block: contact by contact, no branch and no aliasing, so that the compiler
// runs it in SIMD lanes (with one grain type; with more, the constants are looked up per
// contact). Its arguments are locals of the caller: the compiler cannot tell the fix's members
// from the block's columns.
template <bool ONE_TYPE, bool ROLLING, bool TWISTING, bool SETUP>
inline __attribute__((always_inline)) void spring_kernel(Block &b, int n, double dt,
                                                         double twice_eta, const Constants *table)
{
  const Constants only = table[0];
  for (int k = 0; k < n; k++) {
    const Constants &c = ONE_TYPE ? only : table[b.pair_type[k]];
    const double rsq = b.rsq[k], radsum = b.radsum[k], inertia_sum = b.inertia_sum[k];
    const double r = std::sqrt(rsq);
    // One division gives 1/r, R* = R_i R_j / (R_i + R_j) and I_eff = I_i I_j / (I_i + I_j).
    const double inv = 1.0 / (r * radsum * inertia_sum);
    const double rinv = radsum * inertia_sum * inv;
    const double reff = b.radius_product[k] * r * inertia_sum * inv;
    const double inertia_eff = b.inertia_product[k] * r * radsum * inv;
    const double overlap = radsum - r;
    const double a = dryconv::hertz_contact_radius(reff, overlap);
    const double a3 = a * a * a;
    // gamma = 2 eta sqrt(k I_eff) with k = c a^3: one square root serves both dashpots.
    const double damping = twice_eta * std::sqrt(inertia_eff * a3);
    const double normal[3] = {b.del[0][k] * rinv, b.del[1][k] * rinv, b.del[2][k] * rinv};
    const double a_force = dryconv::hertz_normal_force_times_radius(c.ystar, reff, overlap);
    const double w[3] = {b.wrel[0][k], b.wrel[1][k], b.wrel[2][k]};
    const double spin = w[0] * normal[0] + w[1] * normal[1] + w[2] * normal[2];
    double moment[3] = {0.0, 0.0, 0.0};
    dryconv::TorqueEnergy energy;
    if (ROLLING) {
      // Rolling: the tangential part of omega_i - omega_j, stiffness and cap as in init().
      const double roll_rate[3] = {w[0] - spin * normal[0], w[1] - spin * normal[1],
                                   w[2] - spin * normal[2]};
      double angle[3] = {b.angle[0][k], b.angle[1][k], b.angle[2][k]};
      dryconv::project_onto_plane(angle, normal);
      const bool sliding = dryconv::spring_dashpot_step<3, SETUP>(
          angle, roll_rate, c.rolling_stiffness * a3, c.rolling_sqrt_stiffness * damping,
          c.rolling_cap * a_force, dt, moment, &energy);
      for (int d = 0; d < 3; d++) b.angle[d][k] = angle[d];
      b.sliding[ROLL][k] = sliding ? 1.0 : 0.0;
      b.held[ROLL][k] = energy.held;
      b.stored[ROLL][k] = energy.stored;
      b.dissipated[ROLL][k] = energy.dissipated;
    }
    if (TWISTING) {
      // Twisting: the part of omega_i - omega_j along the normal.
      double angle = b.angle[3][k], twist;
      const bool sliding = dryconv::spring_dashpot_step<1, SETUP>(
          &angle, &spin, c.twisting_stiffness * a3, c.twisting_sqrt_stiffness * damping,
          c.twisting_cap * a_force, dt, &twist, &energy);
      b.angle[3][k] = angle;
      b.sliding[TWIST][k] = sliding ? 1.0 : 0.0;
      b.held[TWIST][k] = energy.held;
      b.stored[TWIST][k] = energy.stored;
      b.dissipated[TWIST][k] = energy.dissipated;
      for (int d = 0; d < 3; d++) moment[d] += twist * normal[d];
    }
    for (int d = 0; d < 3; d++) b.moment[d][k] = moment[d];
  }
}

// The kernel of a real step with one grain type (all the cases), also compiled for wider SIMD
// lanes, picked in init() for the CPU at hand. The same operations in each lane (no FMA: the
// file is built with -ffp-contract=off), so the same bits.
template <bool ROLLING, bool TWISTING>
__attribute__((target("avx2"))) void spring_kernel_avx2(Block &b, int n, double dt,
                                                        double twice_eta, const Constants *table)
{
  spring_kernel<true, ROLLING, TWISTING, false>(b, n, dt, twice_eta, table);
}

template <bool ROLLING, bool TWISTING>
__attribute__((target("avx512f,prefer-vector-width=512"))) void
spring_kernel_avx512(Block &b, int n, double dt, double twice_eta, const Constants *table)
{
  spring_kernel<true, ROLLING, TWISTING, false>(b, n, dt, twice_eta, table);
}

bool parse_yes_no(dryconv::ArgCursor &cur, const char *key)
{
  const std::string word = cur.value(key);
  if (word == "yes") return true;
  if (word == "no") return false;
  cur.fail(std::string("'") + key + "' must be 'yes' or 'no', got '" + word + "'");
}
} // namespace

FixContactTorques::FixContactTorques(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), rolling_(true), twisting_(true), rolling_coefficient_(-1.0),
      twisting_coefficient_(-1.0), damping_ratio_(DEFAULT_DAMPING), ntypes_(0), simd_(Simd::BASE),
      pair_(nullptr), history_offset_(-1), sliding_contacts_{0.0, 0.0}, contacts_(0.0),
      stored_energy_(0.0), dissipated_energy_(0.0), exchanged_energy_(0.0), seen_a_step_(false),
      pairs_listed_at_(-1)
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
    } else if (key == "simd") {
      simd_request_ = cur.value("simd");
      if (simd_request_ != "auto" && simd_request_ != "base" && simd_request_ != "avx2" &&
          simd_request_ != "avx512")
        cur.fail("'simd' must be 'auto', 'base', 'avx2' or 'avx512', got '" + simd_request_ + "'");
    } else {
      cur.fail_unknown("'rolling', 'twisting', 'rolling_coefficient', 'twisting_coefficient', "
                       "'damping' or 'simd'");
    }
  }
  if (!rolling_ && !twisting_)
    dryconv::fix_fail(error, this, "both torques are off: leave the fix out instead");

  vector_flag = 1;
  size_vector = OUT_COUNT;
  global_freq = 1;
  extvector = 0;
  restart_global = 1; // the cumulative energies [5], [6]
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
    dryconv::fix_fail(error, this,
                      "needs 'communicate single vel yes': ghost grains must carry "
                      "their angular velocity");
  history_offset_ = dryconv::extra_history_offset(this, pair_, error);
  // The kernel's SIMD lanes: the widest this CPU has, or the one asked for (`simd`, so that
  // the tests can hold every kernel against the others on one machine: same bits).
  __builtin_cpu_init();
  const bool avx512 = __builtin_cpu_supports("avx512f"), avx2 = __builtin_cpu_supports("avx2");
  if ((simd_request_ == "avx512" && !avx512) || (simd_request_ == "avx2" && !avx2))
    dryconv::fix_fail(error, this,
                      "simd " + simd_request_ +
                          " is not supported by this CPU: "
                          "use 'auto' (the default) or 'base'");
  if (simd_request_ == "auto")
    simd_ = avx512 ? Simd::AVX512 : avx2 ? Simd::AVX2 : Simd::BASE;
  else
    simd_ = simd_request_ == "avx512" ? Simd::AVX512
            : simd_request_ == "avx2" ? Simd::AVX2
                                      : Simd::BASE;

  ntypes_ = atom->ntypes;
  const std::vector<dryconv::PairMaterial> materials =
      dryconv::pair_materials(modify, style, ntypes_, false);
  constants_.assign(materials.size(), ContactConstants());
  for (size_t k = 0; k < materials.size(); k++) {
    const dryconv::PairMaterial &m = materials[k];
    ContactConstants &c = constants_[k];
    // Y* as the pair's; twisting with Johnson's G*, not the pair's (Mindlin's) (hertz_contact.h)
    c.ystar = dryconv::effective_youngs_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    const double gstar =
        dryconv::johnson_effective_shear_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    // Stiffnesses per a^3 and their square roots for the dashpots.
    c.rolling_stiffness = dryconv::rolling_stiffness(c.ystar, 1.0);
    c.twisting_stiffness = dryconv::twisting_stiffness(gstar, 1.0);
    c.rolling_sqrt_stiffness = std::sqrt(c.rolling_stiffness);
    c.twisting_sqrt_stiffness = std::sqrt(c.twisting_stiffness);
    c.rolling_cap = rolling_coefficient_ >= 0.0 ? rolling_coefficient_ : m.friction;
    c.twisting_cap =
        twisting_coefficient_ >= 0.0 ? twisting_coefficient_ : TWIST_FRICTION_FACTOR * m.friction;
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
  const double dt = advance ? update->dt : 0.0;

  // What a contact reads of its grains, one cache line per grain instead of four arrays
  // (x, radius, rmass, omega), for the owned grains and the ghosts.
  const int nall = atom->nlocal + atom->nghost;
  if (static_cast<int>(grains_.size()) < nall) grains_.resize(nall + nall / 4);
  {
    const double *x = atom->x[0], *omega = atom->omega[0]; // LAMMPS arrays: contiguous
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

  // Blocks of contacts (small enough to stay in the L1 cache), four loops each:
  // 1. collect_contacts: the pairs the pair style flagged, from a flat copy of the list;
  // 2. torque_block: what the kernel reads of their grains and history;
  // 3. the kernel: geometry, springs and dashpots in SIMD lanes (the square roots and
  //    divisions of a contact, a chain that stalled a single loop, run for many contacts at
  //    once, and no branch on the caps);
  // 4. the pairs out of contact dropped, then the history, torques and sums in the order of
  //    the neighbour list.
  // The arithmetic of each contact is the single loop's, term by term: same bits.
  if (pairs_listed_at_ != neighbor->ncalls) list_pairs();
  TorqueSums sums;
  using Collect = void (FixContactTorques::*)(double, TorqueSums &);
  const bool one_type = ntypes_ == 1;
  Collect collect;
  if (rolling_ && twisting_)
    collect = one_type ? &FixContactTorques::collect_contacts<true, true, true>
                       : &FixContactTorques::collect_contacts<false, true, true>;
  else if (rolling_)
    collect = one_type ? &FixContactTorques::collect_contacts<true, true, false>
                       : &FixContactTorques::collect_contacts<false, true, false>;
  else
    collect = one_type ? &FixContactTorques::collect_contacts<true, false, true>
                       : &FixContactTorques::collect_contacts<false, false, true>;
  (this->*collect)(dt, sums);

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

void FixContactTorques::list_pairs()
{
  // The listed pairs in the order of the neighbour list, flat: their grains, our slots and the
  // pair's flag. They change only when the list is built again (the contact history is moved
  // to new pages then too).
  NeighList *list = pair_->list;
  double **history = pair_->listgranhistory->firstdouble;
  int **touched_lists = pair_->listgranhistory->firstneigh;
  const int dnum = pair_->dnum();
  pairs_.clear();
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    double *history_i = history[i] + history_offset_;
    for (int jj = 0; jj < list->numneigh[i]; jj++)
      pairs_.push_back({i, jlist[jj] & NEIGHMASK, history_i + dnum * jj, touched_lists[i] + jj});
  }
  pairs_listed_at_ = neighbor->ncalls;
}

template <bool ONE_TYPE, bool ROLLING, bool TWISTING>
void FixContactTorques::collect_contacts(double dt, TorqueSums &sums)
{
  if (!block_) block_.reset(new ContactBlock);
  ContactBlock &b = *block_;
  // The pair flags every contact it has seen since the list was built; the history of the
  // others is zero (LIGGGHTS clears it at each rebuild). Each listed pair is written in the
  // block, and kept (n grows) if flagged: no branch (most listed pairs are flagged, not all:
  // a branch would be unpredictable), and one loop over all pairs, not a short one per grain
  // (a mispredicted exit for each).
  int n = 0;
  for (const ListedPair &pair : pairs_) {
    b.i[n] = pair.i;
    b.j[n] = pair.j;
    b.slots[n] = pair.slots;
    n += *pair.touched != 0;
    if (n == BLOCK) {
      torque_block<ONE_TYPE, ROLLING, TWISTING>(n, dt, sums);
      n = 0;
    }
  }
  torque_block<ONE_TYPE, ROLLING, TWISTING>(n, dt, sums);
}

template <bool ONE_TYPE, bool ROLLING, bool TWISTING>
void FixContactTorques::torque_block(int n, double dt, TorqueSums &sums)
{
  ContactBlock &b = *block_;
  constexpr int NSLOTS = (ROLLING ? ROLLING_SLOTS : 0) + (TWISTING ? TWISTING_SLOTS : 0);
  constexpr int FIRST_ANGLE = ROLLING ? 0 : ROLLING_SLOTS; // our first slot's angle column
  // The grains and angles of the block's pairs. No test of the overlap here: without a branch
  // the loads of many pairs are in flight at once (the grains are scattered in memory). The
  // pairs out of contact go through the kernel for nothing and are dropped after it.
  const Grain *g = grains_.data();
  const int *type = atom->type;
  for (int k = 0; k < n; k++) {
    if (!ONE_TYPE) b.pair_type[k] = (type[b.i[k]] - 1) * ntypes_ + (type[b.j[k]] - 1);
    const Grain &gi = g[b.i[k]], &gj = g[b.j[k]];
    const double dx = gi.x[0] - gj.x[0], dy = gi.x[1] - gj.x[1], dz = gi.x[2] - gj.x[2];
    b.del[0][k] = dx;
    b.del[1][k] = dy;
    b.del[2][k] = dz;
    b.wrel[0][k] = gi.omega[0] - gj.omega[0];
    b.wrel[1][k] = gi.omega[1] - gj.omega[1];
    b.wrel[2][k] = gi.omega[2] - gj.omega[2];
    b.rsq[k] = dx * dx + dy * dy + dz * dz;
    b.radsum[k] = gi.radius + gj.radius;
    b.radius_product[k] = gi.radius * gj.radius;
    b.inertia_product[k] = gi.inertia * gj.inertia;
    b.inertia_sum[k] = gi.inertia + gj.inertia;
    const double *slots = b.slots[k];
    for (int s = 0; s < NSLOTS; s++) b.angle[FIRST_ANGLE + s][k] = slots[s];
  }

  const double twice_eta = 2.0 * damping_ratio_;
  const ContactConstants *table = constants_.data();
  // A setup (dt = 0) decides on the caps with a rule of its own (contact_torque_law.h).
  if (dt == 0.0)
    spring_kernel<ONE_TYPE, ROLLING, TWISTING, true>(b, n, dt, twice_eta, table);
  else if (ONE_TYPE && simd_ == Simd::AVX512)
    spring_kernel_avx512<ROLLING, TWISTING>(b, n, dt, twice_eta, table);
  else if (ONE_TYPE && simd_ == Simd::AVX2)
    spring_kernel_avx2<ROLLING, TWISTING>(b, n, dt, twice_eta, table);
  else
    spring_kernel<ONE_TYPE, ROLLING, TWISTING, false>(b, n, dt, twice_eta, table);

  // What needs the contact's history and the grains, one contact after the other.
  double *__restrict torque = atom->torque[0]; // contiguous, 3 per grain
  const int nlocal = atom->nlocal;
  // Local sums: the compiler cannot keep members in registers across the stores to torque[]
  // and to the history (they might alias).
  double contacts = sums.contacts, rolling_sliding = sums.rolling_sliding;
  double twisting_sliding = sums.twisting_sliding;
  double held = sums.held, stored = sums.stored, dissipated = sums.dissipated;
  // Grain i's torque stays in registers while its contacts follow one another: they are
  // consecutive, and none of them reaches i as its j (the list holds a pair once). The same
  // additions in the same order as through memory.
  int current = -1;
  double torque_i[3] = {0.0, 0.0, 0.0};
  double ghost_row[3]; // what a ghost j would get: its owner applies its own half
  for (int k = 0; k < n; k++) {
    double *slots = b.slots[k];
    if (b.rsq[k] >= b.radsum[k] * b.radsum[k]) {
      // Out of contact: the springs are unloaded (a new contact starts from zero).
      for (int s = 0; s < NSLOTS; s++) slots[s] = 0.0;
      continue;
    }
    const int i = b.i[k], j = b.j[k];
    if (i != current) {
      if (current >= 0)
        for (int d = 0; d < 3; d++) torque[3 * current + d] = torque_i[d];
      current = i;
      for (int d = 0; d < 3; d++) torque_i[d] = torque[3 * i + d];
    }
    for (int s = 0; s < NSLOTS; s++) slots[s] = b.angle[FIRST_ANGLE + s][k];
    // A contact with a ghost is seen from both of its owners: count each view as a half.
    const double share = (j < nlocal) ? 1.0 : 0.5;
    contacts += share;
    if (ROLLING) {
      rolling_sliding += b.sliding[ROLL][k] * share;
      held += b.held[ROLL][k] * share;
      stored += b.stored[ROLL][k] * share;
      dissipated += b.dissipated[ROLL][k] * share;
    }
    if (TWISTING) {
      twisting_sliding += b.sliding[TWIST][k] * share;
      held += b.held[TWIST][k] * share;
      stored += b.stored[TWIST][k] * share;
      dissipated += b.dissipated[TWIST][k] * share;
    }
    // A pure couple: equal and opposite on the two grains (newton off: j only if owned).
    for (int d = 0; d < 3; d++) torque_i[d] += b.moment[d][k];
    double *torque_j = j < nlocal ? torque + 3 * j : ghost_row;
    for (int d = 0; d < 3; d++) torque_j[d] -= b.moment[d][k];
  }
  if (current >= 0)
    for (int d = 0; d < 3; d++) torque[3 * current + d] = torque_i[d];
  sums.contacts = contacts;
  sums.rolling_sliding = rolling_sliding;
  sums.twisting_sliding = twisting_sliding;
  sums.held = held;
  sums.stored = stored;
  sums.dissipated = dissipated;
}

double FixContactTorques::compute_vector(int index)
{
  // 1: contacts; 2, 3: fractions of them whose rolling, twisting spring is at its cap;
  // 4: energy stored in the springs; 5, 6: energy dissipated, and gained other than by the
  // rotation, since the fix was created (fix_contact_torques.h).
  double local[OUT_COUNT] = {contacts_,      sliding_contacts_[0], sliding_contacts_[1],
                             stored_energy_, dissipated_energy_,   exchanged_energy_};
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
