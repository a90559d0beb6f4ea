#include "fix_displacement_y.h"

#include "atom.h"
#include "domain.h"
#include "memory.h"
#include "mpi.h"
#include "update.h"

#include "displacement_law.h"
#include "input_parsing.h"
#include "output_layouts.h"

using namespace LAMMPS_NS;
using namespace dryconv::layout::displacement_y;

namespace {
const int Y = 1;
const int RESTART_VALUES = 2; // a grain's restart record: its length, then dy
} // namespace

FixDisplacementY::FixDisplacementY(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), dy_(nullptr)
{
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  if (cur.more()) {
    cur.keyword();
    cur.fail_unknown("nothing after the style (fix ID group displacement/y)");
  }
  vector_flag = 1;
  size_vector = OUT_COUNT;
  global_freq = 1;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 0;
  peratom_freq = 1;
  restart_peratom = 1;
  create_attribute = 1; // grains created later start at dy = 0 (set_arrays)

  // Per-atom storage managed through Atom's callbacks (grow, and restart), as LAMMPS's fix
  // store does: dy travels with a grain in exchanges and sorts and sits in restart files.
  // Add_fix calls unpack_restart after this constructor when a restart holds this fix's data.
  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  for (int i = 0; i < atom->nlocal; i++) dy_[i] = 0.0;
}

FixDisplacementY::~FixDisplacementY()
{
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(dy_);
}

int FixDisplacementY::setmask()
{
  // As fix heat/contact_conduction's advection: right after the drift, with the half-step v_y
  // that moved the grain, before Domain::pbc shifts the v_y of a grain wrapping through y.
  return FixConst::POST_INTEGRATE;
}

void FixDisplacementY::init()
{
  if (!atom->rmass_flag)
    dryconv::fix_fail(error, this,
                      "needs per-atom masses for its mass-weighted moments (atom_style "
                      "granular or sphere)");
}

void FixDisplacementY::post_integrate()
{
  const double dt = update->dt;
  double **v = atom->v;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) dy_[i] += dryconv::displacement_step(dt, v[i][Y]);
}

double FixDisplacementY::compute_vector(int index)
{
  double local[dryconv::DISPLACEMENT_SUMS] = {0.0};
  double **v = atom->v;
  const double *rmass = atom->rmass;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) dryconv::add_displacement_sums(local, rmass[i], dy_[i], v[i][Y]);
  double sums[dryconv::DISPLACEMENT_SUMS];
  MPI_Allreduce(local, sums, dryconv::DISPLACEMENT_SUMS, MPI_DOUBLE, MPI_SUM, world);

  const dryconv::DisplacementStatistics s = dryconv::displacement_statistics(sums);
  const double volume = domain->xprd * domain->yprd * domain->zprd;
  double out[OUT_COUNT];
  out[OUT_MEAN] = s.mean;
  out[OUT_MEAN_SQUARE] = s.mean_square;
  out[OUT_VARIANCE] = s.variance;
  out[OUT_MEAN_SQUARE_NUMBER] = s.mean_square_number;
  out[OUT_COVARIANCE_VY] = s.covariance_vy;
  out[OUT_EQ3_PER_TAU] =
      dryconv::eq3_flux_per_tau(sums[dryconv::SUM_MASS] / volume, s.covariance_vy);
  return out[index];
}

void FixDisplacementY::grow_arrays(int nmax)
{
  memory->grow(dy_, nmax, "displacement/y:dy");
  vector_atom = dy_;
}

void FixDisplacementY::copy_arrays(int i, int j, int /*delflag*/)
{
  dy_[j] = dy_[i];
}

void FixDisplacementY::set_arrays(int i)
{
  dy_[i] = 0.0;
}

int FixDisplacementY::pack_exchange(int i, double *buf)
{
  buf[0] = dy_[i];
  return 1;
}

int FixDisplacementY::unpack_exchange(int nlocal, double *buf)
{
  dy_[nlocal] = buf[0];
  return 1;
}

int FixDisplacementY::pack_restart(int i, double *buf)
{
  buf[0] = RESTART_VALUES;
  buf[1] = dy_[i];
  return RESTART_VALUES;
}

void FixDisplacementY::unpack_restart(int nlocal, int nth)
{
  // skip the records of the fixes stored before this one: each starts with its length
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  dy_[nlocal] = extra[nlocal][m + 1];
}

int FixDisplacementY::size_restart(int /*nlocal*/)
{
  return RESTART_VALUES;
}

int FixDisplacementY::maxsize_restart()
{
  return RESTART_VALUES;
}

double FixDisplacementY::memory_usage()
{
  return static_cast<double>(atom->nmax) * sizeof(double);
}
