# CommonRoad scenarios: the model, the XML reader, obstacle states, goal semantics, routing over the lanelet network,
# the solution writer.
fastfrenet_add_layer(scenario
  SOURCES src/commonroad_reader.cpp src/goal.cpp src/obstacle.cpp src/routing.cpp src/solution.cpp
  DEPENDS fastfrenet::frame
  PRIVATE pugixml::pugixml
)
