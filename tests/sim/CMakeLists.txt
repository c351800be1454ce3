revisit_add_gtest(test_sim
  SOURCES test_world_parser.cpp test_builtin_worlds.cpp test_raycast.cpp test_gaussian.cpp
          test_depth_camera.cpp test_dynamic_redraw.cpp test_kinematic_drone.cpp test_mapping_experiment.cpp
  LIBS revisit::sim)
