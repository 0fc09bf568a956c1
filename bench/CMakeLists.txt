# The throughput harness (used by `shoal bench`) and the Google Benchmark micro-benchmarks.
add_library(shoal_bench_harness throughput.cpp busy_load.cpp)
target_link_libraries(shoal_bench_harness PUBLIC shoal_envs PRIVATE shoal_options)
add_library(shoal_nexting_bench nexting_bench.cpp)
target_link_libraries(shoal_nexting_bench PUBLIC shoal_learners PRIVATE shoal_bench_harness shoal_options)

# Fixed-work driver for instruction counts under callgrind (docs/monster_kong.md).
add_executable(kong_step_count kong_step_count.cpp)
target_link_libraries(kong_step_count PRIVATE shoal_envs shoal_options)

if(SHOAL_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(shoal_micro_bench micro_kernels.cpp micro_td.cpp)
  target_link_libraries(shoal_micro_bench PRIVATE shoal_envs benchmark::benchmark shoal_options)
  target_link_libraries(shoal_micro_bench PRIVATE shoal_learners)
endif()

# The CI perf gate's fixed-work driver and its self-tests (docs/perf_gate.md).
include(gate.cmake)
