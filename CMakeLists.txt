cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES CXX)

# Options are prefixed so that shoal can be embedded in a larger build.
option(SHOAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHOAL_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(SHOAL_NATIVE "Compile for the build machine's CPU (-march=native)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# One place for warnings and CPU flags, applied to every shoal target.
add_library(shoal_options INTERFACE)
target_compile_options(shoal_options INTERFACE -Wall -Wextra -Wpedantic)
if(SHOAL_NATIVE)
  target_compile_options(shoal_options INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()
install(TARGETS shoal_options EXPORT shoalTargets)

# Maps ship with the library: the source tree during development, share/ once installed.
set(SHOAL_SOURCE_MAPS_DIR "${PROJECT_SOURCE_DIR}/maps")
set(SHOAL_INSTALL_MAPS_DIR "${CMAKE_INSTALL_FULL_DATADIR}/shoal/maps")

add_subdirectory(kernels)
add_subdirectory(io)
add_subdirectory(batch_envs)
add_subdirectory(bench)
add_subdirectory(apps)

if(SHOAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package config so that `find_package(shoal)` works for outside projects.
install(DIRECTORY maps/ DESTINATION ${CMAKE_INSTALL_DATADIR}/shoal/maps)
install(EXPORT shoalTargets NAMESPACE shoal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
configure_package_config_file(cmake/shoalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shoalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shoalConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shoalConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/shoalConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
