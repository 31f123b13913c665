# Runs `fastfrenet evaluate` on the project's test scenario and checks summary.json and the per-problem files (the
# overtaking scenarios have their own tests: a run of theirs takes a minute in the sanitizer build).
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${CLI} evaluate ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --jobs 2 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fastfrenet evaluate failed: ${err}")
endif()
file(READ ${OUT}/summary.json json)
string(JSON n GET ${json} scenarios)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected 1 planning problem, got ${n}")
endif()
string(JSON reached GET ${json} by_status goal_reached)
string(JSON rate GET ${json} success_rate)
if(NOT reached EQUAL 1 OR NOT rate EQUAL 1)
  message(FATAL_ERROR "the test scenario's goal should be reached: ${json}")
endif()
string(JSON status GET ${json} results 0 status)
string(JSON median GET ${json} results 0 cycle_ms total median)
string(JSON final_step GET ${json} results 0 final_step)
if(NOT status STREQUAL "goal_reached" OR NOT median GREATER 0 OR final_step LESS 40 OR final_step GREATER 60)
  message(FATAL_ERROR "expected goal_reached inside the goal's window [40, 60] with a positive cycle time: "
          "${status} at step ${final_step}, median ${median} ms")
endif()
# The solution file: KS states of vehicle type 2 with a positive computation time (CommonRoad's reader rejects 0).
file(READ ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.solution.xml solution)
string(REGEX MATCH "computation_time=\"([^\"]*)\"" _ "${solution}")
set(computation_time "${CMAKE_MATCH_1}")
if(NOT solution MATCHES "benchmark_id=\"KS2:SM1:ZAM_FastFrenetTest-1_1_T-1:2020a\"" OR NOT computation_time GREATER 0)
  message(FATAL_ERROR "solution file without KS2 benchmark id or positive computation_time: ${solution}")
endif()
file(STRINGS ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.cycles.csv csv_lines)
list(LENGTH csv_lines csv_rows)
if(NOT csv_rows GREATER 10)
  message(FATAL_ERROR "the per-cycle CSV should have a header and a row per cycle: ${csv_rows} lines")
endif()
if(NOT EXISTS ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.json OR NOT EXISTS ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.solution.xml)
  message(FATAL_ERROR "missing per-problem result or solution file in ${OUT}")
endif()
# The same folder again with perfect tracking (which writes no solution file): the first run's solution file must
# not stay beside the new result (CommonRoad's check would judge it as this run's).
file(WRITE ${OUT}-perfect.yaml "behaviour:\n  tracking: perfect\n")
execute_process(COMMAND ${CLI} evaluate ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --out ${OUT} --config ${OUT}-perfect.yaml
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.json)
  message(FATAL_ERROR "fastfrenet evaluate with perfect tracking failed: ${err}")
endif()
if(EXISTS ${OUT}/ZAM_FastFrenetTest-1_1_T-1-30.solution.xml)
  message(FATAL_ERROR "a solution file of the earlier run stayed in ${OUT}")
endif()
# plan --render: a PNG per cycle and the GIF.
file(REMOVE_RECURSE ${OUT}-render)
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --render ${OUT}-render --png-every 10
                RESULT_VARIABLE rc OUTPUT_VARIABLE plan_out ERROR_VARIABLE err)
string(JSON plan_status GET ${plan_out} status)
if(NOT rc EQUAL 0 OR NOT plan_status STREQUAL "goal_reached")
  message(FATAL_ERROR "fastfrenet plan --render failed: ${plan_out} ${err}")
endif()
if(NOT EXISTS ${OUT}-render/ZAM_FastFrenetTest-1_1_T-1-30.gif OR NOT EXISTS ${OUT}-render/ZAM_FastFrenetTest-1_1_T-1-30/step_00010.png)
  message(FATAL_ERROR "plan --render wrote no GIF or PNG")
endif()
file(READ ${OUT}-render/ZAM_FastFrenetTest-1_1_T-1-30.gif gif_head LIMIT 6)
if(NOT gif_head MATCHES "^GIF89a")
  message(FATAL_ERROR "not a GIF89a file: ${gif_head}")
endif()
# plan --profile: the stages per cycle; evaluate writes summary.png.
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --profile ${OUT}-profile.png
                RESULT_VARIABLE rc_pr OUTPUT_QUIET ERROR_VARIABLE err_pr)
