# shoal::envs — the batch runner (this folder: the BatchEnv interface, VectorEnv with autoreset,
# seeding, statistics and threading, configs, specs, the registry) together with every env's
# home under envs/<name>/ (its kernels, renderer, file parsing, spec and factory).
set(SHOAL_ENV_HOMES ${PROJECT_SOURCE_DIR}/envs)
add_library(shoal_envs action_script.cpp autoreset.cpp batch_env.cpp batch_state.cpp config.cpp env_spec.cpp registry.cpp
  ${SHOAL_ENV_HOMES}/cartpole/env.cpp
  ${SHOAL_ENV_HOMES}/fish_maze/env.cpp
  ${SHOAL_ENV_HOMES}/fish_maze/map_file.cpp
  ${SHOAL_ENV_HOMES}/mnist_game/env.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/env.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/map_file.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/probe.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/inspect.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/level_generator.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/level_solver.cpp
  ${SHOAL_ENV_HOMES}/monster_kong/levels.cpp)
add_library(shoal::envs ALIAS shoal_envs)
set_target_properties(shoal_envs PROPERTIES EXPORT_NAME envs)
target_link_libraries(shoal_envs PUBLIC shoal_core shoal_io nlohmann_json::nlohmann_json
  PRIVATE shoal_options)
install(TARGETS shoal_envs EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/batch_envs FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/envs/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/envs
  FILES_MATCHING PATTERN "*.h")
