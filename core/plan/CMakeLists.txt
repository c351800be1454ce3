# Sources of core/plan: RRT* in a fixed arena with libccd collision checking.
target_sources(revisit_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/body_config.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/map_edge_checker.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node_grid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/node_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rrt_star.cpp)
