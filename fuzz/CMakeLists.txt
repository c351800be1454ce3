# libFuzzer targets (preset `fuzz`: clang, ASan + UBSan). Libraries are compiled with
# -fsanitize=fuzzer-no-link (coverage only) by the preset; each target executable links
# libFuzzer's main with -fsanitize=fuzzer.
#
# revisit_add_fuzzer(NAME SOURCES a.cpp ... [LIBS x ...] [CORPUS dir] [RUNS n] [MAX_TIME s])
#   Builds fuzzer NAME and adds the ctest `NAME_smoke`: a bounded run (at most RUNS inputs and
#   MAX_TIME seconds, seed 1) starting from the seed corpus CORPUS (default fuzz/corpus/NAME/).
#   A crash, leak, sanitizer report or timeout fails the test. The seed corpus is only read; new
#   inputs go to a scratch folder in the build tree that is emptied before each run. Executions
#   of each run are written to <build>/fuzz-stats/NAME.txt.
#   For long runs: tools/fuzz-run [SECONDS_PER_TARGET] [NAME ...].
#
# Each target lives in fuzz/<dir>/ (its own CMakeLists.txt, picked up below).
set(REVISIT_FUZZ_RUNS 200000 CACHE STRING "Inputs per fuzz smoke run (upper bound)")
set(REVISIT_FUZZ_MAX_TIME 20 CACHE STRING "Seconds per fuzz smoke run (upper bound)")
add_custom_target(revisit_fuzzers)

function(revisit_add_fuzzer name)
  cmake_parse_arguments(ARG "" "CORPUS;RUNS;MAX_TIME" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_CORPUS)
    set(ARG_CORPUS ${PROJECT_SOURCE_DIR}/fuzz/corpus/${name})
  endif()
  if(NOT ARG_RUNS)
    set(ARG_RUNS ${REVISIT_FUZZ_RUNS})
  endif()
  if(NOT ARG_MAX_TIME)
    set(ARG_MAX_TIME ${REVISIT_FUZZ_MAX_TIME})
  endif()
  if(NOT IS_DIRECTORY ${ARG_CORPUS})
    message(FATAL_ERROR "revisit_add_fuzzer(${name}): seed corpus ${ARG_CORPUS} missing")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_link_libraries(${name} PRIVATE revisit::core revisit_tool_flags ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(revisit_fuzzers ${name})
  add_test(NAME ${name}_smoke
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}> -DNAME=${name}
                   -DCORPUS=${ARG_CORPUS} -DWORK=${CMAKE_BINARY_DIR}/fuzz-work/${name}
                   -DSTATS=${CMAKE_BINARY_DIR}/fuzz-stats/${name}.txt -DRUNS=${ARG_RUNS}
                   -DMAX_TIME=${ARG_MAX_TIME} -P ${PROJECT_SOURCE_DIR}/fuzz/smoke_run.cmake)
  # MAX_TIME bounds the fuzzing loop; the margin covers start-up and the corpus load.
  math(EXPR timeout "${ARG_MAX_TIME} + 60")
  set_tests_properties(${name}_smoke PROPERTIES TIMEOUT ${timeout} LABELS fuzz)
endfunction()

file(GLOB _fuzz_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_fuzz_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
