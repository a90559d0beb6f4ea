// Registering our styles with an unmodified libliggghts, and the triclinic workaround.
//
// Modify keeps its name -> creator tables (fix_map, compute_map) private, and the FixStyle()
// macros are compiled into the library, so there is no public way to add a style. The C++ rule
// that explicit template instantiations do not check access ([temp.spec]/6 in C++17) lets us
// form a pointer to the private member once, here, and nowhere else.

#include "register_styles.h"

#include <map>
#include <string>

#include "domain.h"
#include "lammps.h"
#include "modify.h"

#include "compute_coordination.h"
#include "compute_heat_fluxes.h"
#include "fix_contact_torques.h"
#include "fix_displacement_y.h"
#include "fix_energy_budget.h"
#include "fix_heat_contact_conduction.h"
#include "fix_stress_servo.h"
#include "fix_triclinic_sort.h"

using namespace LAMMPS_NS;

namespace {

typedef Fix *(*FixCreator)(LAMMPS *, int, char **);
typedef std::map<std::string, FixCreator> FixMap;
typedef Compute *(*ComputeCreator)(LAMMPS *, int, int, char **);
typedef std::map<std::string, ComputeCreator> ComputeMap;

// Tag types whose friend functions return the private member pointers.
struct ModifyFixMap {
  typedef FixMap *Modify::*type;
  friend type member_pointer(ModifyFixMap);
};
struct ModifyComputeMap {
  typedef ComputeMap *Modify::*type;
  friend type member_pointer(ModifyComputeMap);
};

template <typename Tag, typename Tag::type Member>
struct ExposeMember {
  friend typename Tag::type member_pointer(Tag) { return Member; }
};

template struct ExposeMember<ModifyFixMap, &Modify::fix_map>;
template struct ExposeMember<ModifyComputeMap, &Modify::compute_map>;

template <typename T>
Fix *create_fix(LAMMPS *lmp, int narg, char **arg)
{
  return new T(lmp, narg, arg);
}

// LIGGGHTS computes take the index of their first own argument by reference.
template <typename T>
Compute *create_compute(LAMMPS *lmp, int iarg, int narg, char **arg)
{
  return new T(lmp, iarg, narg, arg);
}

} // namespace

namespace dryconv {

void register_styles(LAMMPS *lmp)
{
  FixMap &fixes = *(lmp->modify->*member_pointer(ModifyFixMap()));
  fixes["stress/servo"] = &create_fix<FixStressServo>;
  fixes["contact/torques"] = &create_fix<FixContactTorques>;
  fixes["heat/contact_conduction"] = &create_fix<FixHeatContactConduction>;
  fixes["energy/budget"] = &create_fix<FixEnergyBudget>;
  fixes["displacement/y"] = &create_fix<FixDisplacementY>;
  fixes["triclinic/sort"] = &create_fix<FixTriclinicSort>;
  ComputeMap &computes = *(lmp->modify->*member_pointer(ModifyComputeMap()));
  computes["coordination"] = &create_compute<ComputeCoordination>;
  computes["heat/fluxes"] = &create_compute<ComputeHeatFluxes>;
}

void fix_triclinic_lamda_box(LAMMPS *lmp)
{
  for (int dim = 0; dim < 3; dim++) {
    lmp->domain->prd_lamda[dim] = 1.0;
    lmp->domain->prd_half_lamda[dim] = 0.5;
  }
}

} // namespace dryconv
