#include "fastfrenet/funnel/funnel.hpp"

#include <algorithm>
#include <array>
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

/// The ego's boxes along row `row`: the planned headings, or with a rear-axle offset b the body's (course less the
/// single-track sideslip, single_track_body_headings; into `body`, which the returned sequence then views).
PoseSequence poses_of(const soa::PointStates& ps, std::size_t row, const FunnelSettings& o, std::vector<double>& body) {
  if (o.rear_axle_offset == 0.0)
    return {ps.row(Q::x, row), ps.row(Q::y, row), ps.row(Q::heading, row), o.ego_half_length, o.ego_half_width};
  body.resize(ps.points());
  single_track_body_headings(ps.row(Q::heading, row), ps.row(Q::curvature, row), o.rear_axle_offset, body);
  return {ps.row(Q::x, row), ps.row(Q::y, row), body, o.ego_half_length, o.ego_half_width};
}

/// Where a risk search last reached its cutoff: the obstacle and step tried first in the next candidate (the
/// candidates of one batch are alike, so the pair that ruled one out often rules out the next at once).
struct RiskHint {
  std::size_t obstacle = 0, step = 0;
  bool valid = false;
};

/// Max over steps and obstacles of collision probability x harm for one trajectory (row of ps). With `cutoff`, the
/// search stops once the maximum reaches it and returns that value (>= cutoff): enough for a caller that only
/// keeps risks below the cutoff. `hint` (optional): the pair tried first, set to the one that reached the cutoff;
/// below the cutoff the result is the maximum, whatever the order.
double trajectory_risk(const soa::PointStates& ps, std::size_t row, const kernels::ObstacleSteps& pred,
                       const std::vector<PredictedObstacle>& obstacles, double dt, const FunnelSettings& o,
                       double cutoff = std::numeric_limits<double>::infinity(), RiskHint* hint = nullptr) {
  const std::size_t n = ps.points();
  // The ego's heading per point, once (not once per obstacle).
  std::array<double, kernels::kMaxPoints> cos_h{}, sin_h{};
  for (std::size_t i = 0; i < n; ++i) cos_h[i] = std::cos(ps.value(Q::heading, row, i)), sin_h[i] = std::sin(ps.value(Q::heading, row, i));
  // An obstacle mean farther than its reach from the ego's circle (circumradius R) gets probability exactly 0 from
  // collision_probability's first cull (the rectangle lies inside the circle): skipped before the call. The slack
  // covers the rounding of the two distance forms.
  const double circumradius = std::hypot(o.ego_half_length, o.ego_half_width);
  double risk = 0.0;
  // The risk of obstacle k at step i, or 0 where it cannot raise the maximum.
  auto pair_risk = [&](std::size_t k, std::size_t i) {
    const std::size_t j = pred.index(k, i);
    if (!pred.present[j]) return 0.0;
    const double x = ps.value(Q::x, row, i), y = ps.value(Q::y, row, i);
    const double dx = pred.x[j] - x, dy = pred.y[j] - y, far = (pred.reach[j] + circumradius) * (1.0 + 1e-9) + 1e-9;
    if (dx * dx + dy * dy > far * far) return 0.0;
    const kernels::scalar::ObstaclePoint<double> op{pred.x[j],      pred.y[j],      pred.cov_xx[j],
                                                    pred.cov_xy[j], pred.cov_yy[j], pred.inv_xx[j],
                                                    pred.inv_xy[j], pred.inv_yy[j], pred.reach[j]};
    const double p = kernels::scalar::collision_probability<double>(x, y, cos_h[i], sin_h[i], o.ego_half_length,
                                                                    o.ego_half_width, op);
    if (p * 2.0 <= risk) return 0.0;  // harm <= 2: cannot beat the current maximum
    // Obstacle velocity: differences of the predicted means (one-sided at the ends and gaps).
    const bool prev = i > 0 && pred.present[j - 1], next = i + 1 < n && pred.present[j + 1];
    Point2 vo{};
    if (prev || next) {
      const std::size_t a = prev ? j - 1 : j, b = next ? j + 1 : j;
      const double span = dt * static_cast<double>(b - a);
      vo = {(pred.x[b] - pred.x[a]) / span, (pred.y[b] - pred.y[a]) / span};
    }
    const double v = ps.value(Q::velocity, row, i), h = ps.value(Q::heading, row, i);
    const Point2 ve{v * cos_h[i], v * sin_h[i]};
    return p * o.harm.harm(ve, h, vo, obstacles[k].mass, obstacles[k].vulnerable);
  };
  if (hint != nullptr && hint->valid && hint->obstacle < pred.obstacles && hint->step < n) {
    risk = pair_risk(hint->obstacle, hint->step);
    if (risk >= cutoff) return risk;
  }
  // Obstacle by obstacle (contiguous steps); the maximum does not depend on the order.
  for (std::size_t k = 0; k < pred.obstacles; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      risk = std::max(risk, pair_risk(k, i));
      if (risk >= cutoff) {
        if (hint != nullptr) *hint = {k, i, true};
        return risk;
      }
    }
  return risk;
}

}  // namespace

