#include "fix_stress_servo.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "mpi.h"
#include "pair_gran.h"
#include "update.h"

#include "contact_loop.h"
#include "granular_pair_access.h"
#include "hertz_contact.h"
#include "input_parsing.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;
using namespace dryconv::layout::stress_servo;
using dryconv::parse_int;
using dryconv::parse_real;

namespace {
// LAMMPS stores box tilt and pressure tensors in Voigt order xx yy zz xy xz yz.
const int VOIGT_YY = 1;
const int VOIGT_XY = 3;
const int Y = 1;
// Largest factor by which H may change during a sheared run before the run is stopped.
const double MAX_HEIGHT_CHANGE = 1.5;
} // namespace

FixStressServo::FixStressServo(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), sigma_target_(0.0), areal_mass_(0.0), shear_rate_(0.0), damp_rate_(0.0),
      servo_every_(1), cell_{0.0, 0.0}, sigma_yy_(0.0), sigma_yy_kinetic_(0.0), shear_stress_(0.0),
      kinetic_energy_(0.0), tilt_increment_(0.0), strain_(0.0), setup_height_(0.0),
      move_pending_(0), contact_damping_(false), pair_(nullptr), viscosity_(0.0),
      damping_stress_(0.0), virial_id_(nullptr), virial_(nullptr)
{
  if (igroup != 0)
    dryconv::fix_fail(error, this, "the group must be 'all' (the servo moves the cell)");

  bool have_target = false, have_mass = false;
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  while (cur.more()) {
    const std::string key = cur.keyword();
    if (key == "target") {
      sigma_target_ = parse_real(cur, "target", 0.0, false);
      have_target = true;
    } else if (key == "mass") {
      areal_mass_ = parse_real(cur, "mass", 0.0, false);
      have_mass = true;
    } else if (key == "shear_rate") {
      shear_rate_ = parse_real(cur, "shear_rate", -HUGE_VAL, true);
    } else if (key == "damp") {
      damp_rate_ = parse_real(cur, "damp", 0.0, true);
    } else if (key == "every") {
      servo_every_ = parse_int(cur, "every", 1);
    } else if (key == "dilation_damping") {
      const std::string value = cur.value("dilation_damping");
      if (value != "contacts" && value != "none")
        dryconv::fix_fail(
            error, this,
            ("'dilation_damping' must be 'contacts' or 'none', got '" + value + "'").c_str());
      contact_damping_ = value == "contacts";
    } else {
      cur.fail_unknown("'target', 'mass', 'shear_rate', 'damp', 'every' or 'dilation_damping'");
    }
  }
  if (!have_target) dryconv::fix_fail(error, this, "missing 'target' (normal stress, > 0)");
  if (!have_mass) dryconv::fix_fail(error, this, "missing 'mass' (per unit area, > 0)");

  vector_flag = 1;
  size_vector = OUT_COUNT;
  global_freq = 1;
  extvector = 0;
  box_change_size = 1;
  restart_global = 1;
  time_depend = 1;
  nevery = 1;

  // The contact (virial) stress comes from a pressure compute of our own that we schedule on
  // servo steps; its temperature argument is required by the syntax but unused with 'virial'.
  const std::string vid = std::string(id) + "_virial";
  virial_id_ = new char[vid.size() + 1];
  std::strcpy(virial_id_, vid.c_str());
  char group_all[] = "all", style[] = "pressure", temp[] = "thermo_temp", keyword[] = "virial";
  char *cargs[] = {virial_id_, group_all, style, temp, keyword};
  modify->add_compute(5, cargs);
}

FixStressServo::~FixStressServo()
{
  if (modify->find_compute(virial_id_) >= 0) modify->delete_compute(virial_id_);
  delete[] virial_id_;
}

int FixStressServo::setmask()
{
  return FixConst::POST_INTEGRATE | FixConst::END_OF_STEP;
}

void FixStressServo::init()
{
  if (!domain->yperiodic)
    dryconv::fix_fail(error, this, "the box must be periodic in y (the servo moves the y faces)");
  if (!atom->rmass_flag)
    dryconv::fix_fail(error, this, "needs per-atom masses (atom_style sphere/granular)");
  const int icompute = modify->find_compute(virial_id_);
  if (icompute < 0) dryconv::fix_fail(error, this, "its virial compute was deleted");
  virial_ = modify->compute[icompute];
  if (shear_rate_ != 0.0 && !domain->triclinic)
    dryconv::fix_fail(error, this, "shear_rate needs a triclinic box (change_box all triclinic)");
  // Tilt integration restarts with each run, as fix deform's tilt_start does.
  tilt_increment_ = 0.0;
  if (contact_damping_) read_contact_constants();
}

