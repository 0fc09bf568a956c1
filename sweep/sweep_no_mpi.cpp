// Built without SHOAL_WITH_MPI: sweeps run in one process; an MPI launch is refused clearly.
#include "core/error.h"
#include "sweep/sweep.h"

namespace shoal::sweep {

bool mpi_built() { return false; }

SweepReport run_sweep_mpi(const std::string&, const SweepOptions&) {
  throw InvalidArgument(
      "this shoal was built without MPI; configure with -DSHOAL_WITH_MPI=ON to run a sweep "
      "under mpirun");
}

}  // namespace shoal::sweep
