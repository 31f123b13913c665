// The CUDA backend: the fused kernel of kernels/pipeline.hpp with float lanes (one thread per trajectory, one block
// per group, the group's table in shared memory) and the ordering on the device (CUB radix sort of the feasible
// trajectories' costs). The math is the CPU's, instantiated for the device: nothing here re-derives it.

#define FASTFRENET_TARGET cuda_device
#include "group_block.hpp"

#include <cub/device/device_radix_sort.cuh>
#include <cuda_runtime.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <string>

#include "fastfrenet/kernels/batch_pointers.hpp"
#include "fastfrenet/kernels/cuda/evaluator.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/evaluate.hpp"

namespace fastfrenet::kernels::cuda {
namespace dev = fastfrenet::kernels::cuda_device;
namespace {

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw InvalidInput(std::string("cuda: ") + what + ": " + cudaGetErrorString(e));
}

using dev::BlockTables;
using dev::DeviceParams;
// Static shared memory is limited to 48 KB per block (44,160 bytes at kMaxPoints in float).
static_assert(sizeof(BlockTables) <= 48 * 1024, "the block's tables must fit the static shared-memory limit");

__global__ void fused_groups(const DeviceParams* params) {
  __shared__ BlockTables shared;
  const DeviceParams& p = *params;
  const std::size_t g = blockIdx.x;
  const std::size_t n = p.settings.grid.points;
  if (threadIdx.x == 0) dev::block_begin(p, g, shared);
  __syncthreads();
  for (std::size_t i = threadIdx.x; i < n; i += blockDim.x)
    if (!dev::block_point(p, g, i, shared)) atomicMin(&shared.path_bad, static_cast<unsigned>(i));
  __syncthreads();
  const std::size_t count = p.b.group_count[g];
  for (std::size_t j = threadIdx.x; j < count; j += blockDim.x) dev::block_lane(p, g, j, shared);
}

/// Sort keys (total cost of feasible trajectories, +inf otherwise) and values (slots); counts the feasible.
__global__ void order_keys(const DeviceParams* params, double* keys, std::uint32_t* values, unsigned* feasible) {
  const DeviceParams& p = *params;
  const std::uint32_t s = blockIdx.x * blockDim.x + threadIdx.x;
  if (s >= p.slots) return;
  bool ok = false;
  keys[s] = dev::order_key(p, s, ok);
  values[s] = s;
  if (ok) atomicAdd(feasible, 1u);
}

/// One allocation (device memory or pinned host memory) that grows, never shrinks, and is reused.
template <cudaError_t (*Allocate)(void**, std::size_t), cudaError_t (*Release)(void*)>
struct GrowingBuffer {
  void* ptr = nullptr;
  std::size_t bytes = 0;
  bool reserve(std::size_t n) {  // true when it had to reallocate
    if (n <= bytes) return false;
    if (ptr) Release(ptr);
    ptr = nullptr, bytes = 0;
    check(Allocate(&ptr, n), "allocation");
    bytes = n;
    return true;
  }
  ~GrowingBuffer() {
    if (ptr) Release(ptr);
  }
};
cudaError_t device_alloc(void** p, std::size_t n) { return cudaMalloc(p, n); }
cudaError_t pinned_alloc(void** p, std::size_t n) { return cudaMallocHost(p, n); }
using DeviceBuffer = GrowingBuffer<device_alloc, cudaFree>;
using PinnedBuffer = GrowingBuffer<pinned_alloc, cudaFreeHost>;

/// Byte layout of the uploaded inputs and the downloaded results in one staging buffer each.
struct Layout {
  std::size_t params = 0, segments = 0, group_t1 = 0, group_lon = 0, group_s1 = 0, group_v1 = 0, group_a1 = 0,
              group_u1 = 0, group_mode = 0, slot_begin = 0, count = 0, lateral_begin = 0, slot_group = 0, lat = 0,
              lat_d1 = 0, lat_d1_u = 0, lat_d1_uu = 0, present = 0, points = 0, inner_begin = 0, inner_prev = 0, outer_begin = 0,
              disks = 0, input_bytes = 0;
  // Results (device-only columns, downloaded when write_back).
  std::size_t first_violation = 0, feasible = 0, cost = 0, total_cost = 0, verdict = 0, result_bytes = 0;
  // Ordering scratch.
  std::size_t keys = 0, values = 0, keys_out = 0, values_out = 0, feasible_count = 0, sort_temp = 0, sort_temp_bytes = 0,
              scratch_bytes = 0;
};

std::size_t align256(std::size_t x) { return (x + 255) / 256 * 256; }

}  // namespace

