revisit_add_gtest(test_explore SOURCES test_gain.cpp test_gain_term_grid.cpp test_explorer.cpp
                  test_session.cpp test_revisit_view.cpp
                  LIBS revisit::hal)
if(TARGET revisit_explore_port)
  revisit_add_gtest(test_explore_mission SOURCES test_mission.cpp test_metrics.cpp
                    test_mission_config.cpp LIBS revisit_explore_port)
  target_compile_definitions(test_explore_mission PRIVATE
    REVISIT_THESIS_CFG="${PROJECT_SOURCE_DIR}/ports/linux/config/thesis.cfg")
endif()
