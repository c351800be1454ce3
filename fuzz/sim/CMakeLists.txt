# Simulator fuzzers (see fuzz/README.md).
revisit_add_fuzzer(fuzz_world_parse SOURCES fuzz_world_parse.cpp LIBS revisit::sim MAX_TIME 15)
target_compile_options(fuzz_world_parse PRIVATE -fno-sanitize=vptr)
