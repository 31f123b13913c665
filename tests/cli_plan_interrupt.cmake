# SIGINT during `fastfrenet plan --render`: the run stops at the next cycle, the GIF is closed validly (it ends with
# the GIF trailer byte 0x3B and holds the frames rendered so far), the message says so, exit status 130.
file(REMOVE_RECURSE ${OUT})
file(WRITE ${OUT}-slow.yaml "sampling: {level: 5}\n")  # tens of ms per cycle: the run outlasts the signal
execute_process(COMMAND timeout --preserve-status -s INT 2 ${CLI} plan ${SCENARIOS}/ZAM_Overtaking-1_1_T-1.xml
                        --render ${OUT} --png-every 0 --config ${OUT}-slow.yaml
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
set(gif ${OUT}/ZAM_Overtaking-1_1_T-1-30.gif)
if(NOT rc EQUAL 130 OR NOT err MATCHES "interrupted after [0-9]+ cycles of problem 30.*holds [1-9][0-9]* frames")
  message(FATAL_ERROR "an interrupted plan --render must exit 130 naming the GIF: rc ${rc} ${err}")
endif()
file(SIZE ${gif} size)
math(EXPR last "${size} - 1")
file(READ ${gif} head LIMIT 6 HEX)
file(READ ${gif} trailer OFFSET ${last} HEX)
if(NOT head STREQUAL "474946383961" OR NOT trailer STREQUAL "3b")
  message(FATAL_ERROR "the interrupted run's GIF is not a finished GIF89a file (head ${head}, last byte ${trailer})")
endif()
