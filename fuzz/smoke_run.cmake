# One bounded libFuzzer smoke run (see revisit_add_fuzzer in CMakeLists.txt).
# cmake -DFUZZER= -DNAME= -DCORPUS= -DWORK= -DSTATS= -DRUNS= -DMAX_TIME= -P smoke_run.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
get_filename_component(stats_dir ${STATS} DIRECTORY)
file(MAKE_DIRECTORY ${stats_dir})
execute_process(
  COMMAND ${FUZZER} -seed=1 -runs=${RUNS} -max_total_time=${MAX_TIME} -timeout=10
          -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix=${WORK}/artifacts/
          ${WORK}/corpus ${CORPUS}
  RESULT_VARIABLE status
  OUTPUT_VARIABLE out
  ERROR_VARIABLE err)
string(REGEX MATCH "stat::number_of_executed_units: *([0-9]+)" _ "${err}")
set(executions "${CMAKE_MATCH_1}")
string(REGEX MATCH "stat::average_exec_per_sec: *([0-9]+)" _ "${err}")
set(per_second "${CMAKE_MATCH_1}")
file(WRITE ${STATS} "${NAME} executions=${executions} exec_per_s=${per_second} status=${status}\n")
message("${NAME}: ${executions} executions (${per_second}/s), exit status ${status}")
if(NOT status EQUAL 0)
  message("${err}")
  file(GLOB crashes ${WORK}/artifacts/*)
  message(FATAL_ERROR "${NAME}: fuzzer failed; reproducer(s): ${crashes}")
endif()
