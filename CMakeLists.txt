cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES CXX)

# Options are prefixed so that shoal can be embedded in a larger build.
option(SHOAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHOAL_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(SHOAL_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(SHOAL_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ON)
option(SHOAL_BUILD_GATE "Register the perf gate's self-tests (the gate preset)" OFF)
option(SHOAL_BUILD_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)
option(SHOAL_LLVM_OPENMP "Use LLVM's OpenMP runtime (libomp) instead of libgomp when found" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries are also linked into the Python extension module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Rebuilds of unchanged files (several worktrees, fresh clones) come from the compiler cache.
find_program(SHOAL_CCACHE ccache)
if(SHOAL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SHOAL_CCACHE})
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# The OpenMP runtime. gcc emits calls to the GOMP ABI, which LLVM's libomp also implements; on
# the 2-core machines shoal targets, libomp's fork/join measured 0.6 us against libgomp's
# 2.7 us, and a batch step is only tens of microseconds. So: compile with -fopenmp, link libomp.
add_library(shoal_openmp INTERFACE)
if(SHOAL_LLVM_OPENMP)
  find_library(SHOAL_LIBOMP NAMES omp PATHS /usr/lib/llvm-16/lib /usr/lib/llvm-15/lib
    /usr/lib/llvm-14/lib NO_DEFAULT_PATH)
endif()
if(SHOAL_LIBOMP)
  message(STATUS "shoal: OpenMP runtime ${SHOAL_LIBOMP}")
  target_compile_options(shoal_openmp INTERFACE ${OpenMP_CXX_FLAGS})
  target_link_libraries(shoal_openmp INTERFACE ${SHOAL_LIBOMP} Threads::Threads)
else()
  message(STATUS "shoal: OpenMP runtime libgomp")
  target_link_libraries(shoal_openmp INTERFACE OpenMP::OpenMP_CXX)
endif()
install(TARGETS shoal_openmp EXPORT shoalTargets)
find_package(nlohmann_json 3.10 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# Boost.Math (header-only, Debian libboost-math-dev): Student's t and the incomplete beta.
find_path(BOOST_MATH_INCLUDE_DIR boost/math/distributions/students_t.hpp REQUIRED)

# One place for warnings and CPU flags, applied to every shoal target.
add_library(shoal_options INTERFACE)
# Aggregates such as ArraySpec are initialised with their leading fields only.
target_compile_options(shoal_options INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
# No fused multiply-adds: a vectorised loop body and its scalar remainder (and a kernel and its
# scalar reference) must round identically, whatever the chunk boundaries.
target_compile_options(shoal_options INTERFACE -ffp-contract=off)
if(SHOAL_NATIVE)
  target_compile_options(shoal_options INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()
install(TARGETS shoal_options EXPORT shoalTargets)

# Maps ship with the library: the source tree during development, share/ once installed.
set(SHOAL_SOURCE_MAPS_DIR "${PROJECT_SOURCE_DIR}/maps")
set(SHOAL_INSTALL_MAPS_DIR "${CMAKE_INSTALL_FULL_DATADIR}/shoal/maps")
# The MNIST set that scripts/fetch_mnist.sh fetches (git-ignored); installed with the package
# when it is there at install time.
set(SHOAL_SOURCE_MNIST_DIR "${PROJECT_SOURCE_DIR}/data/mnist")
set(SHOAL_INSTALL_MNIST_DIR "${CMAKE_INSTALL_FULL_DATADIR}/shoal/mnist")

if(SHOAL_BUILD_TESTS OR SHOAL_BUILD_GATE OR SHOAL_BUILD_FUZZ)
  enable_testing()
endif()
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(batch_envs)
add_subdirectory(learners)
add_subdirectory(sweep)
add_subdirectory(bench)
add_subdirectory(apps)
if(SHOAL_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SHOAL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SHOAL_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# Package config so that `find_package(shoal)` works for outside projects.
install(DIRECTORY maps/ DESTINATION ${CMAKE_INSTALL_DATADIR}/shoal/maps)
install(DIRECTORY data/mnist/ DESTINATION ${CMAKE_INSTALL_DATADIR}/shoal/mnist OPTIONAL)
install(EXPORT shoalTargets NAMESPACE shoal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
configure_package_config_file(cmake/shoalConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shoalConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shoalConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shoalConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/shoalConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