// The pair's damping constants per pair of atom types, as its Hertz law computes them
// (hertz_contact.h; the same tables as fix energy/budget).
void FixStressServo::read_contact_constants()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_)
    dryconv::fix_fail(error, this,
                      "dilation_damping contacts needs a granular pair style (pair_style gran)");
  if (!atom->radius_flag)
    dryconv::fix_fail(error, this, "dilation_damping contacts needs per-atom radii");
  const int ntypes = atom->ntypes;
  const std::vector<dryconv::PairMaterial> materials =
      dryconv::pair_materials(modify, style, ntypes, true);
  damping_.assign(materials.size(), PairDamping());
  for (size_t k = 0; k < materials.size(); k++) {
    const dryconv::PairMaterial &m = materials[k];
    damping_[k].ystar =
        dryconv::effective_youngs_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    damping_[k].mindlin_gstar =
        dryconv::mindlin_effective_shear_modulus(m.youngs_a, m.poisson_a, m.youngs_b, m.poisson_b);
    damping_[k].beta = dryconv::damping_beta(m.restitution);
  }
}

// eta = (1/V) sum_c r_y^2 [gamma_n n_y^2 + gamma_t (1 - n_y^2)] over the touching contacts
// (servo_law.h), with the pair's gamma_n, gamma_t at each contact's overlap. newton off: a
// pair with a ghost is listed by the owners of both grains, a half each.
double FixStressServo::dilation_viscosity()
{
  double **x = atom->x;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const int *type = atom->type;
  const int nlocal = atom->nlocal, ntypes = atom->ntypes;
  int **touched = pair_->listgranhistory ? pair_->listgranhistory->firstneigh : nullptr;
  double local = 0.0;
  dryconv::for_each_overlap(
      pair_->list, x, radius,
      [&](int i, int j, double rsq, double radsum) {
        const PairDamping &k = damping_[(type[i] - 1) * ntypes + (type[j] - 1)];
        const double r = std::sqrt(rsq);
        const double reff = dryconv::effective_radius(radius[i], radius[j]);
        const double meff = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
        const dryconv::HertzContact h =
            dryconv::hertz_contact(k.ystar, k.mindlin_gstar, k.beta, reff, meff, radsum - r);
        const double branch_y = x[i][Y] - x[j][Y];
        const double term =
            dryconv::dilation_viscosity_term(h.gamma_n, h.gamma_t, branch_y, branch_y / r);
        local += j < nlocal ? term : 0.5 * term;
      },
      touched);
  double total = 0.0;
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, world);
  return total / (domain->xprd * domain->yprd * domain->zprd);
}

void FixStressServo::setup(int /*vflag*/)
{
  cell_.height = domain->boxhi[Y] - domain->boxlo[Y];
  setup_height_ = cell_.height;
  // Modify::init() schedules every compute on the setup step, so the setup forces normally
  // carry the virial: the outputs are then valid from the first row on.
  if (update->vflag_global == update->ntimestep) measure_stress();
  virial_->addstep((update->ntimestep / servo_every_ + 1) * servo_every_);
}

void FixStressServo::measure_stress()
{
  virial_->compute_vector();
  const double *virial_pressure = virial_->vector;

  // Mean flow of the sheared, dilating cell about its centre: u_x = G (y - y_c),
  // u_y = Hdot (y - y_c) / H. Moments of w = v - u, with the uniform drift removed afterwards.
  const double y_centre = 0.5 * (domain->boxlo[Y] + domain->boxhi[Y]);
  const double dilation_rate = cell_.rate / cell_.height;
  double local[dryconv::MOMENT_COUNT] = {0.0};
  double **x = atom->x, **v = atom->v;
  const double *rmass = atom->rmass;
  for (int i = 0; i < atom->nlocal; i++) {
    const double dy = x[i][Y] - y_centre;
    dryconv::add_velocity_moments(local, rmass[i], v[i][0] - shear_rate_ * dy,
                                  v[i][1] - dilation_rate * dy, v[i][2]);
  }
  double global[dryconv::MOMENT_COUNT];
  MPI_Allreduce(local, global, dryconv::MOMENT_COUNT, MPI_DOUBLE, MPI_SUM, world);

  const double volume = domain->xprd * domain->yprd * domain->zprd;
  const dryconv::FluctuationStress kinetic = dryconv::fluctuation_stress(global, volume);
  sigma_yy_kinetic_ = kinetic.yy;
  sigma_yy_ = virial_pressure[VOIGT_YY] + kinetic.yy;
  // Pressure tensor P = -stress: a shear flow with dv_x/dy > 0 is resisted by P_xy < 0.
  shear_stress_ = -(virial_pressure[VOIGT_XY] + kinetic.xy);
  kinetic_energy_ = kinetic.kinetic;
}

void FixStressServo::rescale_height(double new_height)
{
  // Affine in y about the centre: lamda coordinates are unchanged, so with any tilt the x and z
  // coordinates stay as they are.
  const double y_centre = 0.5 * (domain->boxlo[Y] + domain->boxhi[Y]);
  const double scale = new_height / (domain->boxhi[Y] - domain->boxlo[Y]);
  double **x = atom->x;
  for (int i = 0; i < atom->nlocal; i++) x[i][Y] = y_centre + (x[i][Y] - y_centre) * scale;
  domain->boxlo[Y] = y_centre - 0.5 * new_height;
  domain->boxhi[Y] = y_centre + 0.5 * new_height;
  domain->set_global_box();
  domain->set_local_box();
}

