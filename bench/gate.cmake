# The perf gate (docs/perf_gate.md): a fixed-work driver counted under callgrind. Its compiler
# and flags are compiled in, so that the gate can tell when a baseline came from another build.
add_executable(gate_step_count gate_step_count.cpp)
target_link_libraries(gate_step_count PRIVATE shoal_envs shoal_options)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _shoal_gate_bt)
target_compile_definitions(gate_step_count PRIVATE
  SHOAL_GATE_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  SHOAL_GATE_FLAGS="${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_shoal_gate_bt}} SHOAL_NATIVE=${SHOAL_NATIVE}")

# The gate's own tests, registered in the `gate` preset's build (SHOAL_BUILD_GATE): two runs of
# the unmodified code both pass and agree, an injected 1.3x slow-down fails, and the
# comparator's rules hold on synthetic figures. (scripts/perf_gate.sh runs the gate itself.)
if(SHOAL_BUILD_GATE)
  set(_gate ${PROJECT_SOURCE_DIR}/scripts/perf_gate.py)
  set(_gate_args --driver $<TARGET_FILE:gate_step_count>
    --baseline ${PROJECT_SOURCE_DIR}/bench/baseline/perf_gate.json)
  add_test(NAME perf_gate_repeat_stable COMMAND python3 ${_gate} ${_gate_args} --repeat-check)
  add_test(NAME perf_gate_fails_on_injected_slowdown
    COMMAND python3 ${_gate} ${_gate_args} --no-timing --expect-fail --case fish_maze --case kong_grid)
  set_tests_properties(perf_gate_fails_on_injected_slowdown PROPERTIES
    ENVIRONMENT SHOAL_GATE_INJECT_SLOWDOWN=1.3)
  add_test(NAME perf_gate_comparator COMMAND python3 ${_gate} --self-test)
  set_tests_properties(perf_gate_repeat_stable
    perf_gate_fails_on_injected_slowdown PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
