# shoal::learners — consumers of env batches: multi-timescale TD(lambda) ("nexting"), exact
# reference values (SuiteSparse UMFPACK through Eigen) and the fish maze experiment.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(SHOAL_UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(SHOAL_UMFPACK_LIBRARY umfpack REQUIRED)
add_library(shoal_learners
  nexting/td_config.cpp
  nexting/td_agent_batch.cpp
  nexting/td_shared.cpp
  nexting/feature_check.cpp
  nexting/exact_values.cpp
  nexting/lstd.cpp
  nexting/fish_policy.cpp
  nexting/fish_experiment.cpp
  nexting/fish_report.cpp)
add_library(shoal::learners ALIAS shoal_learners)
set_target_properties(shoal_learners PROPERTIES EXPORT_NAME learners)
target_include_directories(shoal_learners PRIVATE ${SHOAL_UMFPACK_INCLUDE_DIR})
target_link_libraries(shoal_learners PUBLIC shoal_envs
  PRIVATE Eigen3::Eigen ${SHOAL_UMFPACK_LIBRARY} shoal_options)
# The TD kernels promise a fixed float recipe (learners/nexting/td_lambda.h): no fused multiply-adds.
install(TARGETS shoal_learners EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/learners FILES_MATCHING PATTERN "*.h")

# shoal::nn — the neural-network core shared by the A3C and world-model learners. Eigen's own
# OpenMP threading is off: the learners choose their threads (A3C workers, batch chunks), and
# nested teams inside worker threads would oversubscribe two cores.
find_package(ZLIB REQUIRED)
add_library(shoal_nn
  nn/tensor.cpp
  nn/init.cpp
  nn/linear.cpp
  nn/conv2d.cpp
  nn/conv_direct.cpp
  nn/activations.cpp
  nn/losses.cpp
  nn/lstm.cpp
  nn/gru.cpp
  nn/gate_block.cpp
  nn/optimizers.cpp
  nn/checkpoint.cpp
  nn/grad_check.cpp
  nn/gemm_peak.cpp
  nn/packed_gemm.cpp)
add_library(shoal::nn ALIAS shoal_nn)
# The optimizers' element loops vectorize only when sqrt need not set errno (their arguments are
# never negative; the result is the same IEEE square root).
set_source_files_properties(nn/optimizers.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
set_target_properties(shoal_nn PROPERTIES EXPORT_NAME nn)
target_compile_definitions(shoal_nn PUBLIC EIGEN_DONT_PARALLELIZE)
# GCC 12 reports false positives inside Eigen's AVX-512 GEMM kernels and std::string concatenation
# (GCC bugs 105329 and friends); silence those two in every target that builds on the nn core.
target_compile_options(shoal_nn PUBLIC
  $<BUILD_INTERFACE:$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-restrict>>)
target_link_libraries(shoal_nn PUBLIC shoal_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB shoal_options)
install(TARGETS shoal_nn EXPORT shoalTargets)

# The thesis' world model (docs/world_model.md): encoder, GRU transition, goal head, its rollout
# kernel, BFS planner, k-means/NMI evaluation, trainer, data split and results report.
add_library(shoal_world_model
  world_model/config.cpp world_model/fixed_gemm.cpp world_model/rollout.cpp world_model/model.cpp
  world_model/games.cpp world_model/planner.cpp world_model/cluster.cpp world_model/evaluate.cpp
  world_model/trainer.cpp world_model/bench.cpp world_model/split.cpp world_model/report.cpp)
add_library(shoal::world_model ALIAS shoal_world_model)
target_link_libraries(shoal_world_model PUBLIC shoal_envs shoal::nn Eigen3::Eigen
  PRIVATE shoal_io shoal_options)
install(TARGETS shoal_world_model EXPORT shoalTargets)

# A3C + ICM on Monster Kong (docs/a3c.md): asynchronous workers over learners/nn.
add_library(shoal_a3c a3c/a3c_config.cpp a3c/a3c_loss.cpp a3c/networks.cpp a3c/model.cpp
  a3c/trainer.cpp a3c/evaluate.cpp a3c/stats.cpp a3c/rank_tests.cpp a3c/experiment.cpp a3c/bench.cpp
  a3c/stride_stack.cpp a3c/generalization.cpp a3c/report.cpp)
target_link_libraries(shoal_a3c PUBLIC shoal_envs shoal_io shoal::nn Eigen3::Eigen Threads::Threads PRIVATE shoal_options)
# Workers are the parallelism: Eigen must not start OpenMP threads inside them.
target_compile_definitions(shoal_a3c PUBLIC EIGEN_DONT_PARALLELIZE)
add_library(shoal::a3c ALIAS shoal_a3c)
install(TARGETS shoal_a3c EXPORT shoalTargets)
