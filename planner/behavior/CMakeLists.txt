# Decisions above the funnel: the behaviour/velocity planner (M2), occlusion-aware phantoms (M3), weight adaptation
# (M6).
fastfrenet_add_layer(behavior
  SOURCES src/behavior.cpp src/occlusion.cpp src/weight_adaptation.cpp
  DEPENDS fastfrenet::funnel
  PRIVATE yaml-cpp
)
