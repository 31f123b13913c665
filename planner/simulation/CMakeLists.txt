# The closed loop over CommonRoad scenarios (a stepped agent, its route keeper), the multi-agent simulation (M8) and
# the YAML configuration.
fastfrenet_add_layer(simulation
  SOURCES src/closed_loop.cpp src/closed_loop_agent.cpp src/config.cpp src/goal_reaching.cpp src/multi_agent.cpp src/road_fit.cpp src/route_keeper.cpp
  DEPENDS fastfrenet::behavior fastfrenet::motion
  PRIVATE yaml-cpp
)
