// What our contact fixes (contact/torques, energy/budget) take from the granular pair style:
// their extra slots in its contact history, and the material tables it reads (one lookup for
// every fix).
#ifndef DRYCONV_GRANULAR_PAIR_ACCESS_H
#define DRYCONV_GRANULAR_PAIR_ACCESS_H

#include <vector>

#include "fix.h"
#include "fix_contact_history.h"
#include "fix_property_global.h"
#include "modify.h"
#include "pair_gran.h"

#include "input_parsing.h"

namespace dryconv {

// Index of the fix's first slot in each contact's history. LIGGGHTS sizes the history at the
// first run, so a fix defined later has no slots: that stops the run, saying so.
inline int extra_history_offset(LAMMPS_NS::Fix *fix, LAMMPS_NS::PairGran *pair,
                                LAMMPS_NS::Error *error)
{
  const int offset = pair->fix_extra_dnum_index(fix);
  LAMMPS_NS::FixContactHistory *history = pair->get_fix_history();
  if (offset < 0 || !history || history->get_dnum() != pair->dnum())
    fix_fail(error, fix,
             "must be defined before the first run, so that the contact history "
             "holds its slots");
  return offset;
}

// A material table of the pair style (fix property/global NAME): per atom type, or per pair
// of types when per_pair (LIGGGHTS stops the run, naming it and `caller`, when it is missing).
inline LAMMPS_NS::FixPropertyGlobal *material_table(LAMMPS_NS::Modify *modify, const char *caller,
                                                    const char *name, bool per_pair, int ntypes)
{
  return static_cast<LAMMPS_NS::FixPropertyGlobal *>(modify->find_fix_property(
      name, "property/global", per_pair ? "peratomtypepair" : "peratomtype", ntypes,
      per_pair ? ntypes : 0, caller));
}

// The materials the pair style reads for one pair of atom types (a, b): the Young's moduli and
// Poisson's ratios of both, the pair's coefficients of restitution and friction.
struct PairMaterial {
  double youngs_a, poisson_a, youngs_b, poisson_b;
  double restitution; // 1 (no damping) when not read
  double friction;
};

// The pair style's materials for every pair of atom types, at (a - 1) * ntypes + (b - 1).
// with_restitution: read coefficientRestitution too (a fix that does not need it does not
// require it).
inline std::vector<PairMaterial> pair_materials(LAMMPS_NS::Modify *modify, const char *caller,
                                                int ntypes, bool with_restitution)
{
  auto *youngs = material_table(modify, caller, "youngsModulus", false, ntypes);
  auto *poisson = material_table(modify, caller, "poissonsRatio", false, ntypes);
  auto *restitution = with_restitution
                          ? material_table(modify, caller, "coefficientRestitution", true, ntypes)
                          : nullptr;
  auto *friction = material_table(modify, caller, "coefficientFriction", true, ntypes);
  std::vector<PairMaterial> table(static_cast<size_t>(ntypes) * ntypes);
  for (int a = 0; a < ntypes; a++) {
    for (int b = 0; b < ntypes; b++) {
      PairMaterial &m = table[a * ntypes + b];
      m.youngs_a = youngs->compute_vector(a);
      m.poisson_a = poisson->compute_vector(a);
      m.youngs_b = youngs->compute_vector(b);
      m.poisson_b = poisson->compute_vector(b);
      m.restitution = restitution ? restitution->compute_array(a, b) : 1.0;
      m.friction = friction->compute_array(a, b);
    }
  }
  return table;
}

} // namespace dryconv

#endif
