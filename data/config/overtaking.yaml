# The paper's overtaking experiments (table "Cost weight variations"): the weights of its first setting, with the
# sampled lateral offsets of +-3.5 m. Used by scripts/demo for the overtaking picture; tests/simulation/overtaking_test
# varies collision_probability, distance_to_obstacles and velocity_offset as the paper does.
sampling:
  d_min: -3.5
  d_max: 3.5
weights:
  lateral_jerk: 0.1
  longitudinal_jerk: 0.1
  distance_to_reference: 0.1
  velocity_offset: 0.1
  distance_to_obstacles: 0.0
  collision_probability: 100.0
