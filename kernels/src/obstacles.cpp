#include "fastfrenet/kernels/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacle_terms.hpp"
#include "fastfrenet/kernels/owner_boxes.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels {
namespace {

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require(bool ok, const std::string& message) {
  if (!ok) throw InvalidInput(message);
}
/// The same for checks per entry: the message is built only when the check fails (building it eagerly for every
/// prediction entry cost 4-9 ms per planning cycle on scenarios with 40-60 obstacles).
template <class Message>
void require_lazy(bool ok, const Message& message) {
  if (!ok) throw InvalidInput(message());
}

/// Smallest covariance eigenvalue accepted (m^2): a 0.1 mm standard deviation; below it the inverse is meaningless.
constexpr double kMinVariance = 1e-8;

}  // namespace

void ObstacleSteps::resize(std::size_t obstacle_count, std::size_t step_count) {
  obstacles = obstacle_count;
  steps = step_count;
  const std::size_t n = obstacle_count * step_count;
  for (auto* c : {&x, &y, &cov_xx, &cov_xy, &cov_yy}) c->assign(n, 0.0);
  present.assign(n, 0);
  ids.clear();
  inv_xx.clear(), inv_xy.clear(), inv_yy.clear(), reach.clear();
}

void ObstacleSteps::set(std::size_t o, std::size_t i, double mean_x, double mean_y, double cxx, double cxy,
                        double cyy) {
  require_lazy(o < obstacles && i < steps, [&] {
    return "obstacle steps: (obstacle " + std::to_string(o) + ", step " + std::to_string(i) + ") is outside " +
           std::to_string(obstacles) + " x " + std::to_string(steps);
  });
  const std::size_t k = index(o, i);
  x[k] = mean_x, y[k] = mean_y, cov_xx[k] = cxx, cov_xy[k] = cxy, cov_yy[k] = cyy;
  present[k] = 1;
  inv_xx.clear();  // not prepared any more
}

void ObstacleSteps::prepare() {
  const std::size_t n = obstacles * steps;
  require(x.size() == n && y.size() == n && cov_xx.size() == n && cov_xy.size() == n && cov_yy.size() == n &&
              present.size() == n,
          "obstacle steps: columns do not match " + std::to_string(obstacles) + " obstacles x " +
              std::to_string(steps) + " steps (call resize first)");
  inv_xx.assign(n, 0.0), inv_xy.assign(n, 0.0), inv_yy.assign(n, 0.0), reach.assign(n, 0.0);
  for (std::size_t o = 0; o < obstacles; ++o) {
    for (std::size_t i = 0; i < steps; ++i) {
      const std::size_t k = index(o, i);
      if (!present[k]) continue;
      const auto where = [&] {
        return "obstacle " + std::to_string(ids.size() == obstacles ? ids[o] : static_cast<std::int64_t>(o)) +
               " at step " + std::to_string(i) + ": ";
      };
      require_lazy(std::isfinite(x[k]) && std::isfinite(y[k]), [&] { return where() + "predicted position is not finite"; });
      const double a = cov_xx[k], b = cov_xy[k], c = cov_yy[k];
      require_lazy(std::isfinite(a) && std::isfinite(b) && std::isfinite(c), [&] { return where() + "covariance is not finite"; });
      // Eigenvalues of [[a, b], [b, c]].
      const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
      const double lo = mean - radius, hi = mean + radius;
      require_lazy(lo >= kMinVariance, [&] {
        return where() + "covariance [[" + str(a) + ", " + str(b) + "], [" + str(b) + ", " + str(c) +
               "]] is not positive definite (smallest eigenvalue " + str(lo) + ", needs >= " + str(kMinVariance) + " m^2)";
      });
      const double det = a * c - b * b;
      inv_xx[k] = c / det, inv_xy[k] = -b / det, inv_yy[k] = a / det;
      reach[k] = kCullSigmas * std::sqrt(hi);
    }
  }
  if (n == 0) inv_xx.clear();
}

