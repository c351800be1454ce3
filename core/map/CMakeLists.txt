# Sources of core/map: target_sources(revisit_core PRIVATE ...) here.
target_sources(revisit_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/block_index.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/dynamic_map.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/hashed_ray_trace.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/local_grid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/local_grid_simd.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/map_file.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/occupancy_params.cpp)
