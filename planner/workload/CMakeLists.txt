# The paper's reference workload (road, ego state, predictions, a lanelet road): one definition for fastfrenet-bench,
# the Google Benchmark timings and the tests.
fastfrenet_add_layer(workload
  SOURCES src/reference_workload.cpp
  DEPENDS fastfrenet::funnel fastfrenet::motion
)