ScreenPointers screen_pointers(const soa::TrajectoryBatch& batch, const EvaluationSettings& settings,
                               const CollisionScreenDisks& disks, double half_length, double half_width,
                               std::vector<ScreenVerdict>& verdict) {
  const std::size_t steps = settings.grid.points, intervals = steps > 1 ? steps - 1 : 1;
  require(disks.inner_begin.size() == steps + 1 && disks.outer_begin.size() == intervals + 1,
          "collision screen: the disks do not match the time grid (" + std::to_string(steps) + " points)");
  require(std::isfinite(half_length) && half_length > 0.0 && std::isfinite(half_width) && half_width > 0.0,
          "collision screen: ego half length and width must be finite and > 0");
  verdict.assign(batch.slot_size(), ScreenVerdict::unknown);
  ScreenPointers sp{};
  sp.outer_begin = disks.outer_begin.data(), sp.inner_begin = disks.inner_begin.data();
  sp.outer_x = disks.outer_x.data(), sp.outer_y = disks.outer_y.data(), sp.outer_r = disks.outer_r.data();
  sp.inner_x = disks.inner_x.data(), sp.inner_y = disks.inner_y.data(), sp.inner_r = disks.inner_r.data();
  sp.intervals = intervals, sp.steps = steps;
  // The screen's disks assume the box is longer than wide: swap the names for a wide box (same disks).
  sp.half_length = std::max(half_length, half_width), sp.half_width = std::min(half_length, half_width);
  sp.verdict = reinterpret_cast<std::uint8_t*>(verdict.data());
  // Owners only when they are complete and name obstacles below `owners` (else the stage tests every disk).
  const bool owned = disks.owners > 0 && disks.inner_owner.size() == disks.inner_x.size() &&
                     disks.outer_owner.size() == disks.outer_x.size() &&
                     std::all_of(disks.inner_owner.begin(), disks.inner_owner.end(), [&](std::uint32_t o) { return o < disks.owners; }) &&
                     std::all_of(disks.outer_owner.begin(), disks.outer_owner.end(), [&](std::uint32_t o) { return o < disks.owners; });
  sp.owners = owned ? disks.owners : 0;
  sp.inner_owner = owned ? disks.inner_owner.data() : nullptr;
  sp.outer_owner = owned ? disks.outer_owner.data() : nullptr;
  // A disk's counterpart must be a disk of the step before (the screen reads its centre and radius).
  sp.inner_prev = nullptr;
  if (!disks.inner_prev.empty()) {
    require(disks.inner_prev.size() == disks.inner_x.size(),
            "collision screen: inner_prev has " + std::to_string(disks.inner_prev.size()) + " entries, the inner disks " +
                std::to_string(disks.inner_x.size()));
    for (std::size_t i = 0; i < steps; ++i) {
      const std::uint32_t lo = i > 0 ? disks.inner_begin[i - 1] : 0, span = i > 0 ? disks.inner_begin[i] - lo : 0;
      bool bad = false;  // branch-free over the step's disks (unsigned: q - lo < span means lo <= q < lo + span)
      for (std::uint32_t k = disks.inner_begin[i]; k < disks.inner_begin[i + 1]; ++k)
        bad |= disks.inner_prev[k] != kNoPreviousDisk && disks.inner_prev[k] - lo >= span;
      if (bad)
        for (std::uint32_t k = disks.inner_begin[i]; k < disks.inner_begin[i + 1]; ++k)
          require_lazy(disks.inner_prev[k] == kNoPreviousDisk || disks.inner_prev[k] - lo < span, [&] {
            return "collision screen: inner disk " + std::to_string(k) + " (step " + std::to_string(i) + ") names disk " +
                   std::to_string(disks.inner_prev[k]) + " as its previous one, which is not a disk of the step before";
          });
    }
    sp.inner_prev = disks.inner_prev.data();
  }
  return sp;
}