void single_track_body_headings(std::span<const double> course, std::span<const double> kappa, double b,
                                std::span<double> body) {
  const std::size_t n = course.size();
  if (kappa.size() != n || body.size() != n)
    throw InvalidInput("single_track_body_headings: course, kappa and body must have the same length");
  auto sideslip = [b](double k) { return std::asin(std::clamp(b * k, -1.0, 1.0)); };
  for (std::size_t i = 0; i < n; ++i) body[i] = course[i] - sideslip(kappa[i == 0 ? 0 : i - 1]);
}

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

namespace {

/// One funnel over an evaluated batch: the lazy checks of candidates in cost order (walk, possibly in several
/// parts, as run_funnel_best_first hands them over) and, when none passes, the emergency choice.
class Funnel {
 public:
  Funnel(soa::TrajectoryBatch& batch, const kernels::ReferencePathView& path, const kernels::EvaluationSettings& settings,
         kernels::Backend backend, const FunnelWorld& world, const FunnelSettings& o)
      : batch_(batch), path_(path), settings_(settings), backend_(backend), world_(world), o_(o) {
    if (o.chunk == 0) throw InvalidInput("funnel: chunk must be >= 1");
    if (world.predictions && world.predictions->obstacles > 0) {
      if (world.predictions->steps != settings.grid.points || !world.predictions->prepared())
        throw InvalidInput("funnel: predictions must be prepared and have one step per time-grid point");
      if (!world.obstacles || world.obstacles->size() != world.predictions->obstacles)
        throw InvalidInput("funnel: predictions need their obstacles (mass, vulnerability), one per prediction row");
    }
    if (!(std::isfinite(o.rear_axle_offset) && o.rear_axle_offset >= 0.0))
      throw InvalidInput("funnel: rear_axle_offset must be finite and >= 0");
    if (!(std::isfinite(o.road_margin) && o.road_margin >= 0.0)) throw InvalidInput("funnel: road_margin must be finite and >= 0");
    if (!(std::isfinite(o.collision_margin) && o.collision_margin >= 0.0))
      throw InvalidInput("funnel: collision_margin must be finite and >= 0");
    if (!(o.max_risk >= 0.0)) throw InvalidInput("funnel: max_risk must be >= 0 (or +inf: off)");
    if (world.verdicts && world.verdicts->size() != batch.slot_size())
      throw InvalidInput("funnel: the screen verdicts do not match the batch");
    with_risk_ = world.predictions && world.obstacles && world.predictions->obstacles > 0;
  }

  FunnelResult& result() { return r_; }
  void set_total_time() { r_.stats.total_ms = ms_since(t_start_); }

  /// The screen's verdicts for the walk: the world's, or (with a checker and none given) the screen run here over
  /// the batch.
  void screen_if_needed(bool any_feasible) {
    if (world_.collisions && !world_.verdicts && any_feasible) {
      const auto t0 = Clock::now();
      kernels::screen_collisions(batch_, path_, settings_, world_.collisions->screen_disks(), o_.ego_half_length,
                                 o_.ego_half_width, backend_, own_verdict_);
      r_.stats.screen_ms = ms_since(t0);
    }
  }

