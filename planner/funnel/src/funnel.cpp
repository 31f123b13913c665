#include "fastfrenet/funnel/funnel.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"

namespace fastfrenet::planner {
namespace {

using Clock = std::chrono::steady_clock;
using Q = soa::PointQuantity;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

double logistic(double z) { return 1.0 / (1.0 + std::exp(-z)); }

/// The ego's boxes along row `row`: the planned headings, or with a rear-axle offset b the body's, course minus
/// asin(b kappa) (into `body`, which the returned sequence then views).
PoseSequence poses_of(const soa::PointStates& ps, std::size_t row, const FunnelSettings& o, std::vector<double>& body) {
  if (o.rear_axle_offset == 0.0)
    return {ps.row(Q::x, row), ps.row(Q::y, row), ps.row(Q::heading, row), o.ego_half_length, o.ego_half_width};
  body.resize(ps.points());
  for (std::size_t i = 0; i < ps.points(); ++i)
    body[i] = ps.value(Q::heading, row, i) -
              std::asin(std::clamp(o.rear_axle_offset * ps.value(Q::curvature, row, i), -1.0, 1.0));
  return {ps.row(Q::x, row), ps.row(Q::y, row), body, o.ego_half_length, o.ego_half_width};
}

/// Max over steps and obstacles of collision probability x harm for one trajectory (row of ps).
double trajectory_risk(const soa::PointStates& ps, std::size_t row, const kernels::ObstacleSteps& pred,
                       const std::vector<PredictedObstacle>& obstacles, double dt, const FunnelSettings& o) {
  double risk = 0.0;
  for (std::size_t i = 0; i < ps.points(); ++i) {
    const double x = ps.value(Q::x, row, i), y = ps.value(Q::y, row, i), h = ps.value(Q::heading, row, i);
    const double v = ps.value(Q::velocity, row, i);
    const Point2 ve{v * std::cos(h), v * std::sin(h)};
    for (std::size_t k = 0; k < pred.obstacles; ++k) {
      const std::size_t j = pred.index(k, i);
      if (!pred.present[j]) continue;
      const kernels::scalar::ObstaclePoint<double> op{pred.x[j],      pred.y[j],      pred.cov_xx[j],
                                                      pred.cov_xy[j], pred.cov_yy[j], pred.inv_xx[j],
                                                      pred.inv_xy[j], pred.inv_yy[j], pred.reach[j]};
      const double p = kernels::scalar::collision_probability<double>(x, y, std::cos(h), std::sin(h),
                                                                      o.ego_half_length, o.ego_half_width, op);
      if (p * 2.0 <= risk) continue;  // harm <= 2: cannot beat the current maximum
      // Obstacle velocity: differences of the predicted means (one-sided at the ends and gaps).
      const bool prev = i > 0 && pred.present[j - 1], next = i + 1 < ps.points() && pred.present[j + 1];
      Point2 vo{};
      if (prev || next) {
        const std::size_t a = prev ? j - 1 : j, b = next ? j + 1 : j;
        const double span = dt * static_cast<double>(b - a);
        vo = {(pred.x[b] - pred.x[a]) / span, (pred.y[b] - pred.y[a]) / span};
      }
      risk = std::max(risk, p * o.harm.harm(ve, h, vo, obstacles[k].mass, obstacles[k].vulnerable));
    }
  }
  return risk;
}

}  // namespace

double HarmModel::harm(Point2 ve, double heading, Point2 vo, double mass, bool vulnerable) const {
  const double rx = ve.x - vo.x, ry = ve.y - vo.y, rel = std::hypot(rx, ry);
  const double total = ego_mass + mass;
  const double dv_ego = mass / total * rel, dv_other = ego_mass / total * rel;
  const double side = rel > 1e-9 ? std::abs(std::cos(heading) * ry - std::sin(heading) * rx) / rel : 0.0;
  const double ego = logistic(b0 + b1 * dv_ego + b_side * side);
  const double other = vulnerable ? logistic(vulnerable_b0 + vulnerable_b1 * dv_other)
                                  : logistic(b0 + b1 * dv_other + b_side * side);
  return ego + other;
}

std::string_view outcome_name(FunnelOutcome o) noexcept {
  switch (o) {
    case FunnelOutcome::optimal: return "optimal";
    case FunnelOutcome::emergency_risk: return "emergency_risk";
    case FunnelOutcome::emergency_stopping: return "emergency_stopping";
    case FunnelOutcome::least_infeasible: return "least_infeasible";
    case FunnelOutcome::no_solution: return "no_solution";
  }
  return "?";
}

FunnelResult run_funnel(soa::TrajectoryBatch& batch, std::span<const std::uint32_t> order,
                        const kernels::ReferencePathView& path, const kernels::EvaluationSettings& settings,
                        kernels::Backend backend, const FunnelWorld& world, const FunnelSettings& o) {
  const auto t_start = Clock::now();
  if (o.chunk == 0) throw InvalidInput("funnel: chunk must be >= 1");
  for (std::uint32_t s : order)
    if (s >= batch.slot_size() || batch.is_padding(s))
      throw InvalidInput("funnel: order names slot " + std::to_string(s) + ", which is not a trajectory of the batch");
  if (world.predictions && world.predictions->obstacles > 0) {
    if (world.predictions->steps != settings.grid.points || !world.predictions->prepared())
      throw InvalidInput("funnel: predictions must be prepared and have one step per time-grid point");
    if (!world.obstacles || world.obstacles->size() != world.predictions->obstacles)
      throw InvalidInput("funnel: predictions need their obstacles (mass, vulnerability), one per prediction row");
  }
  FunnelResult r;
  std::vector<std::uint32_t> feasible;
  for (std::uint32_t s : order)
    if (batch.feasible[s]) feasible.push_back(s);
  r.stats.feasible = feasible.size();
  soa::PointStates ps;
  if (!(std::isfinite(o.rear_axle_offset) && o.rear_axle_offset >= 0.0))
    throw InvalidInput("funnel: rear_axle_offset must be finite and >= 0");
  if (!(std::isfinite(o.road_margin) && o.road_margin >= 0.0)) throw InvalidInput("funnel: road_margin must be finite and >= 0");
  if (!(std::isfinite(o.collision_margin) && o.collision_margin >= 0.0))
    throw InvalidInput("funnel: collision_margin must be finite and >= 0");
  static constexpr Q kPoses[] = {Q::x, Q::y, Q::heading, Q::velocity};  // velocity: for the risk search
  static constexpr Q kBodyPoses[] = {Q::x, Q::y, Q::heading, Q::velocity, Q::curvature};
  std::vector<double> body;
  auto fetch = [&](std::span<const std::uint32_t> slots) {
    const auto t0 = Clock::now();
    if (o.rear_axle_offset > 0.0)
      kernels::evaluate_states(batch, slots, path, settings, backend, ps, kBodyPoses);
    else
      kernels::evaluate_states(batch, slots, path, settings, backend, ps, kPoses);
    r.stats.states_ms += ms_since(t0);
  };
  auto choose = [&](FunnelOutcome outcome, std::uint32_t slot) {
    r.outcome = outcome;
    r.slot = slot;
    kernels::evaluate_states(batch, std::span(&slot, 1), path, settings, backend, r.states);
    r.stats.total_ms = ms_since(t_start);
    return r;
  };

  // 1. The screen, then lazy checks in cost order: candidates the screen finds colliding are rejected at once, the
  // others are checked a chunk at a time (cleared ones skip the exact collision check).
  std::vector<kernels::ScreenVerdict> own_verdict;
  if (world.verdicts && world.verdicts->size() != batch.slot_size())
    throw InvalidInput("funnel: the screen verdicts do not match the batch");
  if (world.collisions && !world.verdicts && !feasible.empty()) {
    const auto t0 = Clock::now();
    kernels::screen_collisions(batch, path, settings, world.collisions->screen_disks(), o.ego_half_length,
                               o.ego_half_width, backend, own_verdict);
    r.stats.screen_ms = ms_since(t0);
  }
  const std::vector<kernels::ScreenVerdict>& verdict = world.verdicts ? *world.verdicts : own_verdict;
  auto screened_hit = [&](std::uint32_t s) { return !verdict.empty() && verdict[s] == kernels::ScreenVerdict::hit; };
  std::size_t accounted = 0;  // feasible[0, accounted) are counted in the statistics
  auto account_hits_until = [&](std::size_t position) {
    for (; accounted < position; ++accounted)
      if (screened_hit(feasible[accounted])) ++r.stats.checked, ++r.stats.rejected_collision, ++r.stats.screened_hits;
  };
  const bool with_risk = world.predictions && world.obstacles && world.predictions->obstacles > 0;
  if (!(o.max_risk >= 0.0)) throw InvalidInput("funnel: max_risk must be >= 0 (or +inf: off)");
  std::vector<std::uint32_t> pending;
  std::vector<std::size_t> pending_position;
  for (std::size_t next = 0; next < feasible.size();) {
    pending.clear(), pending_position.clear();
    for (; next < feasible.size() && pending.size() < o.chunk; ++next)
      if (!screened_hit(feasible[next])) pending.push_back(feasible[next]), pending_position.push_back(next);
    if (pending.empty()) break;
    const std::span<const std::uint32_t> chunk(pending);
    fetch(chunk);
    for (std::size_t k = 0; k < chunk.size(); ++k) {
      account_hits_until(pending_position[k]);
      accounted = pending_position[k] + 1;
      const PoseSequence poses = poses_of(ps, k, o, body);
      ++r.stats.checked;
      const bool cleared = o.rear_axle_offset == 0.0 && !verdict.empty() && verdict[chunk[k]] == kernels::ScreenVerdict::clear;
      r.stats.screened_clear += cleared;
      if (world.collisions && !cleared) {
        const auto t0 = Clock::now();
        bool hit = world.collisions->first_collision(poses).has_value();
        if (!hit && o.collision_margin > 0.0 && poses.size() > 2) {
          const PoseSequence longer{poses.x, poses.y, poses.heading, poses.half_length + o.collision_margin,
                                    poses.half_width};
          hit = world.collisions->first_collision(longer, 1).has_value();
        }
        r.stats.collision_ms += ms_since(t0);
        if (hit) {
          ++r.stats.rejected_collision;
          continue;
        }
      }
      if (world.road) {
        const auto t0 = Clock::now();
        bool off = world.road->first_violation(poses).has_value();
        if (!off && o.road_margin > 0.0 && poses.size() > 1) {
          const PoseSequence later{poses.x.subspan(1), poses.y.subspan(1), poses.heading.subspan(1),
                                   poses.half_length + o.road_margin, poses.half_width + o.road_margin};
          off = world.road->first_violation(later).has_value();
        }
        r.stats.road_ms += ms_since(t0);
        if (off) {
          ++r.stats.rejected_road;
          continue;
        }
      }
      if (with_risk) {
        r.risk = trajectory_risk(ps, k, *world.predictions, *world.obstacles, settings.grid.dt, o);
        if (r.risk > o.max_risk) {
          ++r.stats.rejected_risk;
          continue;
        }
      }
      return choose(FunnelOutcome::optimal, chunk[k]);
    }
  }

  account_hits_until(feasible.size());
  const auto t_emergency = Clock::now();
  auto finish_emergency = [&](FunnelOutcome outcome, std::uint32_t slot) {
    r.stats.emergency_ms = ms_since(t_emergency);
    return choose(outcome, slot);
  };
  // 2. Nothing feasible: optionally the least infeasible (latest first violation; the order breaks ties by cost).
  if (feasible.empty()) {
    if (!o.least_infeasible_fallback || order.empty()) {
      r.stats.total_ms = ms_since(t_start);
      return r;
    }
    std::uint32_t best = order.front();
    int best_first = -1;
    for (std::uint32_t s : order) {
      int first_violation = std::numeric_limits<int>::max();
      for (std::size_t c = 0; c < soa::kNumChecks; ++c) {
        const int v = batch.first_violation[c][s];
        if (v != soa::kNoViolation) first_violation = std::min(first_violation, v);
      }
      if (first_violation > best_first) best_first = first_violation, best = s;
    }
    return finish_emergency(FunnelOutcome::least_infeasible, best);
  }
  // 3. Feasible candidates exist but all collide or leave the road: least risk where predictions exist, among
  // those that stay on the road when there are any (the risk counts obstacles only: the least risky candidate was
  // often one that leaves the road, and the run ended off the road a few steps later).
  if (world.predictions && world.predictions->obstacles > 0) {
    const std::size_t n = o.max_risk_candidates == 0 ? feasible.size() : std::min(o.max_risk_candidates, feasible.size());
    double best_risk = std::numeric_limits<double>::infinity();
    bool best_off = true;
    std::uint32_t best = feasible.front();
    for (std::size_t first = 0; first < n; first += o.chunk) {
      const std::span<const std::uint32_t> chunk(feasible.data() + first, std::min(o.chunk, n - first));
      fetch(chunk);
      for (std::size_t k = 0; k < chunk.size(); ++k) {
        const double risk = trajectory_risk(ps, k, *world.predictions, *world.obstacles, settings.grid.dt, o);
        if (!best_off && risk >= best_risk) continue;  // cannot beat an on-road candidate of less risk
        const bool off = world.road && world.road->first_violation(poses_of(ps, k, o, body)).has_value();
        if ((!off && best_off) || (off == best_off && risk < best_risk)) best_risk = risk, best_off = off, best = chunk[k];
      }
    }
    r.risk = best_risk;
    return finish_emergency(FunnelOutcome::emergency_risk, best);
  }
  // 4. No predictions: the stopping trajectory, keeping the current lateral offset (the sampled end offset
  // nearest to it), braking hardest (shortest distance travelled), cheapest among equals.
  const double d_now = batch.lat_initial[0];
  std::uint32_t best = feasible.front();
  double best_offset = std::numeric_limits<double>::infinity(), best_s1 = best_offset;
  for (std::uint32_t s : feasible) {
    const double offset = std::abs(batch.lateral_end(s)[0] - d_now);
    const double s1 = batch.group_s1[batch.slot_group[s]];
    if (offset < best_offset - 1e-9 || (std::abs(offset - best_offset) <= 1e-9 && s1 < best_s1 - 1e-9))
      best_offset = offset, best_s1 = s1, best = s;
  }
  return finish_emergency(FunnelOutcome::emergency_stopping, best);
}

}  // namespace fastfrenet::planner
