# revisit-bench-map: Revisit vs OctoMap on the shared workloads (../shared/bench/README.md),
# and revisit-gbench-map: a Google Benchmark of insert_scan on a synthetic scan.
if(NOT TARGET revisit_octomap_io OR NOT TARGET revisit_cli_support)
  message(STATUS "bench/map: skipped (needs the host port: REVISIT_BUILD_HOST_PORT=ON)")
  return()
endif()

# The workload generator is the shared scangen.cpp, which sits beside the repository (in CI a
# copy of shared/ is placed beside the clone).
find_package(octomap REQUIRED)
set(REVISIT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "the shared/ folder holding bench/scangen.cpp")
get_filename_component(_scangen_src "${REVISIT_SHARED_DIR}/bench/scangen.cpp" ABSOLUTE)
set(_workload_dir "${CMAKE_BINARY_DIR}/bench-workloads")
if(EXISTS "${_scangen_src}")
  add_executable(revisit-scangen "${_scangen_src}")
  # Built as the README says (g++ -O2): the workload md5s depend on it.
  target_compile_options(revisit-scangen PRIVATE -O2 -w)
  target_include_directories(revisit-scangen SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(revisit-scangen PRIVATE ${OCTOMAP_LIBRARIES})
  set(_scangen "$<TARGET_FILE:revisit-scangen>")
else()
  message(WARNING "bench/map: ${_scangen_src} not found; revisit-bench-map will not be able to "
                  "generate the shared workloads (put a copy of shared/ beside the repository "
                  "or set REVISIT_SHARED_DIR)")
  set(_scangen "")
endif()

add_executable(revisit-bench-map bench_map.cpp workloads.cpp)
target_include_directories(revisit-bench-map PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit-bench-map PRIVATE revisit_octomap_io revisit_cli_support
                                                revisit_tool_flags)
target_compile_definitions(revisit-bench-map PRIVATE
  REVISIT_SCANGEN="${_scangen}" REVISIT_SCANGEN_SOURCE="${_scangen_src}"
  REVISIT_WORKLOAD_DIR="${_workload_dir}")
if(TARGET revisit-scangen)
  add_dependencies(revisit-bench-map revisit-scangen)
endif()

find_package(benchmark REQUIRED)
add_executable(revisit-gbench-map gbench_map.cpp)
target_link_libraries(revisit-gbench-map PRIVATE revisit::core benchmark::benchmark
                                                 revisit_tool_flags)

# The full bench takes minutes; the test suite only proves the pipeline runs end to end on a
# 2-scan synthetic graph (both libraries, Jaccard, the JSON line).
if(REVISIT_BUILD_TESTS)
  add_test(NAME bench_map_synthetic
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:revisit-bench-map>
                   "-DARGS=--synthetic;--workloads-dir;${CMAKE_CURRENT_BINARY_DIR}/smoke"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.cmake)
  set_tests_properties(bench_map_synthetic PROPERTIES TIMEOUT 120)
endif()
