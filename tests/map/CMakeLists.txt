revisit_add_gtest(test_map SOURCES
  test_voxel_ray.cpp
  test_insert_reference.cpp
  test_presets.cpp
  test_sessions.cpp
  test_session_reference.cpp
  test_capacity.cpp
  test_bad_points.cpp
  test_no_allocation.cpp
  test_queries.cpp
  test_robustness.cpp
  test_local_grid.cpp)
