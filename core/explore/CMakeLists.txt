# Sources of core/explore: target_sources(revisit_core PRIVATE ...) here.
target_sources(revisit_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/gain.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gain_ray_walk.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/gain_term_grid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/explorer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/revisit_view.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/session_controller.cpp)
