# Planner fuzzer (see fuzz/README.md).
revisit_add_fuzzer(fuzz_planner SOURCES fuzz_planner.cpp MAX_TIME 20)
target_compile_options(fuzz_planner PRIVATE -fno-sanitize=vptr)
