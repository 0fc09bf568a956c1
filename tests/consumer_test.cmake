# Installs the build tree into a scratch prefix, then configures, builds and runs the outside
# consumer project against it, with the same compiler and flags (a sanitizer build's libraries
# need its runtime). Variables: BUILD_DIR, SOURCE_DIR, WORK_DIR, CXX, CXX_FLAGS.
file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G Ninja
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_CXX_COMPILER=${CXX}"
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
# The installed maps dir must be found without the source tree: point elsewhere on purpose. The
# MNIST set must come from the installed package (its registered share dir), never from
# $SHOAL_MNIST_DIR or the build tree, so that variable is cleared.
run(${CMAKE_COMMAND} -E env --unset=SHOAL_MNIST_DIR SHOAL_MAPS_DIR=${WORK_DIR}/prefix/share/shoal/maps
    "${WORK_DIR}/build/consumer" "${WORK_DIR}/prefix")
