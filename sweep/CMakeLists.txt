# shoal::sweep — grid sweeps over run kinds (env rollouts, learners): expansion, the resumable
# result store, aggregation with Student-t confidence intervals, plots, and (SHOAL_WITH_MPI)
# sharding across MPI ranks.
option(SHOAL_WITH_MPI "Run sweeps across MPI ranks (OpenMPI)" OFF)
add_library(shoal_sweep a3c_generalize_runner.cpp a3c_runner.cpp aggregate.cpp bench_runner.cpp build_id.cpp build_ledger.cpp grid.cpp select.cpp nexting_runner.cpp
  progress.cpp rollout_runner.cpp runner.cpp store.cpp sweep.cpp worldmodel_runner.cpp)
add_library(shoal::sweep ALIAS shoal_sweep)
target_link_libraries(shoal_sweep PUBLIC shoal_learners shoal_world_model shoal_a3c shoal_envs
  PRIVATE shoal_bench_harness shoal_options)
# The source tree's commit and whether it had uncommitted changes, computed at every build
# (cmake/build_commit.cmake), not at configure time, and stamped on every record
# (sweep/build_id.h).
set(SHOAL_BUILD_COMMIT_CPP ${CMAKE_CURRENT_BINARY_DIR}/build_commit.cpp)
add_custom_target(shoal_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${SHOAL_BUILD_COMMIT_CPP}
    -P ${PROJECT_SOURCE_DIR}/cmake/build_commit.cmake
  BYPRODUCTS ${SHOAL_BUILD_COMMIT_CPP} VERBATIM)
target_sources(shoal_sweep PRIVATE ${SHOAL_BUILD_COMMIT_CPP})
add_dependencies(shoal_sweep shoal_build_commit)
if(SHOAL_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(shoal_sweep PRIVATE sweep_mpi.cpp)
  target_link_libraries(shoal_sweep PRIVATE MPI::MPI_CXX)
  # The C API (from C++) only: not the deprecated C++ bindings.
  target_compile_definitions(shoal_sweep PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  target_sources(shoal_sweep PRIVATE sweep_no_mpi.cpp)
endif()
