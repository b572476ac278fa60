# Runs one fuzz target for a short, bounded time (the ctest `fuzz` label):
#   cmake -DFUZZER=<exe> -DWORK=<dir> -DSEEDS=<dir|dir...> [-DDICT=<file>] -DSECONDS=<s>
#         -DMAX_LEN=<n> -P run_fuzzer.cmake
# The first corpus folder is WORK/corpus, emptied first (new inputs go there only); the seed
# folders are read after it and never written. Crashes land in WORK/artifacts/ and fail the test.
file(REMOVE_RECURSE "${WORK}/corpus" "${WORK}/artifacts")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/artifacts")
string(REPLACE "|" ";" _seeds "${SEEDS}")
set(_dirs "${WORK}/corpus")
foreach(d ${_seeds})
  if(IS_DIRECTORY "${d}")
    list(APPEND _dirs "${d}")
  else()
    message(STATUS "seed folder ${d} is absent: skipped")
  endif()
endforeach()
set(_args -max_total_time=${SECONDS} -max_len=${MAX_LEN} -timeout=20 -rss_limit_mb=2048
          -print_final_stats=1 -artifact_prefix=${WORK}/artifacts/)
if(DICT)
  list(APPEND _args -dict=${DICT})
endif()
execute_process(COMMAND "${FUZZER}" ${_args} ${_dirs} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(GLOB _found "${WORK}/artifacts/*")
  message(FATAL_ERROR "${FUZZER} failed (exit ${rc}); inputs: ${_found}")
endif()
