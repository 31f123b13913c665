# bench/ab-instructions on one build given as both A and B: the counts per cycle must agree (the warm-up is fixed,
# so the work is deterministic) and the table must name the kernel.
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${BENCH} ${BENCH} --top 3 -- --levels 0
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "bench/ab-instructions failed: ${rc} ${out} ${err}")
endif()
if(NOT out MATCHES "\\(([-+]0\\.0[0-9]) %\\)" OR out MATCHES "approximate")
  message(FATAL_ERROR "one build twice must count the same per cycle (within 0.1 %):\n${out}")
endif()
if(NOT out MATCHES "evaluate_groups")
  message(FATAL_ERROR "the per-function table must list the kernel:\n${out}")
endif()
