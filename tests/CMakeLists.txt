find_package(GTest REQUIRED)
include(GoogleTest)

# The tsan preset (SHOAL_TSAN_TESTS_ONLY) builds the threaded tests only: parallel_for, Adam's
# shared step from two threads, the A3C Hogwild workers (2, and the reference schedule's 16), and
# the MPI sweep, whose rank 0 hands records to a writer thread (in the `shoal` binary it spawns),
# and the async Python envs.
if(SHOAL_TSAN_TESTS_ONLY)
  add_executable(shoal_tsan_tests core/parallel_for_test.cpp learners/nn/optimizers_test.cpp
    learners/a3c/a3c_trainer_test.cpp learners/a3c/a3c_schedule_test.cpp sweep/kill_test.cpp)
  target_include_directories(shoal_tsan_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(shoal_tsan_tests PRIVATE
    SHOAL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  target_link_libraries(shoal_tsan_tests PRIVATE shoal_a3c shoal_sweep GTest::gtest_main
    shoal_options)
  set_source_files_properties(sweep/kill_test.cpp PROPERTIES COMPILE_DEFINITIONS
    "SHOAL_CLI=\"$<TARGET_FILE:shoal>\";$<$<BOOL:${SHOAL_WITH_MPI}>:SHOAL_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\">")
  add_dependencies(shoal_tsan_tests shoal)
  # OpenMP's own synchronisation is invisible to TSan unless the runtime reports it: LLVM's
  # libomp does through its Archer tool (OMPT), which OMP_TOOL_LIBRARIES loads.
  find_library(SHOAL_ARCHER NAMES archer PATHS /usr/lib/llvm-16/lib /usr/lib/llvm-15/lib
    /usr/lib/llvm-14/lib NO_DEFAULT_PATH)
  if(NOT SHOAL_LIBOMP OR NOT SHOAL_ARCHER)
    message(WARNING "shoal: no libomp + Archer; TSan will report OpenMP's barriers as races")
  endif()
  # The tests that start threads; the rest of these files is covered by the release and asan runs.
  gtest_discover_tests(shoal_tsan_tests DISCOVERY_TIMEOUT 60 TEST_FILTER
    "ParallelFor.*:Adam.ConcurrentSharedStepsAreRaceFree:A3cTrainer.TwoWorkersShareParametersAsynchronously:A3cSchedule.ReferenceScheduleRunsSixteenWorkers:SweepMpi.*"
    PROPERTIES TIMEOUT 900 ENVIRONMENT "OMP_TOOL_LIBRARIES=${SHOAL_ARCHER}")
  # The async Python envs: a ThreadPoolExecutor thread steps the engine with the GIL released
  # while the caller steps its own batch (python/tsan_interpreter.cpp imports the sanitized
  # module). Only the tests that start threads: the rest of the Python suite is 60 s here.
  if(TARGET shoal_tsan_python)
    add_test(NAME python_async_tsan COMMAND shoal_tsan_python -m pytest -q -p no:cacheprovider
      ${CMAKE_CURRENT_SOURCE_DIR}/python/test_async.py ${CMAKE_CURRENT_SOURCE_DIR}/python/test_lifetime.py
      -k async)
    set_tests_properties(python_async_tsan PROPERTIES TIMEOUT 300 ENVIRONMENT
      "OMP_TOOL_LIBRARIES=${SHOAL_ARCHER};PYTHONPATH=${SHOAL_PYTHON_DIR};SHOAL_MAPS_DIR=${PROJECT_SOURCE_DIR}/maps")
  else()
    message(WARNING "shoal: the async Python envs are not run under TSan (no Python module)")
  endif()
  return()
endif()
add_executable(shoal_tests
  core/aligned_buffer_test.cpp
  core/adaptive_threads_test.cpp
  core/parallel_for_test.cpp
  core/rng_test.cpp
  core/sincos_test.cpp
  envs/fish_maze/map_file_test.cpp
  io/png_test.cpp
  envs/monster_kong/map_file_test.cpp
  io/svg_plot_test.cpp
  io/idx_test.cpp
  io/fuzz_regressions_test.cpp
  io/mnist_data_test.cpp
  envs/fish_maze/fish_maze_reference.cpp
  envs/fish_maze/fish_maze_test.cpp
  batch_envs/autoreset_test.cpp
  batch_envs/reset_masked_test.cpp
  batch_envs/determinism_test.cpp
  batch_envs/batch_state_test.cpp
  batch_envs/env_spec_test.cpp
  batch_envs/bad_input_test.cpp
  envs/cartpole/cartpole_test.cpp
  envs/monster_kong/monster_kong_reference.cpp
  envs/monster_kong/monster_kong_test.cpp
  envs/monster_kong/monster_kong_scenario_test.cpp
  envs/monster_kong/monster_kong_maps_test.cpp
  envs/monster_kong/levels_test.cpp
  envs/monster_kong/monster_kong_camera_test.cpp
  envs/monster_kong/monster_kong_render_test.cpp
  envs/monster_kong/monster_kong_symbolic_test.cpp
  envs/monster_kong/monster_kong_lanes_test.cpp
  learners/nexting/td_reference.cpp
  learners/nexting/td_kernel_test.cpp
  learners/nexting/exact_values_test.cpp
  learners/nexting/fish_experiment_test.cpp
  envs/mnist_game/mnist_game_reference.cpp
  envs/mnist_game/mnist_game_reference_test.cpp
  envs/mnist_game/mnist_game_test.cpp
  envs/monster_kong/monster_kong_config_test.cpp
  learners/nn/layers_test.cpp
  learners/nn/recurrent_test.cpp
  learners/nn/packed_gemm_test.cpp
  learners/nn/conv_direct_test.cpp
  learners/nn/losses_test.cpp
  learners/nn/optimizers_test.cpp
  learners/nn/checkpoint_test.cpp
  sweep/grid_test.cpp sweep/stats_test.cpp sweep/store_test.cpp sweep/aggregate_test.cpp
  sweep/sweep_test.cpp sweep/kill_test.cpp sweep/bench_sweep_test.cpp sweep/select_test.cpp
  sweep/build_id_test.cpp sweep/build_ledger_test.cpp
  learners/world_model/rollout_test.cpp
  learners/world_model/model_test.cpp
  learners/world_model/encoder_test.cpp
  learners/world_model/cluster_test.cpp
  learners/world_model/training_test.cpp
  learners/world_model/planner_test.cpp
  learners/world_model/games_test.cpp
  learners/world_model/loss_reference_test.cpp
  learners/world_model/split_test.cpp
  learners/world_model/resume_test.cpp
  sweep/worldmodel_sweep_test.cpp
  sweep/a3c_sweep_test.cpp
  learners/a3c/a3c_loss_test.cpp
  learners/a3c/a3c_trainer_test.cpp
  learners/a3c/a3c_schedule_test.cpp
  learners/a3c/a3c_generalization_test.cpp
  learners/a3c/a3c_conv_learning_test.cpp
  learners/a3c/a3c_resume_test.cpp
  learners/a3c/a3c_selection_test.cpp
  learners/a3c/stride_stack_test.cpp
  learners/a3c/a3c_episode_ends_test.cpp
  learners/a3c/a3c_evaluate_test.cpp
  learners/a3c/a3c_batched_backward_test.cpp
  learners/a3c/rank_tests_test.cpp
  learners/golden_hashes_test.cpp)
target_include_directories(shoal_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shoal_tests PRIVATE SHOAL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(shoal_tests PRIVATE shoal_envs GTest::gtest_main shoal_options)
# The nexting tests need the learners and Eigen (shoal_options turns off FMA contraction).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(shoal_tests PRIVATE shoal_learners shoal_nn Eigen3::Eigen)
# The sweep tests also drive the real `shoal sweep` binary (and mpirun with SHOAL_WITH_MPI).
target_link_libraries(shoal_tests PRIVATE shoal_sweep)
set_source_files_properties(sweep/kill_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "SHOAL_CLI=\"$<TARGET_FILE:shoal>\";$<$<BOOL:${SHOAL_WITH_MPI}>:SHOAL_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\">")
set_source_files_properties(sweep/a3c_sweep_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "SHOAL_CLI=\"$<TARGET_FILE:shoal>\";$<$<BOOL:${SHOAL_WITH_MPI}>:SHOAL_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\">")
# The golden hashes are compared with, and SHOAL_UPDATE_GOLDEN=1 rewrites, the committed file.
set_source_files_properties(learners/golden_hashes_test.cpp PROPERTIES COMPILE_DEFINITIONS
  "SHOAL_GOLDEN_FILE=\"${CMAKE_CURRENT_SOURCE_DIR}/learners/golden_hashes.json\"")
add_dependencies(shoal_tests shoal)
target_link_libraries(shoal_tests PRIVATE shoal_world_model)
target_link_libraries(shoal_tests PRIVATE shoal_a3c)
gtest_discover_tests(shoal_tests DISCOVERY_TIMEOUT 60)

# find_package(shoal) from an outside project, against this build installed to a scratch prefix.
add_test(NAME find_package_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_test
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(find_package_consumer PROPERTIES TIMEOUT 300)

# The README's C++ example, extracted verbatim and compiled against the library, then run.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme/snippets.py cpp
    ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp
  DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/readme/snippets.py)
add_executable(readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
target_link_libraries(readme_example PRIVATE shoal_envs shoal_options)
add_test(NAME readme_cpp_example COMMAND readme_example)
