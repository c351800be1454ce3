# Command-line flag parser fuzzer (ports/linux/cli, shared by every `revisit` command).
if(TARGET revisit_cli_support)
  revisit_add_fuzzer(fuzz_cli_flags SOURCES fuzz_cli_flags.cpp LIBS revisit_cli_support
                     MAX_TIME 10)
endif()
