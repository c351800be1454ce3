# revisit-bench-plan: Revisit's RRT* beside OMPL's RRTstar (Debian libompl-dev) on one problem.
find_package(ompl QUIET)
if(NOT ompl_FOUND AND NOT OMPL_FOUND)
  message(STATUS "bench/plan: skipped (OMPL not found)")
  return()
endif()
# OMPL_LIBRARIES also lists Boost's unversioned .so files, which Debian ships only with the
# -dev packages; libompl itself carries those dependencies, so link it alone.
find_library(REVISIT_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
add_executable(revisit-bench-plan bench_plan.cpp box_world.cpp)
target_include_directories(revisit-bench-plan PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(revisit-bench-plan SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(revisit-bench-plan PRIVATE revisit::core ${REVISIT_OMPL_LIBRARY}
                                                 revisit_tool_flags)

# The full bench takes a while; the test suite only proves it runs (few iterations, one seed).
if(REVISIT_BUILD_TESTS)
  add_test(NAME bench_plan_tiny COMMAND revisit-bench-plan --tiny)
  set_tests_properties(bench_plan_tiny PROPERTIES TIMEOUT 120)
endif()
