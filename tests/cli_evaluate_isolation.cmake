# `fastfrenet evaluate` over a folder that mixes a valid scenario, one with a static obstacle polygon of three
# identical points (the simulation once threw on it inside the batch; the reader now rejects it, naming the
# polygon) and an unreadable file: the valid problem is evaluated, the others are named with their reasons,
# summary.json is complete and the exit status is 0.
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
if(NOT n EQUAL 1 OR NOT unreadable EQUAL 2)
  message(FATAL_ERROR "expected 1 planning problem and 2 unreadable files: ${json}")
endif()
foreach(i RANGE 0 1)
  string(JSON file GET ${json} unreadable ${i} file)
  string(JSON error GET ${json} unreadable ${i} error)
  if(file MATCHES "bad.xml$" AND NOT error MATCHES "line [0-9]+: <polygon> a polygon needs 3 distinct points that enclose an area")
    message(FATAL_ERROR "the degenerate polygon must be named with its line: ${error}")
  endif()
  if(file MATCHES "junk.xml$" AND NOT error MATCHES "malformed XML")
    message(FATAL_ERROR "the junk file must be named as malformed: ${error}")
  endif()
endforeach()
string(JSON file GET ${json} results 0 file)
string(JSON status GET ${json} results 0 status)
if(NOT file STREQUAL "good.xml" OR NOT status STREQUAL "goal_reached")
  message(FATAL_ERROR "the valid scenario must be evaluated to its goal: ${file} ${status}")
endif()
