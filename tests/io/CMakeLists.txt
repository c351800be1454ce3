# Tests of the host tool: the CLI's flag parser and OctoMap interop (needs OctoMap, so only
# with the host port).
if(NOT REVISIT_BUILD_HOST_PORT)
  return()
endif()

revisit_add_gtest(test_cli_flags SOURCES test_flags.cpp test_progress.cpp LIBS revisit_cli_support)
revisit_add_gtest(test_octomap_io SOURCES test_scan_graph.cpp test_map_export.cpp
                  LIBS revisit_octomap_io)

if(TARGET revisit)
  revisit_add_gtest(test_cli_insert SOURCES test_cli_insert.cpp LIBS revisit_octomap_io)
  target_compile_definitions(test_cli_insert PRIVATE REVISIT_CLI_PATH="$<TARGET_FILE:revisit>"
                                                   REVISIT_PROJECT_VERSION="${PROJECT_VERSION}")
  add_dependencies(test_cli_insert revisit)
  revisit_add_gtest(test_cli_explore SOURCES test_cli_explore.cpp)
  target_compile_definitions(test_cli_explore PRIVATE REVISIT_CLI_PATH="$<TARGET_FILE:revisit>")
  add_dependencies(test_cli_explore revisit)
  revisit_add_gtest(test_cli_experiments SOURCES test_cli_experiments.cpp)
  target_compile_definitions(test_cli_experiments PRIVATE REVISIT_CLI_PATH="$<TARGET_FILE:revisit>")
  add_dependencies(test_cli_experiments revisit)
endif()