ObstaclePointers obstacle_pointers(const soa::TrajectoryBatch& batch, const ReferencePathView& path,
                                   const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                                   const ObstacleCostSettings& cs, bool with_screen) {
  validate(path, settings);
  require(batch.group_size() > 0, "obstacle stage: the trajectory batch is empty (zero samples)");
  require(batch.feasible.size() == batch.slot_size() && batch.total_cost.size() == batch.slot_size(),
          "obstacle stage: run evaluate() on the batch first");
  require(obstacles.obstacles == 0 || obstacles.prepared(), "obstacle stage: call ObstacleSteps::prepare() first");
  require(obstacles.obstacles == 0 || obstacles.steps == settings.grid.points,
          "obstacle stage: predictions have " + std::to_string(obstacles.steps) + " steps, the time grid has " +
              std::to_string(settings.grid.points) + " points");
  require(std::isfinite(cs.ego_half_length) && cs.ego_half_length > 0.0 && std::isfinite(cs.ego_half_width) &&
              cs.ego_half_width > 0.0,
          "obstacle stage: ego half length and half width must be finite and > 0");
  require(std::isfinite(cs.min_distance) && cs.min_distance > 0.0 && std::isfinite(cs.min_mahalanobis) &&
              cs.min_mahalanobis > 0.0,
          "obstacle stage: min_distance and min_mahalanobis must be finite and > 0");
  ObstaclePointers op{};
  op.obstacles = obstacles.obstacles, op.steps = obstacles.steps;
  op.x = obstacles.x.data(), op.y = obstacles.y.data();
  op.cov_xx = obstacles.cov_xx.data(), op.cov_xy = obstacles.cov_xy.data(), op.cov_yy = obstacles.cov_yy.data();
  op.inv_xx = obstacles.inv_xx.data(), op.inv_xy = obstacles.inv_xy.data(), op.inv_yy = obstacles.inv_yy.data();
  op.reach = obstacles.reach.data();
  op.present = obstacles.present.data();
  op.half_length = cs.ego_half_length, op.half_width = cs.ego_half_width;
  op.min_distance = cs.min_distance, op.min_mahalanobis = cs.min_mahalanobis;
  using soa::CostTerm;
  op.weights[0] = settings.weights[CostTerm::collision_probability];
  op.weights[1] = settings.weights[CostTerm::distance_to_obstacles];
  op.weights[2] = settings.weights[CostTerm::mahalanobis];
  for (int t = 0; t < 3; ++t) op.terms[t] = cs.all_terms || op.weights[t] > 0.0;
  op.skip_infeasible = cs.skip_infeasible || with_screen;  // the screen judges feasible vectors only
  op.screen = nullptr;
  return op;
}

struct ObstacleStage::Impl {
  soa::TrajectoryBatch* batch = nullptr;
  ReferencePathView path{};
  const EvaluationSettings* settings = nullptr;
  const Executor* executor = nullptr;
  detail::ObstacleKernel kernel = nullptr;
  ObstaclePointers op{};
  ScreenPointers sp{};
  BatchPointers bp{};
  OwnerBoxes boxes;
  // Per vector of the kernel's lane width (`lanes` slots: a search that wants one lane of a vector runs that
  // vector, not the other vectors of its group): done (kNone, kScreened: only the screen ran, its proven lanes are
  // final; kDone); per group; per slot: its terms wanted in this call (ObstaclePointers::want_terms).
  static constexpr std::uint8_t kNone = 0, kScreened = 1, kDone = 2;
  std::vector<std::uint8_t> done, run_now, group_listed, screened_only, want;
  std::vector<std::uint32_t> groups, vectors_now;
  std::size_t count = 0, screened = 0, lanes = 1;

  /// The kernel over `groups` (ascending), the vectors of run_now only, or over the whole batch (`all`); with
  /// `partial`, vectors whose lanes left by the screen are not in `want` stop after it.
  void run(bool all, bool partial) {
    op.groups = all ? nullptr : groups.data();
    op.vectors = all ? nullptr : run_now.data();
    op.want_terms = partial && op.screen != nullptr ? want.data() : nullptr;
    op.screened_only = screened_only.data();
    const std::size_t n = all ? batch->group_size() : groups.size();
    const ObstaclePointers& o = op;
    detail::for_groups(n, executor, [&](std::size_t g0, std::size_t g1) { kernel(bp, path, *settings, o, g0, g1); });
  }
  bool proven(std::uint32_t s) const { return sp.verdict[s] == static_cast<std::uint8_t>(ScreenVerdict::hit); }
  bool final_slot(std::uint32_t s) const {
    const std::uint8_t d = done[s / lanes];
    return d == kDone || (d == kScreened && sp.verdict != nullptr && proven(s));
  }
  void list_vector(std::size_t v) {
    run_now[v] = 1, vectors_now.push_back(static_cast<std::uint32_t>(v));
    const std::uint32_t g = batch->slot_group[v * lanes];  // a vector lies in one group
    if (!group_listed[g]) group_listed[g] = 1, groups.push_back(g);
  }
  /// Runs the listed vectors; `ran` (optional) receives the slots that are final now and were not before.
  void run_listed(bool partial, std::vector<std::uint32_t>* ran) {
    std::sort(groups.begin(), groups.end());  // ascending: neighbouring groups share their lateral bounds
    run(false, partial);
    for (std::uint32_t k : vectors_now) {
      const bool was_screened = done[k] == kScreened;
      done[k] = screened_only[k] ? kScreened : kDone;
      screened_only[k] = 0, run_now[k] = 0;
      count += done[k] == kDone, screened += !was_screened;
      if (ran != nullptr)
        for (std::uint32_t s = k * static_cast<std::uint32_t>(lanes); s < (k + 1) * lanes; ++s)
          if (final_slot(s) && !(was_screened && proven(s))) ran->push_back(s);
    }
    for (std::uint32_t g : groups) group_listed[g] = 0;
  }
};

