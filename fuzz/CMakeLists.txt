# libFuzzer targets; each sub-list adds targets with revisit_add_fuzzer().
