// lmp_granmix: the LAMMPS executable that granmix's DEM runner uses.
//
// It is the library build of the installed LAMMPS (liblammps) with one pair style added,
// lubricate/poly/sheared: Debian's pair_lubricate_poly.cpp with the fluid vorticity of a
// sheared box divided by the box length (lubricate-shear.patch; docs/lammps-lubricate-shear.md).
// The style is registered in the pair map before the input is read, so that decks and restart
// files name it like any other style. Everything else is the stock library.
//
//   lmp_granmix [LAMMPS command-line flags]   runs LAMMPS (e.g. -in in.lmp -log log.lammps)
//   lmp_granmix --granmix-patch               prints the patch identifier it was built with

#include "force.h"
#include "input.h"
#include "lammps.h"
#include "pair_lubricate_poly_sheared.h"

#include <mpi.h>

#include <cstdio>
#include <cstring>

#ifndef GRANMIX_PATCH_ID
#error "GRANMIX_PATCH_ID must be defined when compiling (the patch's sha256)"
#endif

using LAMMPS_NS::LAMMPS;
using LAMMPS_NS::Pair;

static Pair *make_lubricate_poly_sheared(LAMMPS *lmp)
{
  return new LAMMPS_NS::PairLubricatePolySheared(lmp);
}

int main(int argc, char **argv)
{
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--granmix-patch") == 0) {
      std::printf("lubricate/poly/sheared %s\n", GRANMIX_PATCH_ID);
      return 0;
    }
  }
  MPI_Init(&argc, &argv);
  LAMMPS *lmp = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  (*lmp->force->pair_map)["lubricate/poly/sheared"] = &make_lubricate_poly_sheared;
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}
