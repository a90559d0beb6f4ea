#include "fix_heat_contact_conduction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_property_atom.h"
#include "force.h"
#include "modify.h"
#include "mpi.h"
#include "pair_gran.h"
#include "update.h"

#include "contact_loop.h"
#include "heat_conduction_law.h"
#include "hertz_contact.h"
#include "input_parsing.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;
namespace heat_layout = dryconv::layout::heat_contact_conduction;

namespace {
const int Y = 1;
const double THETA_SPANS = 100.0; // |theta| above this many G H stops the run

// x rounded up to 3 significant digits, so that "%.3g" of it is not below x.
double round_up(double x)
{
  if (!(x > 0.0) || !std::isfinite(x)) return x;
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 2.0);
  return std::ceil(x / unit) * unit;
}
} // namespace

FixHeatContactConduction::FixHeatContactConduction(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), gradient_(0.0), conductivity_(1.0), every_(1), chebyshev_(true),
      theta_(nullptr), pair_(nullptr), contacts_step_(-1), last_conduction_step_(update->ntimestep),
      substeps_used_(0), advected_per_capacity_(0.0)
{
  if (igroup != 0) dryconv::fix_fail(error, this, "the group must be 'all'");
  bool have_gradient = false;
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  while (cur.more()) {
    const std::string key = cur.keyword();
    if (key == "gradient") {
      gradient_ = dryconv::parse_real(cur, "gradient", -HUGE_VAL, true);
      have_gradient = true;
    } else if (key == "conductivity") {
      conductivity_ = dryconv::parse_real(cur, "conductivity", 0.0, false);
    } else if (key == "every") {
      every_ = dryconv::parse_int(cur, "every", 1);
    } else if (key == "method") {
      const std::string method = cur.value("method");
      if (method != "chebyshev" && method != "euler")
        dryconv::fix_fail(error, this,
                          "method '" + method + "' is not known: use 'chebyshev' or 'euler'");
      chebyshev_ = method == "chebyshev";
    } else if (key == "capacity") {
      // one number per field: capacity C1 C2 ...
      do {
        capacity_.push_back(dryconv::parse_real(cur, "capacity", 0.0, false));
      } while (cur.next_is_number());
    } else {
      cur.fail_unknown("'gradient', 'capacity', 'conductivity', 'every' or 'method'");
    }
  }
  if (!have_gradient) dryconv::fix_fail(error, this, "missing 'gradient' (mean dT/dy)");
  if (capacity_.empty())
    dryconv::fix_fail(error, this, "missing 'capacity' (one heat capacity per field, > 0)");

  theta_id_ = std::string(id) + "_theta";
  vector_flag = 1;
  size_vector = static_cast<int>(capacity_.size()) * heat_layout::PER_FIELD_COUNT +
                heat_layout::FIELDS_THEN_COUNT;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  comm_forward = static_cast<int>(capacity_.size()); // the most a sub-step sends per grain
}

// One field is stored as a "scalar" property/atom, several as a "vector" (post_create).
double &FixHeatContactConduction::theta_at(int i, int k)
{
  return capacity_.size() > 1 ? theta_->array_atom[i][k] : theta_->vector_atom[i];
}

double FixHeatContactConduction::theta(int i, int k) const
{
  return capacity_.size() > 1 ? theta_->array_atom[i][k] : theta_->vector_atom[i];
}

void FixHeatContactConduction::post_create()
{
  // One column per field, kept across migration and restarts, sent to ghosts, starting at 0
  // (LIGGGHTS's "vector" style needs two values or more: one field is a "scalar").
  std::vector<std::string> words = {theta_id_,
                                    "all",
                                    "property/atom",
                                    theta_id_,
                                    capacity_.size() > 1 ? "vector" : "scalar",
                                    "yes",
                                    "yes",
                                    "no"};
  for (size_t k = 0; k < capacity_.size(); k++) words.push_back("0.0");
  std::vector<char *> args;
  for (auto &w : words) args.push_back(&w[0]);
  theta_ = modify->add_fix_property_atom(static_cast<int>(args.size()), args.data(), style);
}

int FixHeatContactConduction::setmask()
{
  // advection right after the drift, before a grain that wraps through y has its v_y shifted
  // by the image velocity dH/dt (Domain::pbc with remap v): the v that moved it is the one used
  return FixConst::POST_INTEGRATE | FixConst::POST_FORCE;
}

void FixHeatContactConduction::post_integrate()
{
  advect();
}

