#include "fastfrenet/soa/trajectory_batch.hpp"

#include <algorithm>

namespace fastfrenet::soa {
namespace {

template <class F>
void for_each_group_column(TrajectoryBatch& b, F&& f) {
  f(b.group_t1);
  for (auto& c : b.group_lon) f(c);
  f(b.group_s1); f(b.group_v1); f(b.group_a1);
  f(b.group_mode); f(b.group_u1); f(b.group_slot_begin); f(b.group_count); f(b.group_time_index);
  f(b.group_lon_index); f(b.group_lateral_begin);
}

template <class F>
void for_each_lateral_column(TrajectoryBatch& b, F&& f) {
  for (auto& c : b.lat) f(c);
  f(b.lat_d1); f(b.lat_d1_u); f(b.lat_d1_uu);
}

template <class F>
void for_each_slot_column(TrajectoryBatch& b, F&& f) {
  f(b.slot_group); f(b.slot_lat_index); f(b.slot_trajectory);
  for (auto& c : b.first_violation) f(c);
  f(b.feasible);
  for (std::size_t k = 0; k < kNumKernelCostTerms; ++k) f(b.cost[k]);
  f(b.total_cost);
}

}  // namespace

void TrajectoryBatch::enable_obstacle_terms() {
  for (std::size_t k = kNumKernelCostTerms; k < kNumCostTerms; ++k) cost[k].assign(slot_size(), 0.0f);
}

void TrajectoryBatch::clear() {
  trajectory_count = 0;
  for (std::size_t k = kNumKernelCostTerms; k < kNumCostTerms; ++k) cost[k].clear();
  for_each_group_column(*this, [](auto& c) { c.clear(); });
  for_each_slot_column(*this, [](auto& c) { c.clear(); });
  for_each_lateral_column(*this, [](auto& c) { c.clear(); });
}

void TrajectoryBatch::assign_lateral(std::size_t lateral_slots) {
  for_each_lateral_column(*this, [lateral_slots](auto& c) { c.resize(lateral_slots); });
}

void TrajectoryBatch::reserve(std::size_t groups, std::size_t slots) {
  for_each_group_column(*this, [groups](auto& c) { c.reserve(groups); });
  for_each_slot_column(*this, [slots](auto& c) { c.reserve(slots); });
}

void TrajectoryBatch::assign_layout(std::span<const std::uint32_t> lanes_per_group) {
  const std::size_t groups = lanes_per_group.size();
  for (std::size_t k = kNumKernelCostTerms; k < kNumCostTerms; ++k) cost[k].clear();
  trajectory_count = 0;
  if (groups == group_size() && std::equal(lanes_per_group.begin(), lanes_per_group.end(), group_count.begin())) {
    return;  // same layout as the last cycle: slot_group, group_slot_begin and the padding marks still hold
  }
  std::size_t slots = 0;
  for (std::uint32_t n : lanes_per_group) slots += pad_to_lanes(n);
  for_each_group_column(*this, [groups](auto& c) { c.resize(groups); });
  for_each_slot_column(*this, [slots](auto& c) { c.resize(slots); });
  std::size_t begin = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    group_slot_begin[g] = static_cast<std::uint32_t>(begin);
    group_count[g] = lanes_per_group[g];
    const std::size_t end = begin + pad_to_lanes(lanes_per_group[g]);
    for (std::size_t s = begin; s < end; ++s) slot_group[s] = static_cast<std::uint32_t>(g);
    begin = end;
  }
  std::fill(slot_trajectory.begin(), slot_trajectory.end(), kPaddingSlot);
}

std::size_t TrajectoryBatch::bytes() const noexcept {
  std::size_t total = 0;
  auto add = [&total](auto& c) { total += c.capacity() * sizeof(c[0]); };
  auto& self = const_cast<TrajectoryBatch&>(*this);
  for_each_group_column(self, add);
  for_each_slot_column(self, add);
  for_each_lateral_column(self, add);
  return total;
}

}  // namespace fastfrenet::soa