  /// The lazy checks of `feasible` (feasible candidates, in cost order, after every candidate an earlier walk
  /// got): candidates the screen finds colliding are rejected at once, the others are checked a chunk at a time
  /// (cleared ones skip the exact collision check). True when one passed (then result() holds it).
  bool walk(std::span<const std::uint32_t> feasible) {
    const std::vector<kernels::ScreenVerdict>& verdict = world_.verdicts ? *world_.verdicts : own_verdict_;
    auto screened_hit = [&](std::uint32_t s) { return !verdict.empty() && verdict[s] == kernels::ScreenVerdict::hit; };
    std::size_t accounted = 0;  // feasible[0, accounted) are counted in the statistics
    auto account_hits_until = [&](std::size_t position) {
      for (; accounted < position; ++accounted)
        if (screened_hit(feasible[accounted])) ++r_.stats.checked, ++r_.stats.rejected_collision, ++r_.stats.screened_hits;
    };
    for (std::size_t next = 0; next < feasible.size();) {
      pending_.clear(), pending_position_.clear();
      for (; next < feasible.size() && pending_.size() < chunk_now_; ++next)
        if (!screened_hit(feasible[next])) pending_.push_back(feasible[next]), pending_position_.push_back(next);
      if (pending_.empty()) break;
      const std::span<const std::uint32_t> chunk(pending_);
      fetch(chunk);
      // 1, 2, 4, ... candidates a fetch, up to o_.chunk: the first candidate usually passes (one trajectory's
      // states, not a chunk's), and a run of rejections still gets whole chunks.
      chunk_now_ = std::min(2 * chunk_now_, o_.chunk);
      for (std::size_t k = 0; k < chunk.size(); ++k) {
        account_hits_until(pending_position_[k]);
        accounted = pending_position_[k] + 1;
        const PoseSequence poses = poses_of(ps_, k, o_, body_);
        ++r_.stats.checked;
        const bool cleared = o_.rear_axle_offset == 0.0 && !verdict.empty() && verdict[chunk[k]] == kernels::ScreenVerdict::clear;
        r_.stats.screened_clear += cleared;
        // The exact collision check and the road check: a candidate passes when neither rejects it. The one that
        // rejected the last candidate runs first (in an emergency most candidates leave the road, and the road
        // check costs a fraction of the exact collision check); a candidate that fails both counts for the one
        // that ran.
        auto collides = [&] {
          if (!world_.collisions || cleared) return false;
          const auto t0 = Clock::now();
          bool hit = world_.collisions->collides(poses, 0, &collision_hint_);
          if (!hit && o_.collision_margin > 0.0 && poses.size() > 2) {
            const PoseSequence longer{poses.x, poses.y, poses.heading, poses.half_length + o_.collision_margin,
                                      poses.half_width};
            hit = world_.collisions->collides(longer, 1, &collision_hint_);
          }
          r_.stats.collision_ms += ms_since(t0);
          r_.stats.rejected_collision += hit;
          return hit;
        };
        auto leaves = [&] {
          if (!world_.road) return false;
          const auto t0 = Clock::now();
          bool off = world_.road->leaves_road(poses, &road_hint_);
          if (!off && o_.road_margin > 0.0 && poses.size() > 1) {
            const PoseSequence later{poses.x.subspan(1), poses.y.subspan(1), poses.heading.subspan(1),
                                     poses.half_length + o_.road_margin, poses.half_width + o_.road_margin};
            off = world_.road->leaves_road(later, &road_hint_);
          }
          r_.stats.road_ms += ms_since(t0);
          r_.stats.rejected_road += off;
          return off;
        };
        if (road_first_ ? leaves() : collides()) continue;
        if (road_first_ ? collides() : leaves()) {
          road_first_ = !road_first_;
          continue;
        }
        if (with_risk_) {
          r_.risk = trajectory_risk(ps_, k, *world_.predictions, *world_.obstacles, settings_.grid.dt, o_);
          if (r_.risk > o_.max_risk) {
            ++r_.stats.rejected_risk;
            continue;
          }
        }
        choose(FunnelOutcome::optimal, chunk[k]);
        return true;
      }
    }
    account_hits_until(feasible.size());
    return false;
  }

