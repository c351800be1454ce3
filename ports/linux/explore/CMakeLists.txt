# revisit_explore_port: the simulated exploration mission (runner, metrics, reports) behind
# `revisit explore` and `revisit experiments`. Pictures are drawn by plot_explore.py.
add_library(revisit_explore_port STATIC
  mission_config.cpp
  mission.cpp
  metrics.cpp
  report.cpp
  experiments_report.cpp)
target_include_directories(revisit_explore_port PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit_explore_port PUBLIC revisit::core revisit::hal revisit::sim
                      revisit_cli_support PRIVATE revisit_tool_flags)
target_compile_definitions(revisit_explore_port PRIVATE
  REVISIT_EXPLORE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_explore.py")

# The `revisit` CLI (ports/linux/cli) links the mission for `revisit explore` / `experiments`.
if(TARGET revisit)
  target_link_libraries(revisit PRIVATE revisit_explore_port)
endif()