bool available() noexcept {
  int n = 0;
  return cudaGetDeviceCount(&n) == cudaSuccess && n > 0;
}

std::string device_description() {
  int n = 0;
  const cudaError_t e = cudaGetDeviceCount(&n);
  if (e != cudaSuccess) return std::string("no CUDA device: ") + cudaGetErrorString(e);
  if (n == 0) return "no CUDA device";
  cudaDeviceProp prop{};
  if (cudaGetDeviceProperties(&prop, 0) != cudaSuccess) return "CUDA device 0: properties unavailable";
  return std::string(prop.name) + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) + ", " +
         std::to_string(prop.multiProcessorCount) + " SMs)";
}

struct Evaluator::Impl {
  Options options;
  cudaStream_t stream = nullptr;
  cudaEvent_t start = nullptr, uploaded = nullptr, evaluated = nullptr, ordered = nullptr, done = nullptr;
  DeviceBuffer inputs, results, scratch;
  PinnedBuffer staging_in, staging_out;
  Layout layout;
  // The captured graph and the shape it was captured for.
  cudaGraph_t graph = nullptr;
  cudaGraphExec_t graph_exec = nullptr;
  std::size_t graph_key[5] = {0, 0, 0, 0, 0};
  bool graph_write_back = false;
  std::size_t graph_take = 0;

  ~Impl() {
    if (graph_exec) cudaGraphExecDestroy(graph_exec);
    if (graph) cudaGraphDestroy(graph);
    for (cudaEvent_t ev : {start, uploaded, evaluated, ordered, done})
      if (ev) cudaEventDestroy(ev);
    if (stream) cudaStreamDestroy(stream);
  }

  void drop_graph() {
    if (graph_exec) cudaGraphExecDestroy(graph_exec), graph_exec = nullptr;
    if (graph) cudaGraphDestroy(graph), graph = nullptr;
  }

  /// The work of one call on `stream`: upload, kernel, ordering keys, sort, download.
  unsigned block_threads = 64;  ///< one thread per trajectory of the largest group, in whole warps

  void enqueue(std::size_t groups, std::size_t slots, std::size_t take, bool write_back) {
    const Layout& L = layout;
    auto* din = static_cast<char*>(inputs.ptr);
    auto* dres = static_cast<char*>(results.ptr);
    auto* dscr = static_cast<char*>(scratch.ptr);
    check(cudaEventRecord(start, stream), "event");
    check(cudaMemcpyAsync(din, staging_in.ptr, L.input_bytes, cudaMemcpyHostToDevice, stream), "upload");
    check(cudaMemsetAsync(dscr + L.feasible_count, 0, sizeof(unsigned), stream), "memset");
    // Padding slots are never evaluated on the device: they read infeasible, with zero costs.
    check(cudaMemsetAsync(dres, 0, L.result_bytes, stream), "memset");
    check(cudaEventRecord(uploaded, stream), "event");
    const auto* params = reinterpret_cast<const DeviceParams*>(din + L.params);
    fused_groups<<<static_cast<unsigned>(groups), block_threads, 0, stream>>>(params);
    check(cudaGetLastError(), "fused kernel launch");
    check(cudaEventRecord(evaluated, stream), "event");
    const unsigned threads = 256, blocks = static_cast<unsigned>((slots + threads - 1) / threads);
    order_keys<<<blocks, threads, 0, stream>>>(params, reinterpret_cast<double*>(dscr + L.keys),
                                               reinterpret_cast<std::uint32_t*>(dscr + L.values),
                                               reinterpret_cast<unsigned*>(dscr + L.feasible_count));
    check(cudaGetLastError(), "ordering kernel launch");
    std::size_t temp = L.sort_temp_bytes;
    check(cub::DeviceRadixSort::SortPairs(dscr + L.sort_temp, temp, reinterpret_cast<const double*>(dscr + L.keys),
                                          reinterpret_cast<double*>(dscr + L.keys_out),
                                          reinterpret_cast<const std::uint32_t*>(dscr + L.values),
                                          reinterpret_cast<std::uint32_t*>(dscr + L.values_out),
                                          static_cast<int>(slots), 0, 64, stream),
          "radix sort");
    check(cudaEventRecord(ordered, stream), "event");
    // Results: the first `take` sorted keys and slots (only the best k come back), the feasible count, optionally
    // the per-slot columns.
    auto* out = static_cast<char*>(staging_out.ptr);
    check(cudaMemcpyAsync(out, dscr + L.keys_out, take * sizeof(double), cudaMemcpyDeviceToHost, stream), "download");
    check(cudaMemcpyAsync(out + align256(slots * sizeof(double)), dscr + L.values_out, take * sizeof(std::uint32_t),
                          cudaMemcpyDeviceToHost, stream),
          "download");
    check(cudaMemcpyAsync(out + align256(slots * sizeof(double)) + align256(slots * sizeof(std::uint32_t)),
                          dscr + L.feasible_count, sizeof(unsigned), cudaMemcpyDeviceToHost, stream),
          "download");
    if (write_back)
      check(cudaMemcpyAsync(out + result_offset(slots), dres, L.result_bytes, cudaMemcpyDeviceToHost, stream),
            "download");
    check(cudaEventRecord(done, stream), "event");
  }