  /// Nothing passed: the fallbacks over every candidate (`order`: all of them in cost order, `feasible`: its
  /// feasible ones).
  FunnelResult& emergency(std::span<const std::uint32_t> order, std::span<const std::uint32_t> feasible) {
    const auto t_emergency = Clock::now();
    auto finish = [&](FunnelOutcome outcome, std::uint32_t slot) -> FunnelResult& {
      r_.stats.emergency_ms = ms_since(t_emergency);
      choose(outcome, slot);
      return r_;
    };
    // Nothing feasible: optionally the least infeasible (latest first violation; the order breaks ties by cost).
    if (feasible.empty()) {
      if (!o_.least_infeasible_fallback || order.empty()) {
        set_total_time();
        return r_;
      }
      std::uint32_t best = order.front();
      int best_first = -1;
      for (std::uint32_t s : order) {
        int first_violation = std::numeric_limits<int>::max();
        for (std::size_t c = 0; c < soa::kNumChecks; ++c) {
          const int v = batch_.first_violation[c][s];
          if (v != soa::kNoViolation) first_violation = std::min(first_violation, v);
        }
        if (first_violation > best_first) best_first = first_violation, best = s;
      }
      return finish(FunnelOutcome::least_infeasible, best);
    }
    // Feasible candidates exist but all collide or leave the road: least risk where predictions exist, among
    // those that stay on the road when there are any (the risk counts obstacles only: the least risky candidate
    // was often one that leaves the road, and the run ended off the road a few steps later).
    if (world_.predictions && world_.predictions->obstacles > 0) {
      const std::size_t n = o_.max_risk_candidates == 0 ? feasible.size() : std::min(o_.max_risk_candidates, feasible.size());
      double best_risk = std::numeric_limits<double>::infinity();
      bool best_off = true, road_first = false;
      RiskHint hint;
      std::uint32_t best = feasible.front();
      for (std::size_t first = 0; first < n; first += o_.chunk) {
        const std::span<const std::uint32_t> chunk(feasible.data() + first, std::min(o_.chunk, n - first));
        fetch(chunk);
        for (std::size_t k = 0; k < chunk.size(); ++k) {
          auto leaves_road = [&] {
            return world_.road && world_.road->leaves_road(poses_of(ps_, k, o_, body_), &road_hint_);
          };
          if (!best_off) {
            // An on-road candidate is kept: only an on-road one of less risk replaces it. Either test may reject
            // it; the one that rejected the last candidate runs first (neighbours in cost order are alike: in some
            // emergencies most candidates of less risk leave the road, in others most on the road are riskier).
            // The risk's search stops at best_risk.
            double risk = 0.0;  // below best_risk: the candidate's risk (the search did not stop early)
            auto riskier = [&] {
              risk = trajectory_risk(ps_, k, *world_.predictions, *world_.obstacles, settings_.grid.dt, o_, best_risk,
                                     &hint);
              return risk >= best_risk;
            };
            if (road_first ? leaves_road() : riskier()) continue;
            if (road_first ? riskier() : leaves_road()) {
              road_first = !road_first;
              continue;
            }
            best_risk = risk, best = chunk[k];
            continue;
          }
          const double risk = trajectory_risk(ps_, k, *world_.predictions, *world_.obstacles, settings_.grid.dt, o_);
          const bool off = leaves_road();
          if (!off || risk < best_risk) best_risk = risk, best_off = off, best = chunk[k];
        }
      }
      r_.risk = best_risk;
      return finish(FunnelOutcome::emergency_risk, best);
    }
    // No predictions: the stopping trajectory, keeping the current lateral offset (the sampled end offset nearest
    // to it), braking hardest (shortest distance travelled), cheapest among equals.
    const double d_now = batch_.lat_initial[0];
    std::uint32_t best = feasible.front();
    double best_offset = std::numeric_limits<double>::infinity(), best_s1 = best_offset;
    for (std::uint32_t s : feasible) {
      const double offset = std::abs(batch_.lateral_end(s)[0] - d_now);
      const double s1 = batch_.group_s1[batch_.slot_group[s]];
      if (offset < best_offset - 1e-9 || (std::abs(offset - best_offset) <= 1e-9 && s1 < best_s1 - 1e-9))
        best_offset = offset, best_s1 = s1, best = s;
    }
    return finish(FunnelOutcome::emergency_stopping, best);
  }

