# Map fuzzers: file loading and scan insertion (see fuzz/README.md).
revisit_add_fuzzer(fuzz_map_load SOURCES fuzz_map_load.cpp MAX_TIME 20)
revisit_add_fuzzer(fuzz_insert SOURCES fuzz_insert.cpp MAX_TIME 25)
# Writes the seed corpora of the map fuzzers (run once; the seeds are committed).
add_executable(fuzz_make_map_seeds make_map_seeds.cpp)
target_link_libraries(fuzz_make_map_seeds PRIVATE revisit::core revisit_tool_flags)
# The core is built without RTTI: UBSan's vptr check cannot see its types.
foreach(t fuzz_map_load fuzz_insert fuzz_make_map_seeds)
  target_compile_options(${t} PRIVATE -fno-sanitize=vptr)
endforeach()