void FixHeatContactConduction::init()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_) dryconv::fix_fail(error, this, "needs a granular pair style (pair_style gran ...)");
  if (!atom->rmass_flag || !atom->radius_flag)
    dryconv::fix_fail(error, this, "needs atom_style granular (radius and mass)");
  theta_ = static_cast<FixPropertyAtom *>(modify->find_fix_id(theta_id_.c_str()));
  if (!theta_) dryconv::fix_fail(error, this, "its property/atom " + theta_id_ + " was deleted");
}

void FixHeatContactConduction::advect()
{
  // A grain carries its temperature as it moves: T is unchanged by the displacement
  // dy = v_y dt of this step (v at the half step, which velocity Verlet just moved x by), so
  // theta = T - G y falls by G dy. Wrapping through y changes neither T nor theta.
  const int nfields = static_cast<int>(capacity_.size());
  const double shift = gradient_ * update->dt;
  double **v = atom->v;
  const double *rmass = atom->rmass;
  double advected = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    const double dtheta = dryconv::advected_theta_change(shift, v[i][Y]);
    if (nfields == 1) {
      theta_->vector_atom[i] += dtheta;
    } else {
      double *row = theta_->array_atom[i];
      for (int k = 0; k < nfields; k++) row[k] += dtheta;
    }
    advected += rmass[i] * dtheta;
  }
  advected_per_capacity_ += advected;
}

void FixHeatContactConduction::collect_contacts()
{
  // Pairs of two owned grains first, then pairs with a ghost j: conduct() updates both sides
  // of the first and only i of the others (the rank owning j has the pair too, newton off).
  double **x = atom->x;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  contact_i_.clear();
  contact_j_.clear();
  contact_g_.clear();
  contact_dy_.clear();
  ghost_contacts_.clear();
  contacts_step_ = update->ntimestep;
  int **touched = pair_->listgranhistory ? pair_->listgranhistory->firstneigh : nullptr;
  dryconv::for_each_overlap(
      pair_->list, x, radius,
      [&](int i, int j, double rsq, double radsum) {
        const double reff = dryconv::effective_radius(radius[i], radius[j]);
        const double a = dryconv::hertz_contact_radius(reff, radsum - std::sqrt(rsq));
        const double g = dryconv::smooth_contact_conductance(conductivity_, a);
        const double dy = x[j][1] - x[i][1]; // y_j - y_i of the touching image
        if (j < nlocal) {
          contact_i_.push_back(i);
          contact_j_.push_back(j);
          contact_g_.push_back(g);
          contact_dy_.push_back(dy);
        } else {
          ghost_contacts_.push_back({i, j, g, dy});
        }
      },
      touched);
  owned_pairs_ = contact_i_.size();
  for (const GhostContact &c : ghost_contacts_) {
    contact_i_.push_back(c.i);
    contact_j_.push_back(c.j);
    contact_g_.push_back(c.g);
    contact_dy_.push_back(c.dy);
  }
}

void FixHeatContactConduction::ensure_current_contacts()
{
  if (contacts_step_ != update->ntimestep) collect_contacts();
}

void FixHeatContactConduction::post_force(int /*vflag*/)
{ // Conduction every `every_` steps over the steps since the last one, on this step's contacts
  // (a first-order sampling of the contact network; its error is measured in `make accuracy`).
  if (update->ntimestep % every_ != 0) return;
  const double interval = (update->ntimestep - last_conduction_step_) * update->dt;
  last_conduction_step_ = update->ntimestep;
  if (interval <= 0.0) return;
  collect_contacts();
  prepare_work_columns();

  const std::int64_t stages_max = schedule_fields(interval, fastest_grain_rate());
  conduct(stages_max);
  substeps_used_ = stages_max;
}

// The first update's stages, from the contacts of the setup: a field that would need more than
// the cap stops the run here, before its first step, rather than at it.
void FixHeatContactConduction::setup(int /*vflag*/)
{
  const bigint next = (update->ntimestep / every_ + 1) * every_; // the first conduction step
  if (next > update->laststep) return; // none in this run (e.g. a `run 0`)
  // The check needs this network's contacts, but the fix's list stays as it was: compute
  // heat/fluxes may read it at this step (a continued run: the last step's list, in the order of
  // the neighbour list before this setup rebuilt it).
  std::vector<int> kept_i, kept_j;
  std::vector<double> kept_g, kept_dy;
  kept_i.swap(contact_i_);
  kept_j.swap(contact_j_);
  kept_g.swap(contact_g_);
  kept_dy.swap(contact_dy_);
  const size_t kept_owned_pairs = owned_pairs_;
  const bigint kept_step = contacts_step_;
  collect_contacts();
  prepare_work_columns();
  stage_counts((next - last_conduction_step_) * update->dt, fastest_grain_rate());
  contact_i_.swap(kept_i);
  contact_j_.swap(kept_j);
  contact_g_.swap(kept_g);
  contact_dy_.swap(kept_dy);
  owned_pairs_ = kept_owned_pairs;
  contacts_step_ = kept_step;
}

