#include "compute_coordination.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "atom.h"
#include "error.h"
#include "force.h"
#include "mpi.h"
#include "pair_gran.h"
#include "update.h"

#include "contact_loop.h"

using namespace LAMMPS_NS;

ComputeCoordination::ComputeCoordination(LAMMPS *lmp, int &iarg, int narg, char **arg)
    : Compute(lmp, iarg, narg, arg), pair_(nullptr), max_overlap_(0.0)
{
  if (iarg + 2 == narg && std::string(arg[iarg]) == "max_overlap") {
    char *end = nullptr;
    max_overlap_ = std::strtod(arg[iarg + 1], &end);
    if (*end != '\0' || !(max_overlap_ > 0.0))
      error->all(FLERR, (std::string("compute coordination: 'max_overlap' must be a number > "
                                     "0, got '") +
                         arg[iarg + 1] + "'")
                            .c_str());
    iarg += 2;
  }
  if (iarg < narg)
    error->all(FLERR, (std::string("compute coordination: unexpected argument '") + arg[iarg] +
                       "', expecting only 'max_overlap B'")
                          .c_str());
  if (igroup != 0) error->all(FLERR, "compute coordination: the group must be 'all'");
  scalar_flag = 1;
  extscalar = 0;
}

void ComputeCoordination::init()
{
  pair_ = static_cast<PairGran *>(force->pair_match("gran", 0));
  if (!pair_)
    error->all(FLERR, "compute coordination: needs a granular pair style (pair_style gran ...)");
}

double ComputeCoordination::compute_scalar()
{
  invoked_scalar = update->ntimestep;
  const int nlocal = atom->nlocal;
  double local = 0.0;
  // newton off: a pair with a ghost is listed by the owners of both grains, a half each.
  double worst = 0.0;
  int worst_i = -1, worst_j = -1;
  dryconv::for_each_overlap(pair_->list, atom->x, atom->radius,
                            [&](int i, int j, double rsq, double radsum) {
                              local += j < nlocal ? 1.0 : 0.5;
                              // overlap over d_ij = 4 R*, the diameter of F_n = E a^3 / d_ij
                              const double d_ij = 4.0 * atom->radius[i] * atom->radius[j] / radsum;
                              const double ratio = (radsum - std::sqrt(rsq)) / d_ij;
                              if (ratio > worst) worst = ratio, worst_i = i, worst_j = j;
                            });
  if (max_overlap_ > 0.0 && worst > max_overlap_) {
    char msg[320];
    std::snprintf(msg, sizeof(msg),
                  "compute coordination: grains %d and %d overlap by %.3g of their diameter d_ij "
                  "at step %ld, beyond max_overlap %g: the grains are too soft for this stress "
                  "(a smaller KAPPA), the time step too large, or the packing exploded",
                  atom->tag[worst_i], atom->tag[worst_j], worst,
                  static_cast<long>(update->ntimestep), max_overlap_);
    error->one(FLERR, msg);
  }
  double contacts;
  MPI_Allreduce(&local, &contacts, 1, MPI_DOUBLE, MPI_SUM, world);
  scalar = atom->natoms > 0 ? 2.0 * contacts / static_cast<double>(atom->natoms) : 0.0;
  return scalar;
}
