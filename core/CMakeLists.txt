# shoal::core — what every layer uses: aligned SoA buffers, parallel_for (the one threading
# facade) and its adaptive thread choice, the Philox counter RNG, errors, Student-t statistics.
add_library(shoal_core parallel_for.cpp student_t.cpp summary.cpp)
add_library(shoal::core ALIAS shoal_core)
set_target_properties(shoal_core PROPERTIES EXPORT_NAME core)
target_include_directories(shoal_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal>
  $<BUILD_INTERFACE:${RANDOM123_INCLUDE_DIR}>)
target_include_directories(shoal_core PRIVATE $<BUILD_INTERFACE:${BOOST_MATH_INCLUDE_DIR}>)
target_link_libraries(shoal_core PUBLIC shoal_openmp PRIVATE shoal_options)
install(TARGETS shoal_core EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/core FILES_MATCHING PATTERN "*.h")