foreach(png ${OUT}-profile.png ${OUT}/summary.png)
  if(NOT EXISTS ${png})
    message(FATAL_ERROR "no ${png}: ${rc_pr} ${err_pr}")
  endif()
  file(READ ${png} png_head LIMIT 4 HEX)
  if(NOT png_head STREQUAL "89504e47")
    message(FATAL_ERROR "${png} is not a PNG")
  endif()
endforeach()
# fastfrenet summary: the table and summary.png read back from summary.json; with CommonRoad's verdicts merged
# (as scripts/check-solutions --merge writes them) it counts the valid ones per status and of the reachable.
execute_process(COMMAND ${CLI} summary ${OUT} RESULT_VARIABLE rc_s OUTPUT_VARIABLE out_s ERROR_VARIABLE err_s)
if(NOT rc_s EQUAL 0 OR NOT out_s MATCHES "\\| goal_reached \\| 1 \\| 100.0 % \\|\n" OR out_s MATCHES "CommonRoad-valid")
  message(FATAL_ERROR "fastfrenet summary of the run: ${rc_s} ${out_s} ${err_s}")
endif()
file(REMOVE_RECURSE ${OUT}-merged)
file(MAKE_DIRECTORY ${OUT}-merged)
file(WRITE ${OUT}-merged/summary.json [=[{"results": [
  {"status": "goal_reached", "scenario_side": false, "official": {"valid": true, "check": "valid"}},
  {"status": "goal_reached", "scenario_side": false, "official": {"valid": false, "check": "goal"}},
  {"status": "collision", "scenario_side": true, "official": {"valid": false, "check": "no_solution"}},
  {"status": "off_road", "scenario_side": false, "official": {"valid": false, "check": "no_solution"}}]}]=])
execute_process(COMMAND ${CLI} summary ${OUT}-merged RESULT_VARIABLE rc_m OUTPUT_VARIABLE out_m ERROR_VARIABLE err_m)
if(NOT rc_m EQUAL 0 OR NOT out_m MATCHES "\\| goal_reached \\| 2 \\| 50.0 % \\| 1 \\|"
   OR NOT out_m MATCHES "\\| collision \\| 1 \\| 25.0 % \\| 0 \\|"
   OR NOT out_m MATCHES "CommonRoad-valid solutions: 1 of the 3 reachable = 33.3 %"
   OR NOT out_m MATCHES "success \\(goal region reached\\): 2 of 4 = 50.0 %; of the 3 reachable: 66.7 %"
   OR NOT EXISTS ${OUT}-merged/summary.png)
  message(FATAL_ERROR "fastfrenet summary with CommonRoad's verdicts: ${rc_m} ${out_m} ${err_m}")
endif()
foreach(bad "{\"results\": [{\"status\": \"goal_reached\"" "{\"results\": [{\"stat\": 1}]}"
            "{\"results\": [{\"status\": \"a\", \"official\": {\"valid\": true}}, {\"status\": \"b\"}]}")
  file(WRITE ${OUT}-merged/summary.json "${bad}")
  execute_process(COMMAND ${CLI} summary ${OUT}-merged RESULT_VARIABLE rc_b OUTPUT_QUIET ERROR_VARIABLE err_b)
  if(NOT rc_b EQUAL 1 OR NOT err_b MATCHES "summary.json")
    message(FATAL_ERROR "fastfrenet summary of a malformed summary.json (${bad}) must fail naming it: ${rc_b} ${err_b}")
  endif()
endforeach()
execute_process(COMMAND ${CLI} summary ${OUT}-missing RESULT_VARIABLE rc_n OUTPUT_QUIET ERROR_VARIABLE err_n)
if(NOT rc_n EQUAL 1 OR NOT err_n MATCHES "cannot read .*summary.json")
  message(FATAL_ERROR "fastfrenet summary of a folder without summary.json: ${rc_n} ${err_n}")
endif()
# plan --overview: a PNG of the whole run.
file(REMOVE ${OUT}-overview.png)
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --overview ${OUT}-overview.png
                RESULT_VARIABLE rc_o OUTPUT_QUIET ERROR_VARIABLE err_o)
if(NOT rc_o EQUAL 0 OR NOT EXISTS ${OUT}-overview.png)
  message(FATAL_ERROR "plan --overview wrote no picture: ${rc_o} ${err_o}")
endif()
file(READ ${OUT}-overview.png png_head LIMIT 4 HEX)
if(NOT png_head STREQUAL "89504e47")
  message(FATAL_ERROR "plan --overview: not a PNG (${png_head})")