void FixStressServo::end_of_step()
{
  const double dt = update->dt;
  tilt_increment_ += shear_rate_ * cell_.height * dt;
  strain_ += shear_rate_ * dt;
  if (update->ntimestep % servo_every_ != 0) return;

  // A servo step: the stress of the forces just computed kicks the height rate (semi-implicit
  // Euler with step every*dt). The height itself moves at the start of the next step, in
  // post_integrate(), before ghosts are refreshed: outputs at this step (coordination, VTK)
  // thus still see owned and ghost grains in one consistent box.
  if (update->vflag_global != update->ntimestep)
    dryconv::fix_fail(error, this,
                      "the virial was not computed on a servo step; "
                      "another fix may have reset the compute schedule");
  measure_stress();
  // the contacts' damping of the dilation, implicit in Hdot like the damp rate
  viscosity_ = contact_damping_ ? dilation_viscosity() : 0.0;
  const double contact_damp_rate = viscosity_ / (areal_mass_ * cell_.height);
  cell_ = dryconv::servo_kick(cell_, sigma_yy_, sigma_target_, areal_mass_,
                              damp_rate_ + contact_damp_rate, servo_every_ * dt);
  damping_stress_ = viscosity_ * cell_.rate / cell_.height;
  const double next_height = dryconv::servo_drift(cell_, servo_every_ * dt).height;
  // While shearing, a dense cell breathes by a fraction of a percent: a height 1.5 times off
  // its value at the start of the run means an exploding or collapsing packing.
  const bool runaway = shear_rate_ != 0.0 && (next_height > MAX_HEIGHT_CHANGE * setup_height_ ||
                                              next_height * MAX_HEIGHT_CHANGE < setup_height_);
  if (runaway || !std::isfinite(sigma_yy_)) {
    char msg[320];
    std::snprintf(msg, sizeof(msg),
                  "the cell height went from %g at the start of the run to %g at step %ld "
                  "(sigma_yy = %g, target %g): the packing is exploding or collapsing; use a "
                  "smaller time step (larger steps per contact), a smaller I or a larger 'mass'",
                  setup_height_, next_height, static_cast<long>(update->ntimestep), sigma_yy_,
                  sigma_target_);
    dryconv::fix_fail(error, this, msg);
  }
  if (!(next_height > 0.0) || !std::isfinite(next_height)) {
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "cell height would become %g at step %ld (sigma_yy = %g, target %g): the "
                  "servo diverged; use a larger 'mass' or a smaller time step",
                  next_height, static_cast<long>(update->ntimestep), sigma_yy_, sigma_target_);
    dryconv::fix_fail(error, this, msg);
  }
  move_pending_ = 1;
  virial_->addstep(update->ntimestep + servo_every_);
}

void FixStressServo::post_integrate()
{
  if (!move_pending_) return;
  move_pending_ = 0;
  cell_ = dryconv::servo_drift(cell_, servo_every_ * update->dt);
  rescale_height(cell_.height);
  // The box's h_rate in y stays 0: a ghost across y, and a grain wrapping through y (fix
  // deform's `remap v`), keep the v_y of the grain it images. No grain moves with dH/dt through
  // v (the rescale moves them), so an image velocity dH/dt was a relative velocity of the
  // contacts across y alone, whose dashpots then damped the breathing; dilation_damping does
  // that now, on the servo, for every contact (servo_law.h).
}

double FixStressServo::compute_vector(int index)
{
  switch (index) {
  case OUT_HEIGHT:
    return domain->boxhi[Y] - domain->boxlo[Y];
  case OUT_HEIGHT_RATE:
    return cell_.rate;
  case OUT_SIGMA_YY:
    return sigma_yy_;
  case OUT_SIGMA_YY_KINETIC:
    return sigma_yy_kinetic_;
  case OUT_SHEAR_STRESS:
    return shear_stress_;
  case OUT_KINETIC_ENERGY:
    return kinetic_energy_;
  case OUT_TILT_INCREMENT:
    return tilt_increment_;
  case OUT_TILT_RATE:
    return shear_rate_ * (domain->boxhi[Y] - domain->boxlo[Y]);
  case OUT_STRAIN:
    return strain_;
  case OUT_DILATION_VISCOSITY:
    return viscosity_;
  case OUT_DAMPING_STRESS:
    return damping_stress_;
  default:
    return 0.0;
  }
}

// Restart state: the cell's rate of change, the accumulated strain and whether a move of the
// height is due at the next step (H is the box itself).
void FixStressServo::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double state[3] = {cell_.rate, strain_, static_cast<double>(move_pending_)};
  int size = sizeof(state);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(state, sizeof(state), 1, fp);
}

void FixStressServo::restart(char *buf)
{
  const double *state = reinterpret_cast<double *>(buf);
  cell_.rate = state[0];
  strain_ = state[1];
  move_pending_ = static_cast<int>(state[2]);
}
