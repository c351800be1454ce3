# OctoMap interop for the host tools: scan graph reading (validated before liboctomap parses it),
# .bt and PLY export, voxel-set comparison, .rvm files at any path. Uses Debian's liboctomap; never linked into core.
find_package(octomap REQUIRED)

add_library(revisit_octomap_io STATIC
  scan_graph_format.cpp scan_graph_reader.cpp voxel_sets.cpp map_export.cpp map_file_io.cpp)
target_include_directories(revisit_octomap_io PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(revisit_octomap_io SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(revisit_octomap_io PUBLIC revisit::core ${OCTOMAP_LIBRARIES}
                                         PRIVATE revisit_tool_flags)
# Core is built without RTTI; UBSan's vptr check (host-asan, fuzz presets) would need DynamicMap's
# typeinfo in every caller. Harmless without sanitizers.
target_compile_options(revisit_octomap_io PUBLIC -fno-sanitize=vptr)