endif()
# A benchmark id that climbs out of the render folder ("../../x") is sanitised: everything stays inside --render.
file(READ ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml test_xml)
string(REPLACE "benchmarkID=\"ZAM_FastFrenetTest-1_1_T-1\"" "benchmarkID=\"../../escaped\"" hostile_xml "${test_xml}")
if(hostile_xml STREQUAL test_xml)
  message(FATAL_ERROR "the hostile benchmark id was not set")
endif()
file(REMOVE_RECURSE ${OUT}-hostile ${OUT}-hostile-render)
file(WRITE ${OUT}-hostile/nested/hostile.xml "${hostile_xml}")
execute_process(COMMAND ${CLI} plan ${OUT}-hostile/nested/hostile.xml --render ${OUT}-hostile-render/a/b --png-every 0
                RESULT_VARIABLE rc_h OUTPUT_VARIABLE out_h ERROR_VARIABLE err_h)
file(GLOB_RECURSE escaped_files ${OUT}-hostile/* ${OUT}-hostile-render/a/*)
if(NOT rc_h EQUAL 0 OR EXISTS ${OUT}-hostile-render/escaped-30.gif OR EXISTS ${OUT}-hostile-render/escaped-30
   OR NOT EXISTS ${OUT}-hostile-render/a/b/_.._escaped-30.gif)
  message(FATAL_ERROR "a benchmark id must not name a path outside --render: rc ${rc_h} ${err_h}; files: ${escaped_files}")
endif()
# agents: the multi-agent simulation (the test scenario has one planning problem and no recorded drive that can
# be an agent); an obstacle that cannot be an agent is an error naming it.
file(REMOVE_RECURSE ${OUT}-agents)
execute_process(COMMAND ${CLI} agents ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --jobs 2 --render ${OUT}-agents
                RESULT_VARIABLE rc6 OUTPUT_VARIABLE agents_out ERROR_VARIABLE err6)
if(NOT EXISTS ${OUT}-agents/ZAM_FastFrenetTest-1_1_T-1-agents.gif)
  message(FATAL_ERROR "agents --render wrote no GIF")
endif()
string(REGEX MATCH "{\"scenario\"[^\n]*" totals "${agents_out}")
if(NOT rc6 EQUAL 0 OR totals STREQUAL "")
  message(FATAL_ERROR "fastfrenet agents failed: ${agents_out} ${err6}")
endif()
string(JSON n_agents GET ${totals} agents)
string(JSON n_reached GET ${totals} reached)
if(NOT n_agents EQUAL 1 OR NOT n_reached EQUAL 1)
  message(FATAL_ERROR "agents: expected the ego as the one agent, reaching its goal: ${totals}")
endif()
execute_process(COMMAND ${CLI} agents ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --obstacles 22
                RESULT_VARIABLE rc7 OUTPUT_QUIET ERROR_VARIABLE err7)
if(NOT rc7 EQUAL 1 OR NOT err7 MATCHES "obstacle 22")
  message(FATAL_ERROR "agents --obstacles with a pedestrian must fail naming it: rc ${rc7}: ${err7}")
endif()
# Bad command lines are errors with a message.
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --no-such-option RESULT_VARIABLE rc3 OUTPUT_QUIET ERROR_VARIABLE err3)
if(rc3 EQUAL 0 OR NOT err3 MATCHES "no-such-option")
  message(FATAL_ERROR "an unknown option must be an error naming it: ${err3}")
endif()
# An output folder that cannot be created is an error with a message.
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --render /proc/no-such-place
                RESULT_VARIABLE rc5 OUTPUT_QUIET ERROR_VARIABLE err5)
if(NOT rc5 EQUAL 1 OR NOT err5 MATCHES "cannot create")
  message(FATAL_ERROR "--render into an impossible folder must fail with a message: rc ${rc5}: ${err5}")
endif()
# --gpu without a device (or without a CUDA build) is an error that says why, not a crash.
execute_process(COMMAND ${CLI} plan ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml --gpu RESULT_VARIABLE rc4 OUTPUT_QUIET ERROR_VARIABLE err4)
if(rc4 EQUAL 0)
  message(STATUS "a CUDA device is present: plan --gpu ran")
elseif(NOT err4 MATCHES "--gpu: ")
  message(FATAL_ERROR "plan --gpu without a device must say why: ${err4}")
endif()
execute_process(COMMAND ${CLI} evaluate /nonexistent --out ${OUT} RESULT_VARIABLE rc2 OUTPUT_QUIET ERROR_QUIET)
if(rc2 EQUAL 0)
  message(FATAL_ERROR "a missing input must be an error")
endif()