 private:
  void fetch(std::span<const std::uint32_t> slots) {
    static constexpr Q kPoses[] = {Q::x, Q::y, Q::heading, Q::velocity};  // velocity: for the risk search
    static constexpr Q kBodyPoses[] = {Q::x, Q::y, Q::heading, Q::velocity, Q::curvature};
    const auto t0 = Clock::now();
    if (o_.rear_axle_offset > 0.0)
      kernels::evaluate_states(batch_, slots, path_, settings_, backend_, ps_, kBodyPoses);
    else
      kernels::evaluate_states(batch_, slots, path_, settings_, backend_, ps_, kPoses);
    r_.stats.states_ms += ms_since(t0);
  }
  void choose(FunnelOutcome outcome, std::uint32_t slot) {
    r_.outcome = outcome;
    r_.slot = slot;
    kernels::evaluate_states(batch_, std::span(&slot, 1), path_, settings_, backend_, r_.states);
    set_total_time();
  }

  soa::TrajectoryBatch& batch_;
  const kernels::ReferencePathView& path_;
  const kernels::EvaluationSettings& settings_;
  kernels::Backend backend_;
  const FunnelWorld& world_;
  const FunnelSettings& o_;
  const Clock::time_point t_start_ = Clock::now();
  bool with_risk_ = false;
  FunnelResult r_;
  soa::PointStates ps_;
  std::vector<double> body_;
  std::vector<kernels::ScreenVerdict> own_verdict_;
  std::vector<std::uint32_t> pending_;
  std::size_t chunk_now_ = 1;  ///< candidates the next fetch computes states for
  bool road_first_ = false;    ///< the walk's road check runs before the collision check (see walk)
  std::size_t road_hint_ = std::numeric_limits<std::size_t>::max();  ///< where the last candidate left the road
  std::size_t collision_hint_ = std::numeric_limits<std::size_t>::max();  ///< where the last candidate collided
  std::vector<std::size_t> pending_position_;
};

void check_order(const soa::TrajectoryBatch& batch, std::span<const std::uint32_t> order) {
  for (std::uint32_t s : order)
    if (s >= batch.slot_size() || batch.is_padding(s))
      throw InvalidInput("funnel: order names slot " + std::to_string(s) + ", which is not a trajectory of the batch");
}

}  // namespace

FunnelResult run_funnel(soa::TrajectoryBatch& batch, std::span<const std::uint32_t> order,
                        const kernels::ReferencePathView& path, const kernels::EvaluationSettings& settings,
                        kernels::Backend backend, const FunnelWorld& world, const FunnelSettings& o) {
  Funnel funnel(batch, path, settings, backend, world, o);
  check_order(batch, order);
  std::vector<std::uint32_t> feasible;
  for (std::uint32_t s : order)
    if (o.ignore_kinematics || batch.feasible[s]) feasible.push_back(s);
  funnel.result().stats.feasible = feasible.size();
  funnel.screen_if_needed(!feasible.empty());
  if (funnel.walk(feasible)) return std::move(funnel.result());
  if (o.optimal_only) {
    funnel.set_total_time();
    return std::move(funnel.result());
  }
  return std::move(funnel.emergency(order, feasible));
}