// Each field's number of stages from the bound on its fastest mode (heat_conduction_law.h),
// checked against the cap; one stage is explicit Euler in both methods.
std::vector<std::int64_t> FixHeatContactConduction::stage_counts(double interval, double rate)
{
  std::vector<std::int64_t> counts(capacity_.size());
  for (size_t k = 0; k < capacity_.size(); k++) {
    const double stiffness = dryconv::conduction_stiffness(interval, rate / capacity_[k]);
    counts[k] = chebyshev_ ? dryconv::chebyshev_stage_count(stiffness)
                           : dryconv::conduction_substeps(interval, rate / capacity_[k]);
    const std::int64_t cap =
        chebyshev_ ? dryconv::MAX_CHEBYSHEV_STAGES : dryconv::MAX_EULER_SUBSTEPS;
    if (counts[k] <= cap) continue;
    // Every rank has the same rate (fastest_grain_rate reduces it): all stop together.
    const double unit_stiffness = dryconv::conduction_stiffness(interval, rate);
    const double smallest = chebyshev_ ? dryconv::smallest_chebyshev_capacity(unit_stiffness)
                                       : dryconv::smallest_euler_capacity(unit_stiffness);
    char msg[512];
    std::snprintf(msg, sizeof(msg),
                  "field %zu (capacity %g, which is tau with conductivity 1) needs %s%lld %s in "
                  "the update at step %lld, above the cap of %lld; the smallest capacity that "
                  "runs at this step and contact network is %.3g (the count grows as %s)",
                  k + 1, capacity_[k], chebyshev_ ? "about " : "",
                  static_cast<long long>(counts[k]),
                  chebyshev_ ? "Chebyshev stages" : "Euler sub-steps",
                  static_cast<long long>(update->ntimestep), static_cast<long long>(cap),
                  round_up(smallest), chebyshev_ ? "1/sqrt(capacity)" : "1/capacity");
    dryconv::fix_fail(error, this, msg);
  }
  return counts;
}

// The fields' schedules for an update over `interval`; returns the largest number of stages.
std::int64_t FixHeatContactConduction::schedule_fields(double interval, double rate)
{
  const std::vector<std::int64_t> counts = stage_counts(interval, rate);
  schedule_.assign(capacity_.size(), FieldSchedule());
  std::int64_t stages_max = 1;
  for (size_t k = 0; k < capacity_.size(); k++) {
    FieldSchedule &f = schedule_[k];
    f.stages = counts[k];
    if (chebyshev_) {
      f.cheb = dryconv::chebyshev_stages_of(f.stages);
      f.chebyshev = f.stages > 1;
      f.chebyshev_scale = interval / capacity_[k];
    }
    f.euler_step = interval / f.stages / capacity_[k];
    stages_max = std::max(stages_max, f.stages);
  }
  return stages_max;
}

void FixHeatContactConduction::prepare_work_columns()
{
  // Work columns: one per field over owned grains and ghosts (ghosts are filled by forward
  // communication: pack_comm reads these columns).
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int nfields = static_cast<int>(capacity_.size());
  inverse_mass_.resize(nlocal);
  for (int i = 0; i < nlocal; i++) inverse_mass_[i] = 1.0 / atom->rmass[i];
  work_stride_ = nall;
  // not zeroed: the owned part is copied below, and a stage sends the ghosts of the fields it
  // moves before it reads them (conduct())
  work_.resize(static_cast<size_t>(nfields) * nall);
  for (int k = 0; k < nfields; k++) {
    double *w = &work_[static_cast<size_t>(k) * nall];
    for (int i = 0; i < nlocal; i++) w[i] = theta(i, k);
  }
}

