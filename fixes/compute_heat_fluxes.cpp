#include "compute_heat_fluxes.h"

#include <cmath>

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "mpi.h"
#include "update.h"

#include "fix_heat_contact_conduction.h"
#include "heat_conduction_law.h"
#include "heat_flux_law.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;

namespace {
const int Y = 1;
using namespace dryconv::layout::heat_fluxes;
// Per-field sums, then the field-independent ones, reduced over ranks in one call.
enum FieldSum { CONDUCTION, CONVECTION, M_THETA, M_THETA_VY, THETA, THETA_SQ, FIELD_SUMS };
enum GrainSum { MASS, M_VY, VY, VY_SQ, COUNT, GRAIN_SUMS };
} // namespace

ComputeHeatFluxes::ComputeHeatFluxes(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg), heat_(nullptr)
{
  if (iarg + 1 != narg)
    error->all(FLERR, "compute heat/fluxes: expecting exactly one argument, the ID of a fix "
                      "heat/contact_conduction");
  heat_id_ = arg[iarg++];
  if (igroup != 0) error->all(FLERR, "compute heat/fluxes: the group must be 'all'");
  auto *fix = dynamic_cast<FixHeatContactConduction *>(modify->find_fix_id(heat_id_.c_str()));
  if (!fix)
    error->all(FLERR, ("compute heat/fluxes: '" + heat_id_ +
                       "' is not the ID of a fix heat/contact_conduction defined before it")
                          .c_str());
  vector_flag = 1;
  size_vector = PER_FIELD_COUNT * fix->field_count() + FIELDS_THEN_COUNT;
  extvector = 0;
  vector = new double[size_vector];
}

ComputeHeatFluxes::~ComputeHeatFluxes()
{
  delete[] vector;
}

void ComputeHeatFluxes::init()
{
  heat_ = dynamic_cast<FixHeatContactConduction *>(modify->find_fix_id(heat_id_.c_str()));
  if (!heat_)
    error->all(FLERR, ("compute heat/fluxes: fix " + heat_id_ + " no longer exists").c_str());
}

void ComputeHeatFluxes::compute_vector()
{
  invoked_vector = update->ntimestep;
  const int nfields = heat_->field_count();
  const int nlocal = atom->nlocal;
  const double gradient = heat_->gradient();
  std::vector<double> local(FIELD_SUMS * nfields + GRAIN_SUMS, 0.0), sums(local.size());
  double *grain = &local[FIELD_SUMS * nfields];

  heat_->ensure_current_contacts(); // with `every N` the fix may not have collected this step
  heat_->refresh_ghosts();
  for (size_t c = 0; c < heat_->contact_count(); c++) {
    const int i = heat_->contact_i(c), j = heat_->contact_j(c);
    // newton off: a contact with a ghost is listed by both owners, a half each
    const double share = j < nlocal ? 1.0 : 0.5;
    const double dy = heat_->contact_dy(c);
    for (int k = 0; k < nfields; k++) {
      // the jump the conduction sees (heat_conduction_law.h), so that both agree to the bit
      const double jump = dryconv::contact_temperature_difference(gradient, dy, heat_->theta(i, k),
                                                                  heat_->theta(j, k));
      local[FIELD_SUMS * k + CONDUCTION] +=
          share * dryconv::conduction_flux_term(heat_->contact_conductance(c), jump, dy);
    }
  }

  double **x = atom->x, **v = atom->v;
  const double *rmass = atom->rmass;
  const double y_centre = 0.5 * (domain->boxlo[Y] + domain->boxhi[Y]);
  for (int i = 0; i < nlocal; i++) {
    const double vy = v[i][Y];
    grain[MASS] += rmass[i];
    grain[M_VY] += rmass[i] * vy;
    grain[VY] += vy;
    grain[VY_SQ] += vy * vy;
    grain[COUNT] += 1.0;
    for (int k = 0; k < nfields; k++) {
      const double theta = heat_->theta(i, k);
      double *f = &local[FIELD_SUMS * k];
      f[CONVECTION] += dryconv::convection_flux_term(rmass[i], heat_->capacity(k),
                                                     gradient * (x[i][Y] - y_centre) + theta, vy);
      f[M_THETA] += rmass[i] * theta;
      f[M_THETA_VY] += rmass[i] * theta * vy;
      f[THETA] += theta;
      f[THETA_SQ] += theta * theta;
    }
  }
  MPI_Allreduce(local.data(), sums.data(), static_cast<int>(local.size()), MPI_DOUBLE, MPI_SUM,
                world);

  const double volume = domain->xprd * domain->yprd * domain->zprd;
  const double k_s = heat_->conductivity();
  const double *g = &sums[FIELD_SUMS * nfields];
  const double n = g[COUNT];
  for (int k = 0; k < nfields; k++) {
    const double *f = &sums[FIELD_SUMS * k];
    const double covariance = f[M_THETA_VY] - f[M_THETA] * g[M_VY] / g[MASS];
    double *out = &vector[PER_FIELD_COUNT * k];
    out[Q_COND] = dryconv::in_solid_units(f[CONDUCTION] / volume, k_s, gradient);
    out[Q_CONV] = dryconv::in_solid_units(f[CONVECTION] / volume, k_s, gradient);
    out[Q_CONV_EQ3] =
        dryconv::in_solid_units(heat_->capacity(k) * covariance / volume, k_s, gradient);
    out[STD_THETA] = std::sqrt(std::fmax(f[THETA_SQ] / n - (f[THETA] / n) * (f[THETA] / n), 0.0));
  }
  vector[PER_FIELD_COUNT * nfields + STD_VY] =
      std::sqrt(std::fmax(g[VY_SQ] / n - (g[VY] / n) * (g[VY] / n), 0.0));
}
