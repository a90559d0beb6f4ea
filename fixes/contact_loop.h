// One loop over the contacts of the granular pair style's neighbour list, for our fixes and
// computes that act on contacts after the pair has computed its forces.
#ifndef DRYCONV_CONTACT_LOOP_H
#define DRYCONV_CONTACT_LOOP_H

#include "lmptype.h"
#include "neigh_list.h"

namespace dryconv {

// Calls visit(i, j, rsq, radsum) for every listed pair whose spheres overlap now
// (|x_i - x_j| < R_i + R_j). With newton off a pair with a ghost j is listed by the owners of
// both grains: visit must act on i, and on j only when j < nlocal.
// touched (optional): the pair's per-neighbour flags (listgranhistory->firstneigh), set for
// every pair it has found touching since the list was built, so the others are skipped
// without reading their positions (valid after the pair's compute of this step).
template <typename Visit>
void for_each_overlap(const LAMMPS_NS::NeighList *list, double **x, const double *radius,
                      Visit visit, int **touched = nullptr)
{
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int *touch = touched ? touched[i] : nullptr;
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      if (touch && !touch[jj]) continue;
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = radius[i] + radius[j];
      if (rsq < radsum * radsum) visit(i, j, rsq, radsum);
    }
  }
}

} // namespace dryconv

#endif
