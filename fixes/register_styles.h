// The two things our driver does to a LIGGGHTS instance before it reads any input.
#ifndef DRYCONV_REGISTER_STYLES_H
#define DRYCONV_REGISTER_STYLES_H

namespace LAMMPS_NS {
class LAMMPS;
}

namespace dryconv {

// Adds our fix styles (stress/servo, contact/torques) and compute styles (coordination) to
// LIGGGHTS's tables, so that input scripts use them exactly like built-in styles. Debian's
// libliggghts is used unchanged.
void register_styles(LAMMPS_NS::LAMMPS *lmp);

// LIGGGHTS 3.8.0's Domain::Domain() sets prd_lamda to 0 and prd_half_lamda to 0 where they must
// be 1 and 0.5 (the size of the box in lamda coordinates). In a triclinic box Comm::setup then
// divides the ghost cut-off by 0: no ghost atoms, contacts across periodic boundaries are lost.
// Must be called after every construction of Domain (our driver never issues `clear`).
void fix_triclinic_lamda_box(LAMMPS_NS::LAMMPS *lmp);

} // namespace dryconv

#endif
