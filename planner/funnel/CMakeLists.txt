# The evaluation funnel: predictions with uncertainty, the collision checker, the road boundary and the cost-sorted
# lazy checks with the emergency fallbacks.
fastfrenet_add_layer(funnel
  SOURCES src/collision.cpp src/funnel.cpp src/prediction.cpp src/road_boundary.cpp
  DEPENDS fastfrenet::scenario fastfrenet::kernels
)
