revisit_add_fuzzer(fuzz_common SOURCES fuzz_common.cpp)
