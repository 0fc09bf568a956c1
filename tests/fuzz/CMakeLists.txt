# libFuzzer targets (docs/fuzzing.md), built by the fuzz preset: clang with ASan + UBSan, the
# libraries instrumented with -fsanitize=fuzzer-no-link, the targets linked with libFuzzer.
add_custom_target(shoal_fuzzers)
function(shoal_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} shoal_options)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(shoal_fuzzers ${name})
  # Every seed and every kept reproducer must still run clean (one pass, no fuzzing).
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME ${name}_replay COMMAND ${name} -runs=0 ${dirs})
endfunction()

shoal_add_fuzzer(fuzz_maze_map shoal_envs)
shoal_add_fuzzer(fuzz_kong_map shoal_envs)
shoal_add_fuzzer(fuzz_idx shoal_io)
shoal_add_fuzzer(fuzz_config shoal_envs)
# The checkpoint target computes the CRC-32 itself (zlib) to wrap bodies in a valid file.
find_package(ZLIB REQUIRED)
shoal_add_fuzzer(fuzz_checkpoint shoal_nn ZLIB::ZLIB)
