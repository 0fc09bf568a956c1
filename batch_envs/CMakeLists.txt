# shoal::envs — env specs, the vector-env runner (autoreset, seeding, statistics, threading) and
# the registry of env types.
add_library(shoal_envs autoreset.cpp batch_env.cpp cartpole_env.cpp config.cpp env_spec.cpp
  fish_maze_env.cpp mnist_game_env.cpp monster_kong_env.cpp
  registry.cpp
  ${PROJECT_SOURCE_DIR}/envs/monster_kong/level_generator.cpp
  ${PROJECT_SOURCE_DIR}/envs/monster_kong/level_solver.cpp
  ${PROJECT_SOURCE_DIR}/envs/monster_kong/levels.cpp)
add_library(shoal::envs ALIAS shoal_envs)
set_target_properties(shoal_envs PROPERTIES EXPORT_NAME envs)
target_link_libraries(shoal_envs PUBLIC shoal_kernels shoal_io nlohmann_json::nlohmann_json
  PRIVATE shoal_options)
install(TARGETS shoal_envs EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/batch_envs FILES_MATCHING PATTERN "*.h")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/envs/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/envs
  FILES_MATCHING PATTERN "*.h")
