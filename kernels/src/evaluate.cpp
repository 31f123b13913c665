#include "fastfrenet/kernels/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/pipeline.hpp"
#include "kernel_table.hpp"

namespace fastfrenet::kernels {
namespace {

bool cpu_has(Isa isa) noexcept {
#if defined(__x86_64__) || defined(__i386__)
  switch (isa) {
    case Isa::scalar:
    case Isa::best: return true;
    case Isa::avx2:
#if defined(FASTFRENET_HAVE_AVX2)
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case Isa::avx512:
#if defined(FASTFRENET_HAVE_AVX512)
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("fma");
#else
      return false;
#endif
  }
  return false;
#else
  return isa == Isa::scalar;
#endif
}

GroupKernel pick_kernel(Backend backend) { return detail::kernel_set(backend).evaluate; }

/// Literal messages: nothing is built unless the check fails (validation runs every call).
void require(bool ok, const char* message) {
  if (!ok) throw InvalidInput(message);
}

/// Lazy variant for loops: the message is only built on failure.
template <class F>
  requires std::is_invocable_r_v<std::string, F>
void require(bool ok, F&& message) {
  if (!ok) throw InvalidInput(message());
}

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

namespace detail {

KernelSet kernel_set(Backend backend) {
  if (backend.isa == Isa::best) backend.isa = best_isa();
  if (!isa_supported(backend.isa)) {
    throw InvalidInput("backend ISA '" + std::string(isa_name(backend.isa)) +
                       "' is not supported by this CPU or build (best available: " +
                       std::string(isa_name(best_isa())) + ")");
  }
  const bool f32 = backend.precision == Precision::float32;
  switch (backend.isa) {
    case Isa::scalar:
      return f32 ? KernelSet{evaluate_groups_scalar_f32, obstacle_groups_scalar_f32, screen_groups_scalar_f32, 1}
                 : KernelSet{evaluate_groups_scalar_f64, obstacle_groups_scalar_f64, screen_groups_scalar_f64, 1};
#if defined(FASTFRENET_HAVE_AVX2)
    case Isa::avx2:
      return f32 ? KernelSet{evaluate_groups_avx2_f32, obstacle_groups_avx2_f32, screen_groups_avx2_f32, 8}
                 : KernelSet{evaluate_groups_avx2_f64, obstacle_groups_avx2_f64, screen_groups_avx2_f64, 4};
#endif
#if defined(FASTFRENET_HAVE_AVX512)
    case Isa::avx512:
      return f32 ? KernelSet{evaluate_groups_avx512_f32, obstacle_groups_avx512_f32, screen_groups_avx512_f32, 16}
                 : KernelSet{evaluate_groups_avx512_f64, obstacle_groups_avx512_f64, screen_groups_avx512_f64, 8};
#endif
    default: break;
  }
  throw InvalidInput("backend ISA not compiled in");
}

}  // namespace detail

bool isa_supported(Isa isa) noexcept {
  if (isa == Isa::best) return true;
  if (!cpu_has(isa)) return false;
  const char* env = std::getenv("FASTFRENET_ISA");
  if (env == nullptr) return true;
  const std::string cap(env);
  const int cap_rank = cap == "scalar" ? 0 : cap == "avx2" ? 1 : 2;
  return static_cast<int>(isa) <= cap_rank;
}

std::size_t backend_lane_width(Backend backend) { return detail::kernel_set(backend).lanes; }

Isa best_isa() noexcept {
  if (isa_supported(Isa::avx512)) return Isa::avx512;
  if (isa_supported(Isa::avx2)) return Isa::avx2;
  return Isa::scalar;
}

std::string_view isa_name(Isa isa) noexcept {
  switch (isa) {
    case Isa::scalar: return "scalar";
    case Isa::avx2: return "avx2";
    case Isa::avx512: return "avx512";
    case Isa::best: return "best";
  }
  return "?";
}

std::string_view precision_name(Precision p) noexcept { return p == Precision::float32 ? "float" : "double"; }

void validate(const ReferencePathView& path, const EvaluationSettings& st) {
  require(!path.segments.empty() && path.spacing > 0.0 && std::isfinite(path.length),
          "reference path has no segments (it needs at least 2 distinct points)");
  // The lookups read each segment's curvature polynomials (PathSegment::kappa, dkappa), which the producer derives
  // from theta: a producer that forgot would give wrong curvatures silently, so the end segments are checked.
  for (const PathSegment* seg : {&path.segments.front(), &path.segments.back()}) {
    PathSegment derived = *seg;
    set_derivative_coefficients(derived);
    require(std::memcmp(derived.kappa, seg->kappa, sizeof(seg->kappa)) == 0 &&
                std::memcmp(derived.dkappa, seg->dkappa, sizeof(seg->dkappa)) == 0,
            "reference path segments lack their curvature coefficients (call set_derivative_coefficients after "
            "setting theta)");
  }
  require(std::isfinite(st.grid.dt) && st.grid.dt > 0.0,
          [&] { return "time step dt must be finite and > 0, got " + str(st.grid.dt); });
  require(st.grid.points >= 2 && st.grid.points <= kMaxPoints,
          [&] { return "number of time points must be in [2, " + std::to_string(kMaxPoints) + "], got " +
              std::to_string(st.grid.points); });
  const auto& l = st.limits;
  require(std::isfinite(l.a_max) && l.a_max > 0.0,
          [&] { return "a_max must be finite and > 0, got " + str(l.a_max); });
  require(std::isfinite(l.v_switch) && l.v_switch > 0.0,
          [&] { return "v_switch must be finite and > 0, got " + str(l.v_switch); });
  require(std::isfinite(l.kappa_max) && l.kappa_max > 0.0,
          [&] { return "kappa_max must be finite and > 0, got " + str(l.kappa_max); });
  require(std::isfinite(l.kappa_dot_max) && l.kappa_dot_max > 0.0,
          [&] { return "kappa_dot_max must be finite and > 0, got " + str(l.kappa_dot_max); });
  for (std::size_t k = 0; k < soa::kNumCostTerms; ++k) {
    const double w = st.weights.weight[k];
    require(std::isfinite(w) && w >= 0.0,
          [&] { return "cost weight '" + std::string(soa::cost_term_name(static_cast<soa::CostTerm>(k))) +
                                              "' must be finite and >= 0, got " + str(w); });
  }
  require(std::isfinite(st.weights.desired_velocity), "desired velocity must be finite");
  require(std::isfinite(st.weights.desired_offset), "desired lateral offset must be finite");
}

void validate_batch(const soa::TrajectoryBatch& b, const ReferencePathView& path, const EvaluationSettings& st) {
  require(b.group_size() > 0 && b.trajectory_count > 0, "trajectory batch is empty (zero samples)");
  // The initial state must lie on the path and on the near side of its centre of curvature.
  const scalar::ReferenceSample ref = scalar::sample_reference(path, b.s0, false);
  require(std::isfinite(b.s0) && ref.in_range, [&] {
    return "initial state is off the reference path: s0 = " + str(b.s0) + ", path covers [" + str(path.s_begin) +
           ", " + str(path.s_begin + path.length) + "]";
  });
  for (double c : b.lat_initial) require(std::isfinite(c), "initial lateral state is not finite");
  for (double c : b.lat_initial_arc) require(std::isfinite(c), "initial lateral state (arc length) is not finite");
  const double d0 = b.lat_initial[0];
  require(std::isfinite(d0) && 1.0 - ref.kappa * d0 > kMinOneKrD, [&] {
    return "initial state is off the reference path: d0 = " + str(d0) +
           " is beyond the centre of curvature (kappa_r = " + str(ref.kappa) + ")";
  });
  const double horizon = st.grid.horizon();
  for (std::size_t g = 0; g < b.group_size(); ++g) {
    const double t1 = b.group_t1[g];
    const auto group = [g] { return "group " + std::to_string(g) + ": "; };
    require(std::isfinite(t1) && t1 > 0.0 && t1 <= horizon + 1e-9,
            [&] { return group() + "t1 must be in (0, T = " + str(horizon) + "], got " + str(t1); });
    for (const auto& c : b.group_lon)
      require(std::isfinite(c[g]), [&] { return group() + "longitudinal coefficient is not finite"; });
    require(std::isfinite(b.group_s1[g]) && std::isfinite(b.group_v1[g]) && std::isfinite(b.group_a1[g]) &&
                std::isfinite(b.group_u1[g]),
            [&] { return group() + "longitudinal end state is not finite"; });
    require(b.group_mode[g] <= static_cast<std::uint8_t>(soa::LateralMode::arc_length),
            [&] { return group() + "unknown lateral mode"; });
    require(b.group_mode[g] != static_cast<std::uint8_t>(soa::LateralMode::arc_length) || b.lat_initial_arc[0] == d0,
            [&] { return group() + "arc-length mode, but lat_initial_arc[0] is not the initial offset lat_initial[0]"; });
    const std::size_t lb = b.group_lateral_begin[g];
    require(lb % soa::kLanePadding == 0 && lb + soa::pad_to_lanes(b.group_count[g]) <= b.lateral_size(),
            [&] { return group() + "lateral slots out of range"; });
  }
}

BatchPointers batch_pointers(soa::TrajectoryBatch& b) {
  BatchPointers p{};
  p.s0 = b.s0;
  p.group_t1 = b.group_t1.data();
  p.lat_initial = b.lat_initial;
  p.lat_initial_arc = b.lat_initial_arc;
  for (int k = 0; k < 6; ++k) p.group_lon[k] = b.group_lon[k].data();
  for (int k = 0; k < 3; ++k) p.lat[k] = b.lat[k].data();
  p.group_s1 = b.group_s1.data(), p.group_v1 = b.group_v1.data(), p.group_a1 = b.group_a1.data();
  p.group_u1 = b.group_u1.data();
  p.group_mode = b.group_mode.data();
  p.group_slot_begin = b.group_slot_begin.data(), p.group_count = b.group_count.data();
  p.group_lateral_begin = b.group_lateral_begin.data();
  p.slot_group = b.slot_group.data();
  p.group_size = b.group_size();
  p.lat_d1 = b.lat_d1.data(), p.lat_d1_u = b.lat_d1_u.data(), p.lat_d1_uu = b.lat_d1_uu.data();
  for (std::size_t k = 0; k < soa::kNumChecks; ++k) p.first_violation[k] = b.first_violation[k].data();
  p.feasible = b.feasible.data();
  for (std::size_t k = 0; k < soa::kNumCostTerms; ++k) p.cost[k] = b.cost[k].empty() ? nullptr : b.cost[k].data();
  p.total_cost = b.total_cost.data();
  return p;
}

void evaluate(soa::TrajectoryBatch& batch, const ReferencePathView& path, const EvaluationSettings& settings,
              Backend backend, const Executor* executor) {
  validate(path, settings);
  validate_batch(batch, path, settings);
  const GroupKernel kernel = pick_kernel(backend);
  const BatchPointers bp = batch_pointers(batch);
  detail::for_groups(batch.group_size(), executor,
                     [&](std::size_t g0, std::size_t g1) { kernel(bp, path, settings, nullptr, g0, g1); });
}

void evaluate_states(soa::TrajectoryBatch& batch, std::span<const std::uint32_t> slots,
                     const ReferencePathView& path, const EvaluationSettings& settings, Backend backend,
                     soa::PointStates& out, std::span<const soa::PointQuantity> only) {
  validate(path, settings);
  validate_batch(batch, path, settings);
  const GroupKernel kernel = pick_kernel(backend);
  // Requested slots sorted with their rows: memory in proportion to the request, not to the batch.
  std::vector<std::pair<std::uint32_t, std::int32_t>> requested(slots.size());
  std::vector<std::uint32_t> groups;
  out.resize(slots.size(), settings.grid.points);
  for (std::size_t k = 0; k < slots.size(); ++k) {
    const std::uint32_t s = slots[k];
    require(s < batch.slot_size() && !batch.is_padding(s),
            [&] { return "evaluate_states: slot " + std::to_string(s) + " is not a trajectory of this batch"; });
    requested[k] = {s, static_cast<std::int32_t>(k)};
    out.set_slot(k, s);
    groups.push_back(batch.slot_group[s]);
  }
  std::sort(requested.begin(), requested.end());
  for (std::size_t k = 1; k < requested.size(); ++k)
    require(requested[k].first != requested[k - 1].first,
            [&] { return "evaluate_states: slot " + std::to_string(requested[k].first) + " requested twice"; });
  std::vector<std::uint32_t> sorted_slots(requested.size());
  std::vector<std::int32_t> rows(requested.size());
  for (std::size_t k = 0; k < requested.size(); ++k) sorted_slots[k] = requested[k].first, rows[k] = requested[k].second;
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  const BatchPointers bp = batch_pointers(batch);
  std::uint32_t quantities = only.empty() ? ~0u : 0u;
  for (soa::PointQuantity q : only) quantities |= 1u << static_cast<unsigned>(q);
  const PointSink sink{&out, sorted_slots.data(), rows.data(), sorted_slots.size(), quantities};
  for (std::uint32_t g : groups) kernel(bp, path, settings, &sink, g, g + 1);
}

}  // namespace fastfrenet::kernels
