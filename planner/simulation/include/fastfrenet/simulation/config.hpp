#pragma once
/// \file
/// The planner's configuration as YAML (yaml-cpp). Every key is optional and starts from
/// PlannerConfig::defaults(); an unknown key, a value of the wrong type or out of range is an InvalidInput that
/// names the key (and, for unknown keys, the keys allowed there). docs/configuration.md lists every key with its
/// default.
///
///     sampling:    {level: 2, fallback_level: 3, dt: 0.1, horizon: 3.0, t_min: 1.1, d_min: -3.0, d_max: 3.0, low_velocity_threshold: 2.0,
///                   low_velocity_min_arc_length: 10.0, low_velocity_end_in_arc_length: true}
///     weights:     {acceleration: 0, jerk: 0, lateral_jerk: 0.2, longitudinal_jerk: 0.2, velocity_offset: 1.0,
///                   distance_to_reference: 5.0, collision_probability: 0.2, distance_to_obstacles: 0, mahalanobis: 0}
///     vehicle:     {length: 4.508, width: 1.61, a: 1.1561957064, b: 1.4227170936, a_max: 11.5, v_switch: 7.319, v_max: 50.8,
///                   delta_max: 1.066, steering_rate_max: 0.4}
///     behaviour:   {default_speed: 13.89, time_limit_factor: 1.7, max_steps: 1500, replan_interval: 1,
///                   tracking: single_track, time_gap: 1.0, standstill_gap: 3.0, gap_gain: 0.3, lookahead: 100.0,
///                   corridor_margin: 0.3, overtake: true, overtake_min_speed_gain: 2.0, overtake_max_time: 15.0,
///                   overtake_safety_time: 2.0, overtake_acceleration: 2.0, comfortable_deceleration: 3.0,
///                   red_light_max_deceleration: 8.0,
///                   stop_margin: 1.0,
///                   stop_at_route_end: true, goal_arrival_margin: 2.0, goal_hold_margin: 1.0, curve_offset: true,
///                   curve_offset_max: 0.5,
///                   lateral_acceleration_max: 6.0, curve_rate_share: 1.0, goal_approach_time: 5.0,
///                   goal_approach_min_distance: 20.0, goal_velocity_preview: 1.5, route_candidates: 3,
///                   route_choice_hold: 3.0, route_replan_offset: 2.0}
///     reference:   {fit_tolerance: 0.2, knot_spacing: 1.0, spacing: 0.5}
///     funnel:      {least_infeasible_fallback: true, chunk: 16, collision_margin: 1.0, max_risk: inf}
///     uncertainty: {sigma0: 0.3, growth: 0.5, lateral_ratio: 0.5, prediction: recorded}
///     backend:     {precision: float, isa: best}
///     adaptation:  {policy: weights-policy.yaml}   # module M6 (weight_adaptation.hpp), none by default

#include <string>
#include <string_view>

#include "fastfrenet/simulation/closed_loop.hpp"

namespace fastfrenet::planner {

/// Parses a YAML document into a configuration (defaults for what it leaves out). A relative `adaptation.policy`
/// path is read relative to `base_dir` (empty: the working directory).
PlannerConfig load_planner_config(std::string_view yaml, const std::string& base_dir = {});
/// The same from a file (InvalidInput naming the file when it cannot be read); relative paths in it are relative to
/// its folder.
PlannerConfig load_planner_config_file(const std::string& path);

}  // namespace fastfrenet::planner