namespace {
/// The first prefix the best-first search sorts: the setting, or an eighth of the batch (at level 5, with
/// obstacles ahead, the search reads a tenth of it), at least 4096 entries (smaller batches are sorted whole).
std::size_t order_prefix(const soa::TrajectoryBatch& batch, const FunnelSettings& o) {
  return o.order_prefix > 0 ? o.order_prefix : std::max<std::size_t>(4096, batch.trajectory_count / 8);
}
}  // namespace

FunnelResult run_funnel_best_first(soa::TrajectoryBatch& batch, kernels::ObstacleStage& stage,
                                   std::vector<std::uint32_t>& order, const kernels::ReferencePathView& path,
                                   const kernels::EvaluationSettings& settings, kernels::Backend backend,
                                   const FunnelWorld& world, const FunnelSettings& o, const kernels::Executor* executor,
                                   kernels::OrderingWorkspace* ordering) {
  Funnel funnel(batch, path, settings, backend, world, o);
  FunnelStatistics& stats = funnel.result().stats;
  auto timed = [](double& into, auto&& f) {
    const auto t0 = Clock::now();
    f();
    into += ms_since(t0);
  };
  // The order by lower bound, lazily: the search reads its beginning only (at level 5 about a tenth of it), so
  // the prefix it reaches is sorted, in steps that double (order_first / order_more: the full order's entries).
  kernels::OrderingWorkspace local_ordering;
  kernels::OrderingWorkspace& ows = ordering != nullptr ? *ordering : local_ordering;
  std::size_t sorted = 0;
  timed(stats.order_ms, [&] {
    sorted = kernels::order_first(batch, order, order_prefix(batch, o), executor, &ows);
  });
  std::size_t feasible = 0;
  for (std::size_t s = 0; s < batch.slot_size(); ++s) feasible += !batch.is_padding(s) && batch.feasible[s] != 0;
  stats.feasible = feasible;
  // The lower bounds in their order (the stage overwrites total_cost group by group), as far as sorted.
  std::vector<double> bound;
  auto ensure_sorted = [&](std::size_t i) {  // order[0, i] and bound[0, i] are final (i < feasible)
    if (i >= sorted)
      timed(stats.order_ms, [&] { sorted = kernels::order_more(batch, order, sorted, std::max(sorted, i + 1), ows); });
    for (std::size_t j = bound.size(); j < std::min(sorted, feasible); ++j) bound.push_back(batch.total_cost[order[j]]);
  };
  if (feasible > 0) ensure_sorted(0);
  auto before = [&](std::uint32_t a, std::uint32_t b) {  // order_trajectories' order: cost (NaN last), then slot
    const double ca = batch.total_cost[a], cb = batch.total_cost[b];
    if (std::isnan(ca) != std::isnan(cb)) return std::isnan(cb);
    return ca < cb || (!(cb < ca) && a < b);
  };
  // Rounds of a doubling number of candidates by bound (16 first), but none whose bound is not below the cheapest
  // exact cost not yet walked (that one comes first) beyond a chunk (a round has a fixed cost); then every exact
  // cost below the bound of all that have not run is final in the order.
  auto after = [&](std::uint32_t a, std::uint32_t b) { return before(b, a); };  // heap: the first in order on top
  std::vector<std::uint32_t> wanted, ran, heap, ready, tail;  // tail: +inf (proven collisions) and NaN, last
  std::size_t next = 0, want = std::max<std::size_t>(o.chunk, 16);
  for (;;) {
    wanted.clear(), ran.clear();
    const double cheapest = heap.empty() ? std::numeric_limits<double>::infinity() : batch.total_cost[heap.front()];
    for (; next < feasible && wanted.size() < want; ++next) {
      ensure_sorted(next);
      if (stage.evaluated(order[next])) continue;
      if (wanted.size() >= o.chunk && !(bound[next] < cheapest)) break;
      wanted.push_back(order[next]);
    }
    // The candidates the next rounds are likely to take (the next 4 x want of the order, as far as it is sorted):
    // their vectors run now where their group runs anyway, so that no later round builds the group's table and
    // lists again. (Measured on the reference workload, AVX2: with the next `want` only, level 5 ran its obstacle
    // stage ~10 % slower than whole groups; with 4 x want it is as fast, and level 2 keeps most of the gain of
    // running single vectors.)
    // Those are the candidates whose bound is below the bound at the window's end (as far as the order is sorted).
    // Vectors of a whole padding block (AVX-512 float: 16 lanes) take none: measured there, level 5 ran 6 % more
    // vectors with them and its obstacle stage 7 % slower, level 2 the same.
    const std::size_t known = std::min(sorted, feasible), window_end = std::min(known, next + 4 * want);
    const double companion_bound = stage.vector_slots() >= soa::kLanePadding ? -std::numeric_limits<double>::infinity()
                                   : window_end >= feasible ? std::numeric_limits<double>::infinity()
                                   : window_end < known   ? bound[window_end]
                                   : window_end > next    ? bound[window_end - 1]
                                                          : -std::numeric_limits<double>::infinity();
    if (!wanted.empty()) {
      timed(stats.obstacles_ms, [&] { stage.evaluate_slots(wanted, &ran, companion_bound); });
      ++stats.rounds;
    }
    for (std::uint32_t s : ran) {  // final now: exact costs, or +inf where the screen proved a collision
      if (batch.is_padding(s) || !batch.feasible[s]) continue;
      if (!std::isfinite(batch.total_cost[s])) {
        tail.push_back(s);
      } else {
        heap.push_back(s);
        std::push_heap(heap.begin(), heap.end(), after);
      }
    }
    while (next < feasible && (ensure_sorted(next), stage.evaluated(order[next]))) ++next;
    // Every candidate that has not run costs at least `limit`: cheaper exact costs are final in the order.
    const bool all_ran = next >= feasible;
    const double limit = all_ran ? std::numeric_limits<double>::infinity() : bound[next];
    ready.clear();
    while (!heap.empty() && (all_ran || batch.total_cost[heap.front()] < limit)) {
      std::pop_heap(heap.begin(), heap.end(), after);
      ready.push_back(heap.back());
      heap.pop_back();
    }
    if (all_ran) {
      std::sort(tail.begin(), tail.end(), before);
      ready.insert(ready.end(), tail.begin(), tail.end());
    }
    if (funnel.walk(ready) || all_ran) break;
    // Grows only while rounds are cut by it, and never past the batch (a round cut by the cheapest exact cost
    // leaves it: doubling every round overflowed after 64 of them), nor past a sixteenth of the feasible
    // candidates (at least 32): the round that finds the cheapest exact cost runs the vectors of every candidate
    // it took, and on the reference workload with obstacles ahead (the cheapest candidates proven collisions) a
    // round of 64 at level 2 screened 45 vectors where rounds of at most 32 screen 38 (level 4: 326 -> 307;
    // level 5, whose rounds are larger than that, the same).
    const std::size_t round_cap = std::max<std::size_t>(32, feasible / 16);
    if (wanted.size() >= want) want = std::min({2 * want, std::max(want, round_cap), feasible});
  }
  stats.vectors_evaluated = stage.evaluated_vectors(), stats.vectors = stage.vectors();
  stats.vectors_screened = stage.screened_vectors();
  stats.ordered = sorted;
  if (funnel.result().outcome == FunnelOutcome::optimal) return std::move(funnel.result());
  if (o.optimal_only) {
    funnel.set_total_time();
    return std::move(funnel.result());
  }
  // Nothing passed: the emergency choice over every exact cost.
  timed(stats.obstacles_ms, [&] { stage.evaluate_rest(); });
  stats.vectors_evaluated = stage.evaluated_vectors(), stats.vectors_screened = stage.screened_vectors();
  timed(stats.order_ms, [&] { kernels::order_trajectories(batch, order, executor, ordering); });
  stats.ordered = order.size();
  std::vector<std::uint32_t> all_feasible;
  for (std::uint32_t s : order)
    if (batch.feasible[s]) all_feasible.push_back(s);
  return std::move(funnel.emergency(order, all_feasible));
}

}  // namespace fastfrenet::planner
