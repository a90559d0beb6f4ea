// fix ID all triclinic/sort
//
// LIGGGHTS's spatial sort of the owned atoms in memory (`atom_modify sort N binsize`: every
// 1000 steps, bins of half the neighbour cutoff by default) put right for a triclinic box.
//
// Verlet calls Atom::sort between Comm::exchange and Comm::borders, where a triclinic box's
// coordinates are in lamda units (0 ... 1), while Atom::setup_sort_bins sizes and places the
// bins in box units (the bounding box of the sub-domain, in d). So every grain falls in the
// first bin or two of each direction: the "sort" only splits the grains into at most 8 groups
// and keeps their order within each. (LAMMPS later converted to box units inside Atom::sort.)
// The order in memory then follows the grains' history, not their places, and the contact
// loops reach scattered memory (BENCHMARKS.md, "Cell size").
//
// After each reneighbouring at which LIGGGHTS sorted, this fix sorts again in pre_neighbor,
// where the coordinates are in box units, with LIGGGHTS's own Atom::sort (its bins, N and
// binsize), and then rebuilds the ghost atoms from the new order (Comm::borders), before the
// neighbour lists are built. Per-atom data of fixes moves with the grains through their
// copy_arrays (contact history, heat fields, displacements). Orthogonal boxes are left alone:
// LIGGGHTS sorts them right. It changes where grains sit in memory, so the order of the force
// sums and with it the round-off, nothing else (docs/numerics.md).
//
// It must come before any other fix that acts in pre_neighbor (checked in init()), so that
// those see the final order.
#ifndef DRYCONV_FIX_TRICLINIC_SORT_H
#define DRYCONV_FIX_TRICLINIC_SORT_H

#include "fix.h"

#include "lmptype.h"

namespace LAMMPS_NS {

class FixTriclinicSort : public Fix {
 public:
  FixTriclinicSort(class LAMMPS *lmp, int narg, char **arg);
  int setmask() override;
  void init() override;
  void setup(int vflag) override;
  void pre_neighbor() override;

 private:
  void sort_in_box_units();

  bigint next_sort_seen_; // Atom::nextsort when last looked at: a change means LIGGGHTS sorted
};

} // namespace LAMMPS_NS

#endif