ObstacleStage::ObstacleStage() : impl_(std::make_unique<Impl>()) {}
ObstacleStage::~ObstacleStage() = default;
ObstacleStage::ObstacleStage(ObstacleStage&&) noexcept = default;
ObstacleStage& ObstacleStage::operator=(ObstacleStage&&) noexcept = default;

void ObstacleStage::begin(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                          const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                          const ObstacleCostSettings& cs, Backend backend, const Executor* executor,
                          const CollisionScreenDisks* screen, std::vector<ScreenVerdict>* verdict,
                          ObstacleStageCounters* counters) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.batch = nullptr;  // not usable until begin() succeeds
  require((screen == nullptr) == (verdict == nullptr), "obstacle stage: a screen needs a verdict vector and back");
  m.op = obstacle_pointers(batch, path, settings, obstacles, cs, screen != nullptr);
  m.op.counters = counters;
  batch.enable_obstacle_terms();
  m.sp = ScreenPointers{};
  if (screen != nullptr) m.sp = screen_pointers(batch, settings, *screen, cs.ego_half_length, cs.ego_half_width, *verdict);
  // Without obstacles and screen there is nothing to run: the terms are 0 (enable_obstacle_terms zero-fills).
  const bool nothing_to_do = obstacles.obstacles == 0 && screen == nullptr;
  const detail::KernelSet kernels = detail::kernel_set(backend);
  m.kernel = kernels.obstacles;
  // Groups begin at multiples of kLanePadding slots, which every lane width divides.
  m.lanes = kernels.lanes;
  m.bp = batch_pointers(batch);
  m.op.screen = screen != nullptr ? &m.sp : nullptr;
  if (!nothing_to_do) m.boxes.build(&m.op, m.op.screen);  // once for every block of groups
  m.op.boxes = &m.boxes;
  m.path = path, m.settings = &settings, m.executor = executor;
  const std::size_t vectors = batch.slot_size() / m.lanes;
  m.done.assign(vectors, nothing_to_do ? Impl::kDone : Impl::kNone);
  m.run_now.assign(vectors, 0);
  m.screened_only.assign(vectors, 0);
  m.want.assign(batch.slot_size(), 0);
  m.group_listed.assign(batch.group_size(), 0);
  m.count = m.screened = nothing_to_do ? vectors : 0;
  m.batch = &batch;
}

void ObstacleStage::evaluate_slots(std::span<const std::uint32_t> slots, std::vector<std::uint32_t>* ran,
                                   double companion_bound) {
  require(impl_ && impl_->batch != nullptr, "obstacle stage: begin() first");
  Impl& m = *impl_;
  m.groups.clear(), m.vectors_now.clear();
  for (std::uint32_t s : slots) {
    require_lazy(s < m.batch->slot_size(), [&] {
      return "obstacle stage: slot " + std::to_string(s) + " is not in the batch (" +
             std::to_string(m.batch->slot_size()) + " slots)";
    });
    const std::size_t v = s / m.lanes;
    if (m.done[v] != Impl::kDone && !m.final_slot(s)) {
      if (!m.run_now[v]) m.list_vector(v);
      m.want[s] = 1;
    }
  }
  // The other vectors of the groups that run, where they hold a feasible slot whose cost (the kernel's lower bound
  // before this stage) is below companion_bound.
  const soa::TrajectoryBatch& batch = *m.batch;
  for (std::size_t k = 0, listed = m.groups.size(); k < listed; ++k) {
    const std::uint32_t g = m.groups[k];
    const std::size_t begin = batch.group_slot_begin[g], end = begin + batch.group_count[g];
    for (std::size_t v = begin / m.lanes; v * m.lanes < end; ++v) {
      if (m.done[v] == Impl::kDone) continue;
      bool wanted = false;
      for (std::size_t s = v * m.lanes; s < std::min(end, (v + 1) * m.lanes); ++s)
        if (batch.feasible[s] != 0 && batch.total_cost[s] < companion_bound && !m.final_slot(static_cast<std::uint32_t>(s)))
          m.want[s] = 1, wanted = true;
      if (wanted && !m.run_now[v]) m.list_vector(v);
    }
  }
  if (!m.vectors_now.empty()) {
    m.run_listed(true, ran);
    for (std::uint32_t k : m.vectors_now)
      std::fill(m.want.begin() + k * m.lanes, m.want.begin() + (k + 1) * m.lanes, 0);
  }
}

