# Runs a libFuzzer binary for a bounded time on the committed seed corpus.
#   cmake -DFUZZER=bin -DSECONDS=60 -DCORPUS=work_dir -DSEEDS="dir1;dir2" -DDICT=file -P run_fuzzer.cmake
# New inputs go to CORPUS (in the build tree); the seed folders are only read.
file(MAKE_DIRECTORY ${CORPUS} ${CORPUS}/../artifacts)
execute_process(COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048 -max_len=65536
                        -dict=${DICT} -artifact_prefix=${CORPUS}/../artifacts/ -print_final_stats=1
                        ${CORPUS} ${SEEDS}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (exit code ${rc}); the input is in ${CORPUS}/../artifacts")
endif()
