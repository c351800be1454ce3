# Code shared by the host and firmware ports (never included by core): stdio-free text lines
# and the cross-platform scenario of issue 7 (scenario/).
set(REVISIT_SCENARIO_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/scenario/box_world.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scenario/map_checksum.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/scenario/scenario.cpp)

# The scenario library on this build's own core (on the cross builds core already uses the
# single-precision libccd built from source).
add_library(revisit_scenario STATIC ${REVISIT_SCENARIO_SOURCES})
target_include_directories(revisit_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit_scenario PUBLIC revisit::core PRIVATE revisit_core_flags)

if(NOT REVISIT_BUILD_FIRMWARE)
  add_executable(scenario_runner scenario/scenario_main.cpp)
  target_link_libraries(scenario_runner PRIVATE revisit_scenario revisit_tool_flags)
endif()

# Host: a second core library against the single-precision libccd built from source, so that
# the host run of the scenario computes what the cross builds compute (Debian's libccd is
# double precision). Used only by the scenario equality test.
if(NOT CMAKE_CROSSCOMPILING AND NOT REVISIT_LIBCCD_FROM_SOURCE AND REVISIT_SCENARIO_EQUALITY_TEST)
  revisit_add_source_libccd(revisit_ccd_single)
  get_target_property(_core_sources revisit_core SOURCES)
  add_library(revisit_core_ccd_single STATIC ${_core_sources})
  target_include_directories(revisit_core_ccd_single PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(revisit_core_ccd_single PUBLIC revisit::eigen revisit_ccd_single
                                                PRIVATE revisit_core_flags)
  target_compile_options(revisit_core_ccd_single INTERFACE -ffp-contract=off)

  add_library(revisit_scenario_ccd_single STATIC ${REVISIT_SCENARIO_SOURCES})
  target_link_libraries(revisit_scenario_ccd_single PUBLIC revisit_core_ccd_single
                                                    PRIVATE revisit_core_flags)
  add_executable(scenario_runner_ccd_single scenario/scenario_main.cpp)
  target_link_libraries(scenario_runner_ccd_single PRIVATE revisit_scenario_ccd_single
                                                           revisit_tool_flags)

  # The same scenario from the same sources, cross-built in sub-builds of this tree (only core
  # and the scenario are compiled there): an aarch64 Linux program and the Cortex-M7 firmware.
  set(_sub ${CMAKE_BINARY_DIR}/scenario-cross)
  set(_common_args -G Ninja -DCMAKE_BUILD_TYPE=Release -DREVISIT_BUILD_TESTS=OFF
      -DREVISIT_BUILD_HOST_PORT=OFF -DREVISIT_BUILD_BENCH=OFF -DREVISIT_LIBCCD_FROM_SOURCE=ON
      -DREVISIT_LIBCCD_SOURCE_DIR=${REVISIT_LIBCCD_SOURCE_DIR})
  add_custom_command(OUTPUT ${_sub}/aarch64/CMakeCache.txt
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${_sub}/aarch64 ${_common_args}
            --toolchain ${PROJECT_SOURCE_DIR}/toolchains/aarch64-linux-gnu.cmake > ${_sub}/aarch64.log
    COMMENT "Configuring the aarch64 scenario sub-build")
  add_custom_command(OUTPUT ${_sub}/cortex-m7/CMakeCache.txt
    COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR} -B ${_sub}/cortex-m7 ${_common_args}
            -DREVISIT_BUILD_FIRMWARE=ON
            --toolchain ${PROJECT_SOURCE_DIR}/toolchains/arm-none-eabi-cortex-m7.cmake
            > ${_sub}/cortex-m7.log
    COMMENT "Configuring the Cortex-M7 scenario sub-build")
  # Always re-run (a no-op when up to date), so that core changes reach the cross binaries.
  add_custom_target(scenario_cross_builds ALL
    COMMAND ${CMAKE_COMMAND} --build ${_sub}/aarch64 --target scenario_runner -j 2
    COMMAND ${CMAKE_COMMAND} --build ${_sub}/cortex-m7 --target firmware_scenario -j 2
    DEPENDS ${_sub}/aarch64/CMakeCache.txt ${_sub}/cortex-m7/CMakeCache.txt
    COMMENT "Building the scenario for aarch64 and Cortex-M7")
  file(MAKE_DIRECTORY ${_sub})

  add_test(NAME scenario_same_answers_everywhere
    COMMAND ${CMAKE_COMMAND}
      -DHOST=$<TARGET_FILE:scenario_runner_ccd_single>
      -DHOST_DEBIAN_CCD=$<TARGET_FILE:scenario_runner>
      -DAARCH64=${_sub}/aarch64/ports/common/scenario_runner
      -DFIRMWARE=${_sub}/cortex-m7/ports/cortex-m/firmware_scenario.elf
      -DOUT=${CMAKE_BINARY_DIR}/scenario-equality
      -P ${CMAKE_CURRENT_SOURCE_DIR}/scenario/compare_runs.cmake)
  set_tests_properties(scenario_same_answers_everywhere PROPERTIES TIMEOUT 300)
endif()
