# The `revisit` CLI. Commands are the command_*.cpp files in this folder (picked up by the glob;
# register each with one X(name) line in main.cpp). The support library (flags, progress, output
# log) is separate so that tests can link it.
add_library(revisit_cli_support STATIC flags.cpp command.cpp progress.cpp)
target_include_directories(revisit_cli_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit_cli_support PRIVATE revisit_tool_flags)
# Commands call core classes built without RTTI: UBSan's vptr check cannot link against them.
target_compile_options(revisit_cli_support PUBLIC -fno-sanitize=vptr)

file(GLOB REVISIT_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/command_*.cpp)
add_executable(revisit main.cpp ${REVISIT_CLI_COMMANDS})
target_compile_definitions(revisit PRIVATE REVISIT_VERSION="${PROJECT_VERSION}")
target_link_libraries(revisit PRIVATE revisit_cli_support revisit::core revisit_tool_flags)
target_link_libraries(revisit PRIVATE revisit_sim)
if(TARGET revisit_octomap_io)
  target_link_libraries(revisit PRIVATE revisit_octomap_io)
endif()
install(TARGETS revisit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
