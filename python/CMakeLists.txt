# The Python module `shoal` (pybind11 + numpy from Debian), built for the system /usr/bin/python3.
# The package is assembled in <build>/python/shoal: the pure-Python files are copied there and
# the extension _shoal is built into it, so PYTHONPATH=<build>/python imports it.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
set(SHOAL_PYTHON_COMPONENTS Interpreter Development.Module)
if(SHOAL_TSAN_TESTS_ONLY)
  list(APPEND SHOAL_PYTHON_COMPONENTS Development.Embed)  # for tsan_interpreter.cpp
endif()
find_package(Python3 COMPONENTS ${SHOAL_PYTHON_COMPONENTS})
find_package(pybind11 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "shoal: Python module not built (need python3-dev and python3-pybind11)")
  return()
endif()

set(SHOAL_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
# NO_EXTRAS: no LTO, which doubled the link time of the module for no measured gain.
pybind11_add_module(_shoal MODULE NO_EXTRAS module.cpp td_binding.cpp world_model_binding.cpp)
target_link_libraries(_shoal PRIVATE shoal_learners shoal_envs shoal_options)
target_link_libraries(_shoal PRIVATE shoal_world_model)
set_target_properties(_shoal PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/shoal)

# With the type information (py.typed, the extension's stub), as the installed package has it.
file(GLOB SHOAL_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shoal/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/shoal/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/shoal/py.typed)
add_custom_target(shoal_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/python/shoal
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${SHOAL_PY_SOURCES} ${CMAKE_BINARY_DIR}/python/shoal
  DEPENDS ${SHOAL_PY_SOURCES})
add_dependencies(_shoal shoal_python_files)

# Under the tsan preset the module is imported by an interpreter that carries the TSan runtime
# (tsan_interpreter.cpp); tests/CMakeLists.txt runs the async envs' tests in it.
if(SHOAL_TSAN_TESTS_ONLY)
  add_executable(shoal_tsan_python tsan_interpreter.cpp)
  target_link_libraries(shoal_tsan_python PRIVATE Python3::Python)
  add_dependencies(shoal_tsan_python _shoal)
  return()
endif()

# The pytest suite, run by ctest against this build's package.
if(SHOAL_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SHOAL_MAPS_DIR=${PROJECT_SOURCE_DIR}/maps")
  # The README's Python example, extracted verbatim and run against this build's package.
  add_test(NAME readme_python_example
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/readme/snippets.py python
      ${PROJECT_SOURCE_DIR}/README.md)
  set_tests_properties(readme_python_example PROPERTIES TIMEOUT 120
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SHOAL_MAPS_DIR=${PROJECT_SOURCE_DIR}/maps")
endif()
