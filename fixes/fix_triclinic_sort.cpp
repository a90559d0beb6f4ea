#include "fix_triclinic_sort.h"

#include <string>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "modify.h"

#include "input_parsing.h"

using namespace LAMMPS_NS;

FixTriclinicSort::FixTriclinicSort(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), next_sort_seen_(-1)
{
  dryconv::ArgCursor cur(this, error, narg, arg, 3);
  if (cur.more()) {
    cur.keyword();
    cur.fail_unknown("nothing after the style (fix ID all triclinic/sort; atom_modify sort sets "
                     "how often and the bin size)");
  }
  if (igroup != 0) dryconv::fix_fail(error, this, "the group must be 'all' (it sorts every grain)");
}

int FixTriclinicSort::setmask()
{
  return FixConst::PRE_NEIGHBOR;
}

void FixTriclinicSort::init()
{
  for (int i = 0; i < modify->nfix && modify->fix[i] != this; i++)
    if (modify->fmask[i] & FixConst::PRE_NEIGHBOR)
      dryconv::fix_fail(error, this,
                        std::string("must be defined before fix ") + modify->fix[i]->id + " (" +
                            modify->fix[i]->style +
                            "), which acts in pre_neighbor too and would see the grains before "
                            "they move");
}

void FixTriclinicSort::setup(int /*vflag*/)
{
  // Verlet::setup has just sorted (when sorting is on) and set the next step to sort on.
  next_sort_seen_ = atom->nextsort;
}

void FixTriclinicSort::pre_neighbor()
{
  // Atom::sort moves nextsort on: a change means that Verlet sorted at this reneighbouring.
  if (atom->nextsort == next_sort_seen_) return;
  next_sort_seen_ = atom->nextsort;
  if (domain->triclinic) sort_in_box_units();
}

void FixTriclinicSort::sort_in_box_units()
{
  // The ghosts are rebuilt below from the new order. Their map entries are cleared first, while
  // every slot still holds its own tag (the sort uses the slot after the owned grains).
  if (atom->map_style) atom->map_clear();
  // The coordinates are in box units here, as the sort's bins are; nextsort stays as it was.
  atom->sort();
  // As Verlet does around Comm::exchange and Comm::borders: ghosts built anew, in lamda units.
  atom->nghost = 0;
  atom->avec->clear_bonus();
  domain->x2lamda(atom->nlocal);
  comm->borders();
  domain->lamda2x(atom->nlocal + atom->nghost);
}
