#pragma once
/// \file
/// PointStates: per-point states of selected trajectories, kept only when the caller asks for them.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "fastfrenet/soa/aligned_column.hpp"
#include "fastfrenet/soa/schema.hpp"

namespace fastfrenet::soa {

/// States of `size()` trajectories at `points()` time steps. Column q holds trajectory k's points contiguously:
/// value(q, k, i) = column(q)[k * points() + i]. Filled by kernels::evaluate_states for the slots the caller names,
/// by the same fused kernel that produced the verdicts and costs (so the two cannot disagree).
class PointStates {
 public:
  void resize(std::size_t trajectories, std::size_t points) {
    trajectories_ = trajectories;
    points_ = points;
    for (auto& c : columns_) c.assign(trajectories * points, 0.0);
    slots_.assign(trajectories, 0);
  }
  std::size_t size() const noexcept { return trajectories_; }
  std::size_t points() const noexcept { return points_; }
  /// The batch slot whose states row k holds.
  std::uint32_t slot(std::size_t k) const noexcept { return slots_[k]; }
  void set_slot(std::size_t k, std::uint32_t slot) noexcept { slots_[k] = slot; }

  double& value(PointQuantity q, std::size_t k, std::size_t i) noexcept {
    return columns_[static_cast<std::size_t>(q)][k * points_ + i];
  }
  double value(PointQuantity q, std::size_t k, std::size_t i) const noexcept {
    return columns_[static_cast<std::size_t>(q)][k * points_ + i];
  }
  /// All points of trajectory row k for quantity q.
  std::span<const double> row(PointQuantity q, std::size_t k) const noexcept {
    return {columns_[static_cast<std::size_t>(q)].data() + k * points_, points_};
  }

 private:
  std::size_t trajectories_ = 0;
  std::size_t points_ = 0;
  std::array<Column<double>, kNumPointQuantities> columns_;
  Column<std::uint32_t> slots_;
};

}  // namespace fastfrenet::soa
