# shoal::sweep — grid sweeps over run kinds (env rollouts, learners): expansion, the resumable
# result store, aggregation with Student-t confidence intervals, plots, and (SHOAL_WITH_MPI)
# sharding across MPI ranks.
option(SHOAL_WITH_MPI "Run sweeps across MPI ranks (OpenMPI)" OFF)
add_library(shoal_sweep a3c_generalize_runner.cpp a3c_report.cpp a3c_runner.cpp aggregate.cpp bench_runner.cpp grid.cpp select.cpp nexting_runner.cpp
  progress.cpp rollout_runner.cpp runner.cpp store.cpp sweep.cpp worldmodel_runner.cpp)
add_library(shoal::sweep ALIAS shoal_sweep)
target_link_libraries(shoal_sweep PUBLIC shoal_learners shoal_world_model shoal_a3c shoal_envs
  PRIVATE shoal_bench_harness shoal_options)
# The commit of the source tree at configure time, recorded in the A3C runs' timing.
find_package(Git QUIET)
set(SHOAL_BUILD_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE SHOAL_BUILD_COMMIT
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set_source_files_properties(a3c_runner.cpp a3c_generalize_runner.cpp PROPERTIES
  COMPILE_DEFINITIONS "SHOAL_BUILD_COMMIT=\"${SHOAL_BUILD_COMMIT}\"")
if(SHOAL_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(shoal_sweep PRIVATE sweep_mpi.cpp)
  target_link_libraries(shoal_sweep PRIVATE MPI::MPI_CXX)
  # The C API (from C++) only: not the deprecated C++ bindings.
  target_compile_definitions(shoal_sweep PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  target_sources(shoal_sweep PRIVATE sweep_no_mpi.cpp)
endif()
