revisit_add_gtest(test_map SOURCES
  test_voxel_ray.cpp
  test_insert_reference.cpp
  test_presets.cpp
  test_sessions.cpp)