void ObstacleStage::evaluate_rest() {
  require(impl_ && impl_->batch != nullptr, "obstacle stage: begin() first");  // also after a move
  Impl& m = *impl_;
  if (m.count == m.done.size()) return;
  if (m.screened == 0) {  // the whole batch in one pass, as evaluate_obstacle_costs
    std::fill(m.done.begin(), m.done.end(), Impl::kDone);
    m.count = m.screened = m.done.size();
    m.run(true, false);
    return;
  }
  m.groups.clear(), m.vectors_now.clear();
  for (std::size_t k = 0; k < m.done.size(); ++k)
    if (m.done[k] != Impl::kDone) m.list_vector(k);
  m.run_listed(false, nullptr);
}

bool ObstacleStage::evaluated(std::uint32_t slot) const noexcept {
  return impl_ && slot / impl_->lanes < impl_->done.size() && impl_->final_slot(slot);
}

std::size_t ObstacleStage::evaluated_vectors() const noexcept { return impl_ ? impl_->count : 0; }
std::size_t ObstacleStage::screened_vectors() const noexcept { return impl_ ? impl_->screened : 0; }
std::size_t ObstacleStage::vectors() const noexcept { return impl_ ? impl_->done.size() : 0; }
std::size_t ObstacleStage::vector_slots() const noexcept { return impl_ ? impl_->lanes : 1; }

void evaluate_obstacle_costs(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                             const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                             const ObstacleCostSettings& cs, Backend backend, const Executor* executor,
                             const CollisionScreenDisks* screen, std::vector<ScreenVerdict>* verdict) {
  ObstacleStage stage;
  stage.begin(batch, path, settings, obstacles, cs, backend, executor, screen, verdict);
  stage.evaluate_rest();
}

ObstacleStageProfile profile_obstacle_stage(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                                            const EvaluationSettings& settings, const ObstacleSteps& obstacles,
                                            const ObstacleCostSettings& cs, Backend backend,
                                            const CollisionScreenDisks* screen, std::vector<ScreenVerdict>* verdict) {
  ObstacleStageProfile profile;
  profile.lane_width = backend_lane_width(backend);
  profile.obstacle.assign(obstacles.obstacles, ProbabilityCounters{});
  ObstacleStageCounters counters;
  counters.obstacle = profile.obstacle.data();
  ObstacleStage stage;
  stage.begin(batch, path, settings, obstacles, cs, backend, nullptr, screen, verdict, &counters);
  stage.evaluate_rest();
  profile.stage = counters;
  profile.stage.obstacle = nullptr;
  return profile;
}

void screen_collisions(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                       const EvaluationSettings& settings, const CollisionScreenDisks& disks, double half_length,
                       double half_width, Backend backend, std::vector<ScreenVerdict>& verdict,
                       const Executor* executor) {
  validate(path, settings);
  require(batch.group_size() > 0 && batch.feasible.size() == batch.slot_size(),
          "collision screen: run evaluate() on a non-empty batch first");
  ScreenPointers sp = screen_pointers(batch, settings, disks, half_length, half_width, verdict);
  OwnerBoxes boxes;
  boxes.build(nullptr, &sp);
  sp.boxes = &boxes;
  const BatchPointers bp = batch_pointers(batch);
  const detail::ScreenKernel kernel = detail::kernel_set(backend).screen;
  detail::for_groups(batch.group_size(), executor,
                     [&](std::size_t g0, std::size_t g1) { kernel(bp, path, settings, sp, g0, g1); });
}

}  // namespace fastfrenet::kernels
