// compute ID all coordination [max_overlap B]
//
// Mean number of contacts per grain, 2 C / N, with C the pairs that overlap now (|x_i - x_j| <
// R_i + R_j), counted once whatever the decomposition, from the pair style's own list.
// LIGGGHTS's contact/atom builds an occasional neighbour list at every evaluation (and warns
// that atoms may have moved too far); contact/atom/gran also counts pairs that touched at any
// time since the last list build (6.08 against 6.05 contacts per grain in one state here).
// With max_overlap B, a pair overlapping by more than B d_ij (d_ij = 4 R*, the diameter of the
// paper's F_n = E a^3 / d_ij) stops the run with a message naming the grains and the step.
#ifndef DRYCONV_COMPUTE_COORDINATION_H
#define DRYCONV_COMPUTE_COORDINATION_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputeCoordination : public Compute {
 public:
  ComputeCoordination(class LAMMPS *lmp, int &iarg, int narg, char **arg);
  void init() override;
  double compute_scalar() override;

 private:
  class PairGran *pair_;
  double max_overlap_; // 0: no check
};

} // namespace LAMMPS_NS

#endif
