# revisit_sim: the simulated world, depth camera and kinematic drone, and the mapping
# experiment. No OctoMap, so it also builds for aarch64.
set(_worlds_dir ${PROJECT_SOURCE_DIR}/ports/linux/worlds)
file(GLOB _world_files CONFIGURE_DEPENDS ${_worlds_dir}/*.world)
set(_worlds_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_worlds_data.cpp)
add_custom_command(
  OUTPUT ${_worlds_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_worlds_cpp} -DWORLDS_DIR=${_worlds_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_worlds.cmake
  DEPENDS ${_world_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_worlds.cmake
  COMMENT "Embedding built-in worlds")

add_library(revisit_sim STATIC
  world.cpp
  world_parser.cpp
  builtin_worlds.cpp
  raycast.cpp
  depth_camera.cpp
  kinematic_drone.cpp
  mapping_experiment.cpp
  ${_worlds_cpp})
add_library(revisit::sim ALIAS revisit_sim)
target_link_libraries(revisit_sim PUBLIC revisit::core revisit::hal PRIVATE revisit_tool_flags)
