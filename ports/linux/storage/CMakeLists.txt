# revisit_file_storage: hal::Storage on a host directory (write NAME.tmp, fsync, rename).
# No OctoMap, so it builds for aarch64 too.
add_library(revisit_file_storage STATIC file_storage.cpp)
add_library(revisit::file_storage ALIAS revisit_file_storage)
target_link_libraries(revisit_file_storage PUBLIC revisit::hal PRIVATE revisit_tool_flags)
