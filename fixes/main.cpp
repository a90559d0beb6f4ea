// dryconv: LIGGGHTS 3.8 with our fixes registered and the triclinic box repaired.
// Usage is that of the `liggghts` binary (-in, -var, -log, -partition, ...), plus
//   --no-lamda-fix   run without the triclinic workaround (only to prove the bug still exists);
//   -layouts         print the names of our styles' global vectors as JSON and exit
//                    (output_layouts.h; no MPI, no LIGGGHTS instance);
//   -version         print the version of dryconv and of LIGGGHTS (from CMake) and exit.

#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "input.h"
#include "lammps.h"

#include "output_layouts.h"
#include "register_styles.h"

int main(int argc, char **argv)
{
  // An aborting run must not lose its last messages when stdout is a pipe.
  setvbuf(stdout, nullptr, _IOLBF, 0);

  if (argc == 2 && std::strcmp(argv[1], "-layouts") == 0) {
    std::fputs(dryconv::layout::layouts_json().c_str(), stdout);
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "-version") == 0) {
    std::printf("dryconv %s (LIGGGHTS %s)\n", DRYCONV_VERSION, DRYCONV_LIGGGHTS_VERSION);
    return 0;
  }

  MPI_Init(&argc, &argv);

  bool lamda_fix = true;
  std::vector<char *> args;
  for (int i = 0; i < argc; i++) {
    if (std::strcmp(argv[i], "--no-lamda-fix") == 0)
      lamda_fix = false;
    else
      args.push_back(argv[i]);
  }

  auto *lmp = new LAMMPS_NS::LAMMPS(static_cast<int>(args.size()), args.data(), MPI_COMM_WORLD);
  if (lamda_fix) dryconv::fix_triclinic_lamda_box(lmp);
  dryconv::register_styles(lmp);

  lmp->input->file();
  delete lmp;

  MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return 0;
}
