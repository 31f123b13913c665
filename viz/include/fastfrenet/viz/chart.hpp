#pragma once
/// \file
/// Plots of numbers (cairo): lines on linear or log axes, stacked areas, grouped bars. What the benchmark's scaling
/// figure, a run's per-stage profile and an evaluation's status picture are drawn with.

#include <string>
#include <vector>

#include "fastfrenet/viz/scene.hpp"

namespace fastfrenet::viz {

struct Series {
  std::string label;
  std::vector<double> x, y;  ///< same length; non-finite or (on a log axis) non-positive points are skipped
  bool dashed = false;
};

struct ChartOptions {
  int width = 960, height = 600;  ///< pixels
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<std::string> caption;  ///< lines under the title
};

/// Lines with markers, one colour per series, a legend. Throws InvalidInput when no series has a point.
Image line_chart(const std::vector<Series>& series, const ChartOptions& options);

/// Areas stacked in the order given over the common x of the first layer (every layer has its length).
Image stacked_chart(const std::vector<Series>& layers, const ChartOptions& options);

/// Bars: one group per category, one bar per series (series[k].y[i] is category i's value).
Image bar_chart(const std::vector<std::string>& categories, const std::vector<Series>& series, const ChartOptions& options);

}  // namespace fastfrenet::viz
