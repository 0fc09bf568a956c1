find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(shoal_tests
  kernels/aligned_buffer_test.cpp
  kernels/parallel_for_test.cpp
  kernels/rng_test.cpp
  io/maze_map_test.cpp
  batch_envs/fish_maze_reference.cpp
  batch_envs/fish_maze_test.cpp
  batch_envs/autoreset_test.cpp
  batch_envs/determinism_test.cpp
  batch_envs/bad_input_test.cpp)
target_include_directories(shoal_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shoal_tests PRIVATE shoal_envs GTest::gtest_main shoal_options)
gtest_discover_tests(shoal_tests DISCOVERY_TIMEOUT 60)
