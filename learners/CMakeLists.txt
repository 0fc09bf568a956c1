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
  nexting/fish_experiment.cpp)
add_library(shoal::learners ALIAS shoal_learners)
set_target_properties(shoal_learners PROPERTIES EXPORT_NAME learners)
target_include_directories(shoal_learners PRIVATE ${SHOAL_UMFPACK_INCLUDE_DIR})
target_link_libraries(shoal_learners PUBLIC shoal_envs
  PRIVATE Eigen3::Eigen ${SHOAL_UMFPACK_LIBRARY} shoal_options)
# The TD kernels promise a fixed float recipe (kernels/td_lambda.h): no fused multiply-adds.
install(TARGETS shoal_learners EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/learners FILES_MATCHING PATTERN "*.h")
