# revisit-bench-explore: one replan at the thesis configuration (last line: JSON).
if(NOT TARGET revisit_explore_port)
  message(STATUS "bench/explore: skipped (needs the host port)")
  return()
endif()
add_executable(revisit-bench-explore bench_explore.cpp)
target_link_libraries(revisit-bench-explore PRIVATE revisit_explore_port revisit::sim
                      revisit::core revisit_tool_flags)
if(REVISIT_BUILD_TESTS)
  add_test(NAME bench_explore_tiny COMMAND revisit-bench-explore --tiny)
  set_tests_properties(bench_explore_tiny PROPERTIES TIMEOUT 120)
endif()
