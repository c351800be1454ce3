revisit_add_gtest(test_map SOURCES
  test_voxel_ray.cpp)
