# The perf gate (docs/perf_gate.md): a fixed-work driver counted under callgrind. Its compiler
# and flags are compiled in, so that the gate can tell when a baseline came from another build.
add_executable(gate_step_count gate_step_count.cpp)
target_link_libraries(gate_step_count PRIVATE shoal_envs shoal_options)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _shoal_gate_bt)
target_compile_definitions(gate_step_count PRIVATE
  SHOAL_GATE_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  SHOAL_GATE_FLAGS="${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_shoal_gate_bt}} SHOAL_NATIVE=${SHOAL_NATIVE}")
# The learners' hot paths (TD(lambda), world-model rollout and plan, A3C updates), counted the
# same way; the Python step path is counted by running bench/gate_python_step.py.
add_executable(gate_learner_count gate_learner_count.cpp)
target_link_libraries(gate_learner_count PRIVATE shoal_learners shoal_world_model shoal_a3c
  shoal_options)

# The gate's own tests, registered in the `gate` preset's build (SHOAL_BUILD_GATE): two runs of
# the unmodified code both pass and agree, an injected slow-down just above the 3 % threshold
# (1.04x) fails and one just below it (1.02x) passes, and the comparator's rules hold on
# synthetic figures. (scripts/perf_gate.sh runs the gate itself.)
if(SHOAL_BUILD_GATE)
  set(_gate ${PROJECT_SOURCE_DIR}/scripts/perf_gate.py)
  set(_gate_args --driver $<TARGET_FILE:gate_step_count>
    --learner-driver $<TARGET_FILE:gate_learner_count> --python-dir ${CMAKE_BINARY_DIR}/python
    --baseline ${PROJECT_SOURCE_DIR}/bench/baseline/perf_gate.json)
  add_test(NAME perf_gate_repeat_stable COMMAND python3 ${_gate} ${_gate_args} --repeat-check)
  add_test(NAME perf_gate_fails_on_injected_slowdown
    COMMAND python3 ${_gate} ${_gate_args} --no-timing --expect-fail --case fish_maze --case kong_grid)
  set_tests_properties(perf_gate_fails_on_injected_slowdown PROPERTIES
    ENVIRONMENT SHOAL_GATE_INJECT_SLOWDOWN=1.04)
  # Cases whose per-env work dwarfs a step call's fixed cost, so 1.02x stays 1.02x.
  add_test(NAME perf_gate_passes_below_threshold
    COMMAND python3 ${_gate} ${_gate_args} --no-timing --case kong_grid --case mnist_pixels)
  set_tests_properties(perf_gate_passes_below_threshold PROPERTIES
    ENVIRONMENT SHOAL_GATE_INJECT_SLOWDOWN=1.02)
  # Learner cases: the world model's rollout and plan, whose rounds recompute the same result
  # (so only the count can fail). Their drivers inject whole rounds: 1.25x is one extra of 4.
  add_test(NAME perf_gate_fails_on_injected_learner_slowdown
    COMMAND python3 ${_gate} ${_gate_args} --no-timing --expect-fail --case wm_rollout --case wm_plan)
  set_tests_properties(perf_gate_fails_on_injected_learner_slowdown PROPERTIES
    ENVIRONMENT SHOAL_GATE_INJECT_SLOWDOWN=1.25)
  add_test(NAME perf_gate_comparator COMMAND python3 ${_gate} --self-test)
  # The timeouts only catch a hung driver: counts do not depend on time. The repeat check counts
  # every case twice, so it gets twice the others' limit, with room for a loaded machine (beside a
  # training run it took over 600 s).
  set_tests_properties(perf_gate_fails_on_injected_slowdown perf_gate_passes_below_threshold
    perf_gate_fails_on_injected_learner_slowdown PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
  set_tests_properties(perf_gate_repeat_stable PROPERTIES TIMEOUT 1800 RUN_SERIAL TRUE)
endif()