double FixHeatContactConduction::fastest_grain_rate()
{
  // max_i sum_j g_ij / m_i (per unit capacity) sets the sub-steps (heat_conduction_law.h)
  const int nlocal = atom->nlocal;
  grain_rate_.assign(nlocal, 0.0);
  double *r = grain_rate_.data();
  for (size_t c = 0; c < contact_i_.size(); c++) {
    r[contact_i_[c]] += contact_g_[c];
    if (c < owned_pairs_) r[contact_j_[c]] += contact_g_[c];
  }
  double local = 0.0;
  for (int i = 0; i < nlocal; i++) local = std::max(local, r[i] * inverse_mass_[i]);
  double rate = 0.0;
  MPI_Allreduce(&local, &rate, 1, MPI_DOUBLE, MPI_MAX, world);
  return rate;
}

// One explicit stage (Euler sub-step or Chebyshev stage `stage`, 1-based) of N fields at once
// (each field's arithmetic is the same as alone, so several fields give the same numbers as
// single-field runs): the contact fluxes g (T_j - T_i), then the stage's update of theta_i with
// sum_j flux / (c m_i).
template <int N>
void FixHeatContactConduction::conduction_substep(const int *fields, std::int64_t stage)
{
  const int nlocal = atom->nlocal;
  double *w[N], *f[N]; // flux_ is zero on entry and left zero
  for (int a = 0; a < N; a++) {
    w[a] = &work_[static_cast<size_t>(fields[a]) * work_stride_];
    f[a] = &flux_[static_cast<size_t>(a) * nlocal];
  }
  // The contacts of a grain i are consecutive (collect_contacts keeps the list's order): its
  // flux is summed in a register and stored once per grain, not once per contact.
  const double gradient = gradient_;
  const int *ci = contact_i_.data(), *cj = contact_j_.data();
  const double *cg = contact_g_.data(), *cdy = contact_dy_.data();
  const size_t npairs = contact_i_.size();
  size_t c = 0;
  while (c < npairs) {
    const int i = ci[c];
    const bool owned_j = c < owned_pairs_;
    const size_t end = owned_j ? owned_pairs_ : npairs;
    double sum[N], wi[N];
    for (int a = 0; a < N; a++) {
      sum[a] = 0.0;
      wi[a] = w[a][i];
    }
    for (; c < end && ci[c] == i; c++) {
      const int j = cj[c];
      for (int a = 0; a < N; a++) {
        const double q = dryconv::contact_heat_flow(cg[c], gradient, cdy[c], wi[a], w[a][j]);
        sum[a] += q;
        if (owned_j) f[a][j] -= q;
      }
    }
    for (int a = 0; a < N; a++) f[a][i] += sum[a];
  }
  const double *inverse_mass = inverse_mass_.data();
  for (int a = 0; a < N; a++) {
    const int k = fields[a];
    const FieldSchedule &field = schedule_[k];
    double *cur = w[a], *flux = f[a];
    if (!field.chebyshev) {
      const double step = field.euler_step;
      for (int i = 0; i < nlocal; i++) {
        cur[i] += step * inverse_mass[i] * flux[i];
        flux[i] = 0.0;
      }
      continue;
    }
    // Y_j from Y_{j-1} (cur) and Y_{j-2} (prev); afterwards cur holds Y_j and prev Y_{j-1}.
    const dryconv::ChebyshevStage coef = dryconv::chebyshev_stage(field.cheb, stage);
    const double keep = coef.keep, previous = coef.previous;
    const double step = coef.flux * field.chebyshev_scale;
    double *prev = &previous_[static_cast<size_t>(k) * nlocal];
    for (int i = 0; i < nlocal; i++) {
      const double y = cur[i];
      cur[i] = keep * y + previous * prev[i] + step * inverse_mass[i] * flux[i];
      prev[i] = y;
      flux[i] = 0.0;
    }
  }
}