  static std::size_t result_offset(std::size_t slots) {
    return align256(slots * sizeof(double)) + align256(slots * sizeof(std::uint32_t)) + 256;
  }
};

Evaluator::Evaluator() : Evaluator(Options{}) {}

Evaluator::Evaluator(Options options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  if (!available()) throw InvalidInput("cuda: " + device_description());
  check(cudaSetDevice(options.device), "select device");
  check(cudaStreamCreateWithFlags(&impl_->stream, cudaStreamNonBlocking), "stream");
  for (cudaEvent_t* ev : {&impl_->start, &impl_->uploaded, &impl_->evaluated, &impl_->ordered, &impl_->done})
    check(cudaEventCreate(ev), "event");
}

Evaluator::~Evaluator() = default;

Results Evaluator::evaluate(soa::TrajectoryBatch& batch, const ReferencePathView& path,
                            const EvaluationSettings& settings, std::size_t k, bool write_back,
                            const ObstacleSteps* obstacles, const ObstacleCostSettings& obstacle_settings,
                            const CollisionScreenDisks* screen, std::vector<ScreenVerdict>* verdicts) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(path, settings);
  validate_batch(batch, path, settings);
  // The obstacle stage's checks need the batch's result columns sized as evaluate() leaves them.
  if (batch.feasible.size() != batch.slot_size()) batch.feasible.assign(batch.slot_size(), 0);
  if (batch.total_cost.size() != batch.slot_size()) batch.total_cost.assign(batch.slot_size(), 0.0);
  if ((screen == nullptr) != (verdicts == nullptr)) throw InvalidInput("cuda: a screen needs a verdict vector and back");
  write_back = write_back || screen != nullptr;  // the verdicts come back with the per-slot results
  if (screen != nullptr && obstacles == nullptr)
    throw InvalidInput("cuda: the collision screen runs in the obstacle pass: give obstacles (an empty ObstacleSteps will do)");
  ObstaclePointers ob{};
  const bool with_obstacles = obstacles != nullptr;
  if (with_obstacles) ob = obstacle_pointers(batch, path, settings, *obstacles, obstacle_settings, screen != nullptr);
  const std::size_t obstacle_points = with_obstacles ? ob.obstacles * ob.steps : 0;
  ScreenPointers sp{};
  if (screen != nullptr)
    sp = screen_pointers(batch, settings, *screen, obstacle_settings.ego_half_length, obstacle_settings.ego_half_width,
                         *verdicts);
  const std::size_t inner = screen ? screen->inner_x.size() : 0, outer = screen ? screen->outer_x.size() : 0;
  Impl& m = *impl_;
  const std::size_t groups = batch.group_size(), slots = batch.slot_size(), lateral = batch.lateral_size();
  const std::size_t segments = path.segments.size();

  // Layout of the inputs (offsets into one buffer) and the results.
  Layout L;
  std::size_t at = 0;
  auto put = [&](std::size_t bytes) {
    const std::size_t here = at;
    at = align256(at + bytes);
    return here;
  };
  L.params = put(sizeof(DeviceParams));
  L.segments = put(segments * sizeof(PathSegment));
  L.group_t1 = put(groups * sizeof(double));
  L.group_lon = put(6 * align256(groups * sizeof(double)));
  L.group_s1 = put(groups * sizeof(double));
  L.group_v1 = put(groups * sizeof(double));
  L.group_a1 = put(groups * sizeof(double));
  L.group_u1 = put(groups * sizeof(double));
  L.group_mode = put(groups);
  L.slot_begin = put(groups * sizeof(std::uint32_t));
  L.count = put(groups * sizeof(std::uint32_t));
  L.lateral_begin = put(groups * sizeof(std::uint32_t));
  L.slot_group = put(slots * sizeof(std::uint32_t));
  L.lat = put(3 * align256(lateral * sizeof(double)));
  L.lat_d1 = put(lateral * sizeof(double));
  L.lat_d1_u = put(lateral * sizeof(double));
  L.lat_d1_uu = put(lateral * sizeof(double));
  L.present = put(obstacle_points);
  L.points = put(obstacle_points * sizeof(dev::ObstaclePoint<float>));
  L.inner_begin = put(screen ? screen->inner_begin.size() * 4 : 0);
  L.inner_prev = put(screen ? screen->inner_prev.size() * 4 : 0);
  L.outer_begin = put(screen ? screen->outer_begin.size() * 4 : 0);
  L.disks = put(3 * align256(inner * sizeof(double)) + 3 * align256(outer * sizeof(double)));
  L.input_bytes = at;
  at = 0;
  L.first_violation = put(soa::kNumChecks * align256(slots * sizeof(std::int16_t)));
  L.feasible = put(slots);
  L.cost = put(soa::kNumCostTerms * align256(slots * sizeof(float)));
  L.total_cost = put(slots * sizeof(double));
  L.verdict = put(slots);
  L.result_bytes = at;
  at = 0;
  L.keys = put(slots * sizeof(double));
  L.values = put(slots * sizeof(std::uint32_t));
  L.keys_out = put(slots * sizeof(double));
  L.values_out = put(slots * sizeof(std::uint32_t));
  L.feasible_count = put(sizeof(unsigned));
  std::size_t temp = 0;
  check(cub::DeviceRadixSort::SortPairs(nullptr, temp, static_cast<const double*>(nullptr), static_cast<double*>(nullptr),
                                        static_cast<const std::uint32_t*>(nullptr), static_cast<std::uint32_t*>(nullptr),
                                        static_cast<int>(slots), 0, 64, m.stream),
        "radix sort size");
  L.sort_temp = put(temp);
  L.sort_temp_bytes = temp;
  L.scratch_bytes = at;
  m.layout = L;
  bool moved = m.inputs.reserve(L.input_bytes);
  moved |= m.results.reserve(L.result_bytes);
  moved |= m.scratch.reserve(L.scratch_bytes);
  moved |= m.staging_in.reserve(L.input_bytes);
  moved |= m.staging_out.reserve(Impl::result_offset(slots) + L.result_bytes);

  // Stage the inputs in pinned memory (one copy to the device).
  auto* h = static_cast<char*>(m.staging_in.ptr);
  auto* d = static_cast<char*>(m.inputs.ptr);
  auto* r = static_cast<char*>(m.results.ptr);
  auto copy = [&](std::size_t off, const void* src, std::size_t bytes) {
    if (bytes) std::memcpy(h + off, src, bytes);
    return reinterpret_cast<const void*>(d + off);
  };
  DeviceParams p{};
  BatchPointers& b = p.b;
  b.s0 = batch.s0;
  b.lat_initial = batch.lat_initial;
  b.lat_initial_arc = batch.lat_initial_arc;
  b.group_t1 = static_cast<const double*>(copy(L.group_t1, batch.group_t1.data(), groups * sizeof(double)));
  for (int c = 0; c < 6; ++c)
    b.group_lon[c] = static_cast<const double*>(
        copy(L.group_lon + c * align256(groups * sizeof(double)), batch.group_lon[c].data(), groups * sizeof(double)));
  b.group_s1 = static_cast<const double*>(copy(L.group_s1, batch.group_s1.data(), groups * sizeof(double)));
  b.group_v1 = static_cast<const double*>(copy(L.group_v1, batch.group_v1.data(), groups * sizeof(double)));
  b.group_a1 = static_cast<const double*>(copy(L.group_a1, batch.group_a1.data(), groups * sizeof(double)));
  b.group_u1 = static_cast<const double*>(copy(L.group_u1, batch.group_u1.data(), groups * sizeof(double)));
  b.group_mode = static_cast<const std::uint8_t*>(copy(L.group_mode, batch.group_mode.data(), groups));
  b.group_slot_begin = static_cast<const std::uint32_t*>(copy(L.slot_begin, batch.group_slot_begin.data(), groups * 4));
  b.group_count = static_cast<const std::uint32_t*>(copy(L.count, batch.group_count.data(), groups * 4));
  b.group_lateral_begin = static_cast<const std::uint32_t*>(copy(L.lateral_begin, batch.group_lateral_begin.data(), groups * 4));
  b.slot_group = static_cast<const std::uint32_t*>(copy(L.slot_group, batch.slot_group.data(), slots * 4));
  for (int c = 0; c < 3; ++c)
    b.lat[c] = static_cast<const double*>(
        copy(L.lat + c * align256(lateral * sizeof(double)), batch.lat[c].data(), lateral * sizeof(double)));
  b.lat_d1 = static_cast<const double*>(copy(L.lat_d1, batch.lat_d1.data(), lateral * sizeof(double)));
  b.lat_d1_u = static_cast<const double*>(copy(L.lat_d1_u, batch.lat_d1_u.data(), lateral * sizeof(double)));
  b.lat_d1_uu = static_cast<const double*>(copy(L.lat_d1_uu, batch.lat_d1_uu.data(), lateral * sizeof(double)));
  for (std::size_t c = 0; c < soa::kNumChecks; ++c)
    b.first_violation[c] = reinterpret_cast<std::int16_t*>(r + L.first_violation + c * align256(slots * 2));
  b.feasible = reinterpret_cast<std::uint8_t*>(r + L.feasible);
  for (std::size_t c = 0; c < soa::kNumCostTerms; ++c) b.cost[c] = reinterpret_cast<float*>(r + L.cost + c * align256(slots * 4));
  b.total_cost = reinterpret_cast<double*>(r + L.total_cost);
  p.path = path;
  p.path.segments = std::span<const PathSegment>(
      static_cast<const PathSegment*>(copy(L.segments, path.segments.data(), segments * sizeof(PathSegment))), segments);
  p.settings = settings;
  p.slots = static_cast<std::uint32_t>(slots);
  p.with_obstacles = with_obstacles;
  if (with_obstacles) {
    p.ob = ob;  // scalars; the device reads only `present` and the float points
    p.ob.x = p.ob.y = p.ob.cov_xx = p.ob.cov_xy = p.ob.cov_yy = p.ob.inv_xx = p.ob.inv_xy = p.ob.inv_yy = p.ob.reach = nullptr;
    p.ob.present = static_cast<const std::uint8_t*>(copy(L.present, obstacles->present.data(), obstacle_points));
    dev::convert_obstacle_points(ob, reinterpret_cast<dev::ObstaclePoint<float>*>(h + L.points));
    p.points = reinterpret_cast<const dev::ObstaclePoint<float>*>(d + L.points);
  }
  if (screen != nullptr) {
    p.screen = sp;
    p.screen.inner_begin = static_cast<const std::uint32_t*>(copy(L.inner_begin, screen->inner_begin.data(), screen->inner_begin.size() * 4));
    p.screen.inner_prev = sp.inner_prev == nullptr ? nullptr
                          : static_cast<const std::uint32_t*>(copy(L.inner_prev, screen->inner_prev.data(), screen->inner_prev.size() * 4));
    p.screen.outer_begin = static_cast<const std::uint32_t*>(copy(L.outer_begin, screen->outer_begin.data(), screen->outer_begin.size() * 4));
    std::size_t off = L.disks;
    auto disk = [&](const std::vector<double>& v) {
      const auto* dp = static_cast<const double*>(copy(off, v.data(), v.size() * sizeof(double)));
      off += align256(v.size() * sizeof(double));
      return dp;
    };
    p.screen.inner_x = disk(screen->inner_x), p.screen.inner_y = disk(screen->inner_y), p.screen.inner_r = disk(screen->inner_r);
    p.screen.outer_x = disk(screen->outer_x), p.screen.outer_y = disk(screen->outer_y), p.screen.outer_r = disk(screen->outer_r);
    p.screen.verdict = reinterpret_cast<std::uint8_t*>(r + L.verdict);
    // ob.screen: the device address of p.screen inside the uploaded parameters.
    p.ob.screen = reinterpret_cast<const ScreenPointers*>(d + L.params + offsetof(DeviceParams, screen));
  }
  std::memcpy(h + L.params, &p, sizeof p);

  // Run: replay the captured graph when the shape is the one it was captured for, else (re)capture or run plainly.
  std::uint32_t widest = 1;
  for (std::size_t g = 0; g < groups; ++g) widest = std::max(widest, batch.group_count[g]);
  const unsigned threads = std::min<unsigned>(1024, (widest + 31) / 32 * 32);
  const bool relaunch = threads != m.block_threads;
  m.block_threads = threads;
  const std::size_t key[5] = {groups, slots, lateral, segments * 4 + (with_obstacles ? 1 : 0) + (screen ? 2 : 0),
                              (obstacle_points * 1000003u + inner * 1009u + outer) ^ reinterpret_cast<std::size_t>(m.inputs.ptr)};
  const std::size_t take = k == 0 ? slots : std::min(k, slots);  // sorted entries that come back
  const bool same = !moved && !relaunch && m.graph_exec && std::equal(key, key + 5, m.graph_key) &&
                    m.graph_write_back == write_back && m.graph_take == take;
  if (m.options.use_graphs) {
    if (!same) {
      m.drop_graph();
      check(cudaStreamBeginCapture(m.stream, cudaStreamCaptureModeThreadLocal), "graph capture");
      try {
        m.enqueue(groups, slots, take, write_back);
      } catch (...) {  // leave the stream usable: end the capture and drop what it recorded
        cudaGraph_t partial = nullptr;
        cudaStreamEndCapture(m.stream, &partial);
        if (partial) cudaGraphDestroy(partial);
        throw;
      }
      check(cudaStreamEndCapture(m.stream, &m.graph), "graph capture");
      check(cudaGraphInstantiate(&m.graph_exec, m.graph, 0), "graph instantiation");
      std::copy(key, key + 5, m.graph_key);
      m.graph_write_back = write_back;
      m.graph_take = take;
    }
    check(cudaGraphLaunch(m.graph_exec, m.stream), "graph launch");
  } else {
    m.enqueue(groups, slots, take, write_back);
  }
  check(cudaStreamSynchronize(m.stream), "kernel execution");

  Results out;
  float ms = 0;
  check(cudaEventElapsedTime(&ms, m.start, m.uploaded), "timing"), out.timing.upload_ms = ms;
  check(cudaEventElapsedTime(&ms, m.uploaded, m.evaluated), "timing"), out.timing.kernel_ms = ms;
  check(cudaEventElapsedTime(&ms, m.evaluated, m.ordered), "timing"), out.timing.order_ms = ms;
  check(cudaEventElapsedTime(&ms, m.ordered, m.done), "timing"), out.timing.download_ms = ms;
  const auto* o = static_cast<const char*>(m.staging_out.ptr);
  const auto* keys = reinterpret_cast<const double*>(o);
  const auto* values = reinterpret_cast<const std::uint32_t*>(o + align256(slots * sizeof(double)));
  unsigned feasible = 0;
  std::memcpy(&feasible, o + align256(slots * sizeof(double)) + align256(slots * sizeof(std::uint32_t)), sizeof feasible);
  out.feasible = feasible;
  const std::size_t best = std::min<std::size_t>(take, feasible);  // the infeasible sort after every feasible one
  out.top.assign(values, values + best);
  out.top_cost.assign(keys, keys + best);
  if (write_back) {
    const char* res = o + Impl::result_offset(slots);
    for (std::size_t c = 0; c < soa::kNumChecks; ++c)
      std::memcpy(batch.first_violation[c].data(), res + L.first_violation + c * align256(slots * 2), slots * 2);
    std::memcpy(batch.feasible.data(), res + L.feasible, slots);
    if (with_obstacles) batch.enable_obstacle_terms();
    for (std::size_t c = 0; c < (with_obstacles ? soa::kNumCostTerms : soa::kNumKernelCostTerms); ++c)
      std::memcpy(batch.cost[c].data(), res + L.cost + c * align256(slots * 4), slots * 4);
    std::memcpy(batch.total_cost.data(), res + L.total_cost, slots * sizeof(double));
  }
  if (screen != nullptr) {  // the verdicts always come back (the funnel needs them)
    const char* res = static_cast<const char*>(m.staging_out.ptr) + Impl::result_offset(slots);
    std::memcpy(verdicts->data(), res + L.verdict, slots);
  }
  out.timing.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace fastfrenet::kernels::cuda
