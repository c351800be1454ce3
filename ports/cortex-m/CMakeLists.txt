# Firmware port for Cortex-M7 on QEMU mps2-an500: startup, linker script, semihosting.
#
# No heap: every image links with newlib's allocator entry points wrapped (--wrap=malloc makes
# each reference to malloc a reference to __wrap_malloc) and no __wrap_* is defined anywhere.
# Anything that can reach the allocator therefore fails to link with
# "undefined reference to `__wrap_malloc'" (or _malloc_r, ...). --gc-sections runs first, so
# unreachable library code (e.g. libccd's EPA polytope) does not count.
set(REVISIT_FIRMWARE_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld)
set(REVISIT_HEAP_SYMBOLS malloc free calloc realloc memalign aligned_alloc posix_memalign
    _malloc_r _free_r _calloc_r _realloc_r _memalign_r _sbrk _sbrk_r)

add_library(revisit_cortexm_runtime OBJECT startup.cpp semihosting.cpp runtime_no_heap.cpp)
target_include_directories(revisit_cortexm_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit_cortexm_runtime PRIVATE revisit_core_flags)

# The HAL over semihosting (Log, Clock, Storage) and the SysTick instruction counter.
add_library(revisit_cortexm_hal STATIC semihosting_hal.cpp instruction_counter.cpp)
target_link_libraries(revisit_cortexm_hal PUBLIC revisit::hal PRIVATE revisit_core_flags)

# revisit_add_firmware(NAME SOURCES a.cpp ... [LIBS x ...] [NO_TEST] [EXCLUDE_FROM_ALL] [NO_CORE]
#                      [TIMEOUT s])
# An ELF for mps2-an500 plus (unless NO_TEST) a ctest that boots it in QEMU; the firmware's
# exit status (semihosting SYS_EXIT_EXTENDED) is the test result.
function(revisit_add_firmware name)
  cmake_parse_arguments(ARG "NO_TEST;EXCLUDE_FROM_ALL;NO_CORE" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  # Semihosting file paths are relative to QEMU's working directory: one scratch folder each.
  set(workdir ${CMAKE_CURRENT_BINARY_DIR}/run-${name})
  if(ARG_EXCLUDE_FROM_ALL)
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  else()
    add_executable(${name} ${ARG_SOURCES})
  endif()
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${REVISIT_FIRMWARE_LINKER_SCRIPT})
  target_link_libraries(${name} PRIVATE revisit_cortexm_runtime revisit_core_flags ${ARG_LIBS})
  if(NOT ARG_NO_CORE)
    target_link_libraries(${name} PRIVATE revisit::core)
  endif()
  list(TRANSFORM REVISIT_HEAP_SYMBOLS PREPEND "-Wl,--wrap=" OUTPUT_VARIABLE wraps)
  target_link_options(${name} PRIVATE -nostartfiles -T${REVISIT_FIRMWARE_LINKER_SCRIPT}
                      -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map ${wraps})
  if(NOT ARG_NO_TEST)
    if(NOT ARG_TIMEOUT)
      set(ARG_TIMEOUT 60)
    endif()
    file(MAKE_DIRECTORY ${workdir})
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${workdir})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

revisit_add_firmware(firmware_smoke SOURCES firmware_smoke.cpp)
revisit_add_firmware(firmware_hal SOURCES firmware_hal.cpp LIBS revisit_cortexm_hal)
revisit_add_firmware(firmware_scenario SOURCES firmware_scenario.cpp
                     LIBS revisit_scenario revisit_cortexm_hal TIMEOUT 300)

# Negative controls for the no-heap link: images that do allocate must fail to link, with the
# wrapper named in the error. Built by ctest (not by `all`), one at a time in this build tree.
foreach(control malloc new)
  # NO_CORE: the test builds only this image and the runtime, never a half-edited core.
  revisit_add_firmware(heap_control_${control} SOURCES heap_control_${control}.cpp NO_TEST
                       EXCLUDE_FROM_ALL NO_CORE)
  add_test(NAME firmware_heap_control_${control}_fails_to_link
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target heap_control_${control})
  set_tests_properties(firmware_heap_control_${control}_fails_to_link PROPERTIES
    PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_(malloc|_malloc_r)'"
    RESOURCE_LOCK build_tree TIMEOUT 120)
endforeach()

# Controls for the harness itself: a non-zero exit status and a fault must reach ctest.
revisit_add_firmware(control_exit_status SOURCES control_exit_status.cpp NO_TEST)
revisit_add_firmware(control_fault SOURCES control_fault.cpp NO_TEST)
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "|" _emulator)  # ";" does not survive add_test
add_test(NAME firmware_control_exit_status_reaches_ctest
         COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${_emulator}" -DELF=$<TARGET_FILE:control_exit_status>
                 -DEXPECT_STATUS=7 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_run.cmake)
add_test(NAME firmware_control_fault_is_reported
         COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${_emulator}" -DELF=$<TARGET_FILE:control_fault>
                 -DEXPECT_STATUS=3 "-DEXPECT_OUTPUT=FAULT UsageFault .*cfsr=02000000"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_run.cmake)

# Footprint and cost report (issue 7): sizes of core, libccd and the scenario as linked into
# firmware_scenario, the largest symbols, and instructions per inserted point and per replan
# under qemu-system-arm -icount shift=0 (checked against control_icount's known loop).
# Written to <build>/footprint-report.txt.
revisit_add_firmware(control_icount SOURCES control_icount.cpp LIBS revisit_cortexm_hal NO_TEST)
add_test(NAME firmware_footprint_report
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/footprint_report.sh
                 $<TARGET_FILE:firmware_scenario> $<TARGET_FILE:control_icount>
                 ${CMAKE_BINARY_DIR}/footprint-report.txt ${CMAKE_BINARY_DIR})
set_tests_properties(firmware_footprint_report PROPERTIES TIMEOUT 600)
