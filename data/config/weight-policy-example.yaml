# A weight policy for module M6 (behavior/weight_adaptation.hpp), written by hand to show the format; it is not a
# trained policy. One tanh layer of two units, then one linear output per adapted term:
#   unit 1 grows as other road users come near (nearest_obstacle small, obstacles_near large),
#   unit 2 grows when the ego closes in on its leader (closing_speed up, leader_gap small);
#   collision_probability's weight rises with both (up to max_factor), velocity_offset's falls when closing in.
inputs: [ego_speed, target_speed, ego_acceleration, lateral_offset, leader_gap, closing_speed, nearest_obstacle,
         obstacles_near, phantoms, last_optimal]
outputs: [collision_probability, velocity_offset]
max_factor: 4
layers:
  - activation: tanh
    weights:
      - [0, 0, 0, 0, 0, 0, -2.0, 1.5, 0.5, 0]
      - [0, 0, 0, 0, -1.5, 2.0, 0, 0, 0, 0]
    bias: [1.0, 1.0]
  - activation: linear
    weights:
      - [1.0, 0.5]
      - [0.0, -0.7]
    bias: [0.0, 0.0]
