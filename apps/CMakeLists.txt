# The `shoal` command line tool. The top-level build puts it at build/<preset>/shoal; the set-up
# script links build/shoal to the release one.
find_package(CLI11 REQUIRED)
add_executable(shoal shoal.cpp cmd_bench.cpp cmd_mnist.cpp cmd_nexting.cpp cmd_render.cpp
  cmd_trace.cpp render_mnist.cpp render_monster_kong.cpp cmd_sweep.cpp
  cmd_a3c.cpp cmd_levels.cpp)
target_link_libraries(shoal PRIVATE shoal_bench_harness shoal_envs CLI11::CLI11 shoal_options)
target_link_libraries(shoal PRIVATE shoal_nexting_bench)
target_link_libraries(shoal PRIVATE shoal_sweep)
target_sources(shoal PRIVATE cmd_worldmodel.cpp)
target_link_libraries(shoal PRIVATE shoal_world_model)
install(TARGETS shoal)
target_link_libraries(shoal PRIVATE shoal_a3c)
