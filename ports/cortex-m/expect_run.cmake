# cmake -DEMULATOR=<a|b|c> -DELF=<file> -DEXPECT_STATUS=<n> [-DEXPECT_OUTPUT=<regex>] -P expect_run.cmake
# Runs a firmware image and passes only if it ends with exactly the expected status (and prints
# the expected text): the controls prove that statuses and faults reach ctest.
string(REPLACE "|" ";" emulator "${EMULATOR}")
execute_process(COMMAND ${emulator} ${ELF} RESULT_VARIABLE status OUTPUT_VARIABLE out
                ERROR_VARIABLE err TIMEOUT 30)
message("${out}${err}")
if(NOT status STREQUAL "${EXPECT_STATUS}")
  message(FATAL_ERROR "expected exit status ${EXPECT_STATUS}, got '${status}'")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT "${out}${err}" MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "output does not match '${EXPECT_OUTPUT}'")
endif()
