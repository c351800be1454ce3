# Mission parameter file fuzzer (the host port's `revisit explore --config FILE`).
if(TARGET revisit_explore_port)
  revisit_add_fuzzer(fuzz_mission_config SOURCES fuzz_mission_config.cpp
                     LIBS revisit_explore_port MAX_TIME 15)
  target_compile_options(fuzz_mission_config PRIVATE -fno-sanitize=vptr)
endif()
