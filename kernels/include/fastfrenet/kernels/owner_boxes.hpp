#pragma once
/// \file
/// Boxes around each obstacle's whole horizon, built once per obstacle-stage call and shared by every group of
/// trajectories (obstacle_near.hpp, GroupNear): a group far from an obstacle's box skips that obstacle at every
/// point without looking at its steps.

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "fastfrenet/kernels/batch_pointers.hpp"

namespace fastfrenet::kernels {

/// Per call, shared by every group: for each obstacle and each chunk of kChunk time steps a box around what it
/// occupies then (obstacle terms: the means grown by their reach; screen: the disks grown by their radii), and where
/// each screen owner's disks of a step or interval lie (CollisionScreenDisks keeps one obstacle's disks of a step
/// together). GroupNear drops, chunk by chunk, the obstacles whose box is away from the group's corridor in that
/// chunk (a car that crosses the ego's road later than the ego passes, or that drives ahead), then tests the rest
/// point by point.
struct OwnerBoxes {
  struct Box {
    double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
    void add(double x, double y, double r) {
      x_lo = std::min(x_lo, x - r), x_hi = std::max(x_hi, x + r), y_lo = std::min(y_lo, y - r), y_hi = std::max(y_hi, y + r);
    }
    /// The box [x0, x1] x [y0, y1] grown by r.
    void add(double x0, double x1, double y0, double y1, double r) {
      x_lo = std::min(x_lo, x0 - r), x_hi = std::max(x_hi, x1 + r), y_lo = std::min(y_lo, y0 - r), y_hi = std::max(y_hi, y1 + r);
    }
    void add(const Box& b) {
      x_lo = std::min(x_lo, b.x_lo), x_hi = std::max(x_hi, b.x_hi), y_lo = std::min(y_lo, b.y_lo), y_hi = std::max(y_hi, b.y_hi);
    }
    /// Apart from [x0, x1] x [y0, y1] by more than `grow`.
    bool apart(double x0, double x1, double y0, double y1, double grow) const {
      return x_lo - grow > x1 || x_hi + grow < x0 || y_lo - grow > y1 || y_hi + grow < y0;
    }
  };
  static constexpr std::size_t kChunk = 4;
  static std::size_t chunks_of(std::size_t slots) { return (slots + kChunk - 1) / kChunk; }
  /// Per (obstacle, chunk): obstacle terms; per (screen owner, chunk): inner disks (chunks of steps), outer disks
  /// (chunks of intervals). Index owner * chunks + chunk.
  std::vector<Box> obstacle, inner, outer;
  std::size_t obstacle_chunks = 0, inner_chunks = 0, outer_chunks = 0;
  /// Per owner: the union of its chunk boxes (the whole horizon). An owner whose whole box is apart from a group's
  /// whole corridor is apart in every chunk, so GroupNear tests the chunks of the others only.
  std::vector<Box> obstacle_whole, inner_whole, outer_whole;
  std::vector<std::uint32_t> inner_range, outer_range;  ///< per (owner, step or interval): begin, end

  void build(const ObstaclePointers* ob, const ScreenPointers* sp) {
    // A reused object keeps nothing of an earlier call (but its capacity: ObstacleStage builds once per cycle).
    obstacle_chunks = inner_chunks = outer_chunks = 0;
    for (auto* v : {&obstacle, &inner, &outer, &obstacle_whole, &inner_whole, &outer_whole}) v->clear();
    inner_range.clear(), outer_range.clear();
    if (ob != nullptr) {
      obstacle_chunks = chunks_of(ob->steps);
      obstacle.assign(ob->obstacles * obstacle_chunks, Box{});
      for (std::size_t o = 0; o < ob->obstacles; ++o)
        for (std::size_t i = 0; i < ob->steps; ++i) {
          const std::size_t k = o * ob->steps + i;
          if (ob->present[k]) obstacle[o * obstacle_chunks + i / kChunk].add(ob->x[k], ob->y[k], ob->reach[k]);
        }
    }
    if (ob != nullptr) unite(obstacle, obstacle_chunks, ob->obstacles, obstacle_whole);
    if (sp != nullptr && sp->owners > 0) {
      inner_chunks = chunks_of(sp->steps), outer_chunks = chunks_of(sp->intervals);
      inner.assign(sp->owners * inner_chunks, Box{}), outer.assign(sp->owners * outer_chunks, Box{});
      inner_range.assign(2 * sp->owners * sp->steps, 0), outer_range.assign(2 * sp->owners * sp->intervals, 0);
      // One pass over the disks: each owner's range per slot, and its chunk box grown in registers over the
      // run of its disks (an owner's disks of a step lie together; the box in memory is written once a run).
      // A disk that does not directly follow its owner's previous one there breaks contiguity: CollisionScreenDisks
      // keeps them together, but if not, a range would hold other owners' disks and the lists could miss some,
      // so every disk is tested then.
      bool contiguous = true;
      // `prev` (inner disks with inner_prev): the box also holds each disk's previous centre grown by its radius,
      // i.e. the disk's segment over the interval that ends at its step (what the sweep test reaches).
      auto lay_out = [&](std::size_t slots, const std::uint32_t* begin, const std::uint32_t* owner, const double* x,
                         const double* y, const double* r, const std::uint32_t* prev, std::vector<Box>& box,
                         std::size_t chunks, std::vector<std::uint32_t>& range) {
        for (std::size_t i = 0; i < slots; ++i)
          for (std::uint32_t k = begin[i]; k < begin[i + 1];) {
            const std::uint32_t o = owner[k];
            const std::size_t at = 2 * (o * slots + i);
            if (range[at + 1] != 0) contiguous = false;  // this owner's disks of slot i came before, apart
            Box run;
            const std::uint32_t first = k;
            for (; k < begin[i + 1] && owner[k] == o; ++k) {
              if (prev == nullptr || prev[k] == kNoPreviousDisk) {
                run.add(x[k], y[k], r[k]);
                continue;
              }
              // Both centres grown by r[k]: the extremes of the centres, then grown (the same bits: x - r is
              // monotone in x).
              const std::uint32_t q = prev[k];
              run.add(std::min(x[k], x[q]), std::max(x[k], x[q]), std::min(y[k], y[q]), std::max(y[k], y[q]), r[k]);
            }
            range[at] = first, range[at + 1] = k;
            box[o * chunks + i / kChunk].add(run);
          }
      };
      lay_out(sp->steps, sp->inner_begin, sp->inner_owner, sp->inner_x, sp->inner_y, sp->inner_r, sp->inner_prev, inner,
              inner_chunks, inner_range);
      lay_out(sp->intervals, sp->outer_begin, sp->outer_owner, sp->outer_x, sp->outer_y, sp->outer_r, nullptr, outer,
              outer_chunks, outer_range);
      if (!contiguous) inner.clear(), outer.clear(), inner_range.clear(), outer_range.clear();
      // Sized to the owners whenever the screen is owned (inner non-empty), even with no outer chunks (no
      // intervals), so GroupNear may index both by owner.
      const std::size_t owners = screen_owned() ? sp->owners : 0;
      unite(inner, inner_chunks, owners, inner_whole);
      unite(outer, outer_chunks, owners, outer_whole);
    }
  }
  static void unite(const std::vector<Box>& box, std::size_t chunks, std::size_t owners, std::vector<Box>& whole) {
    whole.assign(owners, Box{});
    for (std::size_t o = 0; o < owners; ++o)
      for (std::size_t c = 0; c < chunks; ++c) whole[o].add(box[o * chunks + c]);
  }
  bool screen_owned() const { return !inner.empty(); }
};

}  // namespace fastfrenet::kernels
