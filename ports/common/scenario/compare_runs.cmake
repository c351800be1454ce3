# The scenario equality test (issue 7): runs the scenario natively (single-precision libccd, as
# on the targets), under qemu-aarch64 and as Cortex-M7 firmware in qemu-system-arm, and
# requires byte-identical "scenario", "replan" and "session" lines (map digests, chosen poses as
# float bit patterns, planner counters). The native run against Debian's double-precision
# libccd is reported for information only. Outputs are kept in OUT.
# cmake -DHOST= -DHOST_DEBIAN_CCD= -DAARCH64= -DFIRMWARE= -DOUT= -P compare_runs.cmake
file(MAKE_DIRECTORY ${OUT})

function(run_scenario name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err
                  TIMEOUT 240)
  file(WRITE ${OUT}/${name}.txt "${out}${err}")
  if(NOT status STREQUAL "0")
    message(FATAL_ERROR "${name} run failed (status '${status}'):\n${out}${err}")
  endif()
  # Keep only the compared lines (the firmware adds cost lines, QEMU may add its own).
  string(REGEX MATCHALL "(scenario|replan|session) [^\n]*" lines "${out}${err}")
  list(LENGTH lines count)
  if(count LESS 5)
    message(FATAL_ERROR "${name}: only ${count} result lines:\n${out}${err}")
  endif()
  list(JOIN lines "\n" joined)
  file(WRITE ${OUT}/${name}.lines "${joined}\n")
  set(${name}_lines "${joined}" PARENT_SCOPE)
  message("${name}: ${count} result lines")
endfunction()

run_scenario(host ${HOST})
run_scenario(aarch64 qemu-aarch64 -L /usr/aarch64-linux-gnu ${AARCH64})
run_scenario(firmware qemu-system-arm -M mps2-an500 -nographic
             -semihosting-config enable=on,target=native -kernel ${FIRMWARE})
run_scenario(host_debian_ccd ${HOST_DEBIAN_CCD})

message("${firmware_lines}")
set(failed FALSE)
foreach(other host aarch64)
  if(NOT "${${other}_lines}" STREQUAL "${firmware_lines}")
    message("MISMATCH: ${other} differs from the firmware (diff ${OUT}/${other}.lines ${OUT}/firmware.lines)")
    set(failed TRUE)
  else()
    message("${other} == firmware")
  endif()
endforeach()
if("${host_debian_ccd_lines}" STREQUAL "${firmware_lines}")
  message("info: the host build on Debian's double-precision libccd also matches")
else()
  message("info: the host build on Debian's double-precision libccd differs (expected possible)")
endif()
if(failed)
  message(FATAL_ERROR "scenario results differ between platforms")
endif()
