# FastFrenet planner configuration: every key with its default (PlannerConfig::defaults(), the peer's settings).
# Keys left out keep their defaults; unknown keys and out-of-range values are errors naming the key.
sampling:
  level: 2                      # 0..7; level 2 = 800 trajectories
  dt: 0.1                       # s; the closed loop follows the scenario's time step instead
  horizon: 3.0                  # s; every trajectory is extended to it
  t_min: 1.1                    # s, shortest end time of the polynomials
  d_min: -3.0                   # m, lateral end offsets
  d_max: 3.0
  fallback_level: 3             # sampled again when nothing of `level` passes the funnel (-1: never)
  low_velocity_threshold: 2.0   # m/s; below it the lateral polynomial is in arc length
  low_velocity_min_arc_length: 10.0 # m the arc-length lateral polynomial spans at least
  low_velocity_end_in_arc_length: true # trajectories that end below the threshold use arc length too
weights:                        # cost terms (docs/math.md)
  acceleration: 0.0
  jerk: 0.0
  lateral_jerk: 0.2
  longitudinal_jerk: 0.2
  velocity_offset: 1.0
  distance_to_reference: 5.0
  collision_probability: 0.2
  distance_to_obstacles: 0.0
  mahalanobis: 0.0
vehicle:                        # CommonRoad vehicle type 2 (BMW 320i)
  length: 4.508
  width: 1.61
  a: 1.1561957064               # centre of gravity to front axle, m
  b: 1.4227170936               # centre of gravity to rear axle, m
  a_max: 11.5
  v_switch: 7.319
  v_max: 50.8
  delta_max: 1.066
  steering_rate_max: 0.4
behaviour:
  default_speed: 13.89          # m/s where no speed limit applies
  time_limit_factor: 1.7        # time limit: step > int(factor x the goal's last step)
  max_steps: 1500               # hard cap on one run
  replan_interval: 1            # steps between planning cycles (the peer: 3)
  tracking: single_track        # single_track (CommonRoad's KS model tracks the plan) | perfect (no solution file)
  time_gap: 1.0                 # s: following distance per m/s of the leading vehicle
  late_time_gap: 0.7            # s: the time gap (at most time_gap) while cruise would miss the goal's time window
  standstill_gap: 3.0           # m, bumper to bumper at rest
  gap_gain: 0.3                 # 1/s: target-speed correction per metre of gap error
  lookahead: 100.0              # m: farther obstacles are not followed
  corridor_margin: 0.3          # m of lateral clearance that still counts as in the ego's corridor
  overtake: true                # keep the cruise speed behind a slower vehicle when its left lane stays free
  overtake_min_speed_gain: 2.0  # m/s
  overtake_max_time: 15.0       # s: longer manoeuvres are not started
  overtake_safety_time: 2.0     # s the passing lane must stay free beyond the manoeuvre
  overtake_acceleration: 2.0    # m/s^2 the passing check assumes for speeding up to cruise (0: at once)
  comfortable_deceleration: 3.0 # m/s^2 for stopping at red lights and the route's end
  red_light_max_deceleration: 8.0 # m/s^2: a red light needing more is passed (speed reason red_light_passed)
  stop_margin: 1.0              # m before the stop line / route end
  stop_at_route_end: true       # once no goal lies ahead; behind a wall at the end while red_light_max_deceleration stops the ego
  goal_arrival_margin: 2.0      # s after the goal's time window opens that the arrival aims at (at most half of it)
  goal_aim_fraction: 0.5        # where in the goal region the window's pace aims (0 entry .. 1 end; a shape's centre at least)
  goal_hold_margin: 1.0         # m before the goal region's end kept while waiting inside it for the window
  goal_early_lead: 1.0          # s earlier the window's aim where the goal lets the ego wait (no velocity above 0)
  curve_offset: true            # in curves aim the centre l^2 kappa / 8 inwards (centres the box in the lane)
  curve_offset_max: 0.5         # m
  lateral_acceleration_max: 6.0 # m/s^2 for the curve speed along the reference (0: no curve speed)
  curve_rate_share: 1.0         # share of the curvature-rate limit the reference may use at the curve speed
  goal_approach_time: 5.0       # s ahead of a goal region (at the current speed) its velocity and position are aimed at
  goal_approach_min_distance: 20.0 # m: at least this far ahead
  goal_velocity_preview: 1.5    # s at the current speed that the braking towards the goal's velocity looks ahead
  curve_preview: 1.0            # s at the current speed that the braking towards the curve speeds ahead looks ahead
  route_candidates: 3           # candidate routes the lane choice compares behind a slower leader (1: none)
  route_choice_hold: 3.0        # s a chosen route is kept
  route_replan_offset: 2.0      # m off the reference, on no route lanelet: the route is planned anew from there
  lane_change_time: 4.0         # s at the ego's speed (>= 30 m) a planned lane change crosses over in (0: the whole lanelet pair)
reference:                      # the route's centre line as a smoothing spline (frame/spline_fit.hpp)
  fit_tolerance: 0.2            # m: the largest distance of the reference from the centre line's points
  knot_spacing: 1.0             # m between spline knots (refined where the tolerance needs it)
  spacing: 0.5                  # m between the reference path's samples
  fit_to_road: true             # moved sideways where the ego's box (KS body heading) would leave the road following it
  road_clearance: 0.15          # m the box should keep from the road's edge on both sides, where the road allows
  road_max_shift: 1.0           # m the reference may move sideways
funnel:
  least_infeasible_fallback: true
  chunk: 16                     # candidates per evaluate_states call
  collision_margin: 1.0         # m added to the ego box's half length in the exact collision check after the first point
  emergency_deceleration: 10.0  # m/s^2: braking at 30/60/100 % of it when nothing sampled passes; 0 = off
  best_first: true              # obstacle terms only of the candidates the choice needs (same choice as false: every stage over the batch)
  prefer_goal_reaching: true    # with a goal's time within the horizon: the cheapest safe candidate that meets the goal
  safe_infeasible_fallback: true # no feasible candidate safe: the safe infeasible one whose first violation comes last
  relaxed_goal_reaching: true   # no feasible safe candidate meets the goal: one that breaks the curvature rate at its start only
  max_risk: inf                 # risk validity check (collision probability x harm, 0..2): inf = off
uncertainty:                    # predictions from the scenario: sigma = sigma0 + growth t along the heading
  sigma0: 0.3
  growth: 0.5
  lateral_ratio: 0.5
  prediction: recorded          # recorded (the file's future, CommonRoad's convention) | present (causal: CV/CTR)
occlusion:                      # occlusion-aware planning (module M3): phantom road users where the view is blocked
  enabled: false
  sensor_range: 60              # m
  rays: 720                     # over the full circle
  lookahead: 50                 # m along the reference path
  spacing: 1                    # m between candidate points
  pedestrians: true             # the nearest hidden point beside the lane, each side, walking across
  pedestrian_min_offset: 2      # m from the reference
  pedestrian_max_offset: 6      # m
  pedestrian_speed: 1.5         # m/s
  vehicles: true                # hidden approaches of lanes that cross or merge into the route ahead
  vehicle_lookback: 40          # m upstream of the conflict
  vehicle_speed: 8.33           # m/s where the lane has no speed limit
  speed_cap: true               # keep a speed that stops before a phantom's conflict point in time
  deceleration: 3               # m/s^2
  margin: 1                     # m before the conflict point; s of time margin
backend:
  precision: float              # float | double
  isa: best                     # best | scalar | avx2 | avx512
