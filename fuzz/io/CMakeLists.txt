# Interop fuzzers (need the OctoMap-based io library of the host port; see fuzz/README.md).
if(TARGET revisit_octomap_io)
  revisit_add_fuzzer(fuzz_scan_graph SOURCES fuzz_scan_graph.cpp LIBS revisit_octomap_io
                     MAX_TIME 15)
  target_compile_options(fuzz_scan_graph PRIVATE -fno-sanitize=vptr)
endif()