void FixHeatContactConduction::conduct(std::int64_t stages_max)
{
  const int nfields = static_cast<int>(capacity_.size());
  const int nlocal = atom->nlocal;
  const int nall = static_cast<int>(work_stride_);

  // Fields by decreasing number of stages: at stage s only the first `active` of them move
  // (the stiff ones), so only they are sent to ghosts and summed over the contacts.
  std::vector<int> order(nfields);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return schedule_[a].stages > schedule_[b].stages; });
  flux_.assign(static_cast<size_t>(std::min(nfields, 4)) * nlocal, 0.0);
  // Y_{j-2}; at stage 1 it is not read (previous = 0), only written
  previous_.resize(static_cast<size_t>(nfields) * nlocal);
  for (std::int64_t s = 0; s < stages_max; s++) {
    int active = 0;
    while (active < nfields && schedule_[order[active]].stages > s) active++;
    comm_fields_.assign(order.begin(), order.begin() + active);
    comm->forward_comm_fix(this); // ghosts carry the owners' theta of the previous stage
    // the active fields in groups of 4, 2, 1: one pass over the contacts per group
    int a = 0;
    for (; a + 4 <= active; a += 4) conduction_substep<4>(&order[a], s + 1);
    for (; a + 2 <= active; a += 2) conduction_substep<2>(&order[a], s + 1);
    for (; a < active; a++) conduction_substep<1>(&order[a], s + 1);
  }
  // Chebyshev fields: theta_new = (Y_0 + T_s(w0) Y_s) / (1 + T_s(w0)), Y_0 the stored theta
  for (int k = 0; k < nfields; k++) {
    const FieldSchedule &field = schedule_[k];
    if (!field.chebyshev) continue;
    double *w = &work_[static_cast<size_t>(k) * nall];
    const double ts = field.cheb.ts, norm = 1.0 / (1.0 + field.cheb.ts);
    for (int i = 0; i < nlocal; i++) w[i] = (theta(i, k) + ts * w[i]) * norm;
  }

  // A grain that barely conducts keeps theta = -G (its displacement along y, unwrapped),
  // which self-diffusion takes beyond G H in a long run (docs/reliability.md); only a blown-up
  // run gets to THETA_SPANS cell heights.
  const double bound =
      gradient_ != 0.0 ? THETA_SPANS * std::fabs(gradient_) * domain->yprd : HUGE_VAL;
  for (int k = 0; k < nfields; k++) {
    const double *w = &work_[static_cast<size_t>(k) * nall];
    for (int i = 0; i < nlocal; i++) {
      theta_at(i, k) = w[i];
      if (std::isfinite(w[i]) && std::fabs(w[i]) <= bound) continue;
      char msg[320];
      std::snprintf(msg, sizeof(msg),
                    "fix %s: the temperature fluctuation theta = T - G y of grain %d (field "
                    "%d, capacity %g) became %g at step %ld, beyond %g = %g G H that no "
                    "mixing reaches: the run blew up; check the time step and the grains' "
                    "positions",
                    id, atom->tag[i], k + 1, capacity_[k], w[i],
                    static_cast<long>(update->ntimestep), bound, THETA_SPANS);
      error->one(FLERR, msg);
    }
  }
}

double FixHeatContactConduction::compute_vector(int index)
{
  const int nfields = static_cast<int>(capacity_.size());
  const int after_fields = nfields * heat_layout::PER_FIELD_COUNT;
  if (index == after_fields + heat_layout::SUBSTEPS) return substeps_used_;
  if (index == after_fields + heat_layout::ADVECTED) {
    double total = 0.0;
    MPI_Allreduce(&advected_per_capacity_, &total, 1, MPI_DOUBLE, MPI_SUM, world);
    return total;
  }
  const double *rmass = atom->rmass;
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) local += rmass[i] * capacity_[index] * theta(i, index);
  double total = 0.0;
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, world);
  return total;
}

// Restart state: the step of the last conduction update, so that a restarted run conducts
// over the same intervals as an uninterrupted one.
void FixHeatContactConduction::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double state[1] = {static_cast<double>(last_conduction_step_)};
  int size = sizeof(state);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(state, sizeof(state), 1, fp);
}

void FixHeatContactConduction::restart(char *buf)
{
  last_conduction_step_ = static_cast<bigint>(reinterpret_cast<double *>(buf)[0]);
}

// Forward communication, during conduct(), of the work columns of the fields in comm_fields_
// (the ones a sub-step moves).
int FixHeatContactConduction::pack_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                        int * /*pbc*/)
{
  const int nsend = static_cast<int>(comm_fields_.size());
  for (int f = 0; f < nsend; f++) {
    const double *column = &work_[static_cast<size_t>(comm_fields_[f]) * work_stride_];
    for (int a = 0; a < n; a++) buf[a * nsend + f] = column[list[a]];
  }
  return nsend; // this Comm wants the values per grain
}

void FixHeatContactConduction::unpack_comm(int n, int first, double *buf)
{
  const int nsend = static_cast<int>(comm_fields_.size());
  for (int f = 0; f < nsend; f++) {
    double *column = &work_[static_cast<size_t>(comm_fields_[f]) * work_stride_ + first];
    for (int a = 0; a < n; a++) column[a] = buf[a * nsend + f];
  }
}

void FixHeatContactConduction::refresh_ghosts()
{
  theta_->do_forward_comm();
}
