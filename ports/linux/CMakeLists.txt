# Host port: simulator (sim/, no OctoMap), OctoMap interop (io/), the `revisit` CLI (cli/).
# Each sub-folder owns its own list; sim/ and storage/ build for aarch64 too, io/ and cli/ need
# OctoMap.
foreach(dir sim storage io cli explore)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    if(dir STREQUAL "sim" OR dir STREQUAL "storage" OR REVISIT_BUILD_HOST_PORT)
      add_subdirectory(${dir})
    endif()
  endif()
endforeach()
