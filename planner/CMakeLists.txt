# The planner as layered libraries (docs/architecture.md). Each folder is one layer and one target; a layer's
# dependencies point down only, and the include path of a target holds nothing above it:
#
#   kernels <- frame <- scenario <- funnel <- behavior <- simulation
#   kernels <- motion <---------------------------------/
#              motion, funnel <- workload
#
# scripts/check-layers (a test) reads the DEPENDS lists below and names any include that points upwards.
include(FastFrenetLayer)
foreach(layer frame motion scenario funnel behavior simulation workload)
  add_subdirectory(${layer})
endforeach()

# The umbrella: every layer, for consumers that want the whole planner (and those of the flat layout before).
add_library(fastfrenet_planner INTERFACE)
add_library(fastfrenet::planner ALIAS fastfrenet_planner)
set_target_properties(fastfrenet_planner PROPERTIES EXPORT_NAME planner)
target_link_libraries(fastfrenet_planner INTERFACE fastfrenet::frame fastfrenet::motion fastfrenet::scenario
  fastfrenet::funnel fastfrenet::behavior fastfrenet::simulation fastfrenet::workload)
install(TARGETS fastfrenet_planner EXPORT fastfrenetTargets)
