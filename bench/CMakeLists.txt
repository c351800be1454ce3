# Benchmarks: Revisit beside its Debian peers (OctoMap, OMPL) in the same run.
foreach(dir map plan explore)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
