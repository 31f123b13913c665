# The ego's motion: the sampler that fills trajectory batches, the vehicle parameters, kinematic limits and the
# single-track model.
fastfrenet_add_layer(motion
  SOURCES src/sampling.cpp src/vehicle.cpp
  DEPENDS fastfrenet::kernels
)
