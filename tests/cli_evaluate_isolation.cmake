# `fastfrenet evaluate` over a folder that mixes a valid scenario, one whose simulation throws (a static obstacle
# polygon of three identical points, which the reader accepts) and an unreadable file: the valid problem is
# evaluated, the others are named with their reasons, summary.json is complete and the exit status is 0.
file(REMOVE_RECURSE ${OUT} ${OUT}-in)
file(MAKE_DIRECTORY ${OUT}-in)
file(READ ${SCENARIOS}/ZAM_FastFrenetTest-1_1_T-1.xml good)
file(WRITE ${OUT}-in/good.xml "${good}")
string(REPLACE "<staticObstacle id=\"20\">" "<staticObstacle id=\"77\">
    <type>parkedVehicle</type>
    <shape><polygon><point><x>1</x><y>1</y></point><point><x>1</x><y>1</y></point><point><x>1</x><y>1</y></point></polygon></shape>
    <initialState><position><point><x>30</x><y>-5</y></point></position><orientation><exact>0</exact></orientation>
      <time><exact>0</exact></time></initialState>
  </staticObstacle>
  <staticObstacle id=\"20\">" bad "${good}")
file(WRITE ${OUT}-in/bad.xml "${bad}")
file(WRITE ${OUT}-in/junk.xml "<commonRoad this is not xml")
execute_process(COMMAND ${CLI} evaluate ${OUT}-in --jobs 2 --out ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/summary.json)
  message(FATAL_ERROR "evaluate must complete the batch and write summary.json: rc ${rc}\n${out}\n${err}")
endif()
file(READ ${OUT}/summary.json json)
string(JSON n GET ${json} scenarios)
string(JSON unreadable LENGTH ${json} unreadable)
if(NOT n EQUAL 2 OR NOT unreadable EQUAL 1)
  message(FATAL_ERROR "expected 2 planning problems and 1 unreadable file: ${json}")
endif()
string(JSON results LENGTH ${json} results)
if(NOT results EQUAL 2)
  message(FATAL_ERROR "expected a result for each of the 2 problems: ${json}")
endif()
foreach(i RANGE 0 1)
  string(JSON file GET ${json} results ${i} file)
  string(JSON status GET ${json} results ${i} status)
  string(JSON message GET ${json} results ${i} message)
  if(file STREQUAL "good.xml" AND NOT status STREQUAL "goal_reached")
    message(FATAL_ERROR "the valid scenario must be evaluated to its goal: ${status} ${message}")
  endif()
  if(file STREQUAL "bad.xml" AND (NOT status STREQUAL "error" OR NOT message MATCHES "distinct vertices"))
    message(FATAL_ERROR "the failing task must end with status error and its reason: ${status} ${message}")
  endif()
endforeach()
if(NOT err MATCHES "bad.xml")
  message(FATAL_ERROR "the failing task must be named on stderr: ${err}")
endif()
