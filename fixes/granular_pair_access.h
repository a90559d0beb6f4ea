// What our contact fixes (contact/torques, energy/budget) take from the granular pair style:
// their extra slots in its contact history, and the material tables it reads.
#ifndef DRYCONV_GRANULAR_PAIR_ACCESS_H
#define DRYCONV_GRANULAR_PAIR_ACCESS_H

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
    fix_fail(error, fix, "must be defined before the first run, so that the contact history "
                         "holds its slots");
  return offset;
}

// A material table of the pair style (fix property/global NAME): per atom type, or per pair
// of types when per_pair (LIGGGHTS stops the run, naming it and `caller`, when it is missing).
inline LAMMPS_NS::FixPropertyGlobal *material_table(LAMMPS_NS::Modify *modify,
                                                    const char *caller, const char *name,
                                                    bool per_pair, int ntypes)
{
  return static_cast<LAMMPS_NS::FixPropertyGlobal *>(modify->find_fix_property(
      name, "property/global", per_pair ? "peratomtypepair" : "peratomtype", ntypes,
      per_pair ? ntypes : 0, caller));
}

}  // namespace dryconv

#endif
