# shoal::kernels — stateless SoA building blocks: aligned buffers, parallel_for, counter RNG and
# the step kernels of each env.
add_library(shoal_kernels parallel_for.cpp student_t.cpp)
add_library(shoal::kernels ALIAS shoal_kernels)
set_target_properties(shoal_kernels PROPERTIES EXPORT_NAME kernels)
target_include_directories(shoal_kernels PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal>
  $<BUILD_INTERFACE:${RANDOM123_INCLUDE_DIR}>)
target_include_directories(shoal_kernels PRIVATE $<BUILD_INTERFACE:${BOOST_MATH_INCLUDE_DIR}>)
target_link_libraries(shoal_kernels PUBLIC shoal_openmp PRIVATE shoal_options)
install(TARGETS shoal_kernels EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/kernels FILES_MATCHING PATTERN "*.h")
