# The simulator's world-file parser on arbitrary bytes: it must report errors, never crash.
revisit_add_fuzzer(fuzz_world_parser SOURCES fuzz_world_parser.cpp LIBS revisit_sim)
