/// \file
/// Line, stacked-area and bar charts with cairo (chart.hpp).
#include "fastfrenet/viz/chart.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::viz {
namespace {

constexpr double kPalette[][3] = {{0.12, 0.47, 0.71}, {0.85, 0.37, 0.01}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                                  {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.5, 0.5, 0.5},
                                  {0.74, 0.74, 0.13}, {0.09, 0.75, 0.81}};
constexpr int kLeft = 90, kRight = 30, kTop = 70, kBottom = 70;

struct Canvas {
  Image img;
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface{nullptr, cairo_surface_destroy};
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> context{nullptr, cairo_destroy};
  cairo_t* cr() const { return context.get(); }
};

Canvas canvas(const ChartOptions& o) {
  if (o.width < 200 || o.height < 150 || o.width > 8192 || o.height > 8192)
    throw InvalidInput("chart: size must be 200..8192 x 150..8192 pixels");
  Canvas c;
  c.img = {o.width, o.height, std::vector<std::uint32_t>(static_cast<std::size_t>(o.width) * o.height)};
  c.surface.reset(cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(c.img.pixels.data()),
                                                       CAIRO_FORMAT_ARGB32, o.width, o.height, o.width * 4));
  c.context.reset(cairo_create(c.surface.get()));
  cairo_set_source_rgb(c.cr(), 1, 1, 1);
  cairo_paint(c.cr());
  cairo_select_font_face(c.cr(), "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(c.cr(), 0.1, 0.1, 0.1);
  cairo_set_font_size(c.cr(), 17);
  cairo_move_to(c.cr(), kLeft, 28);
  cairo_show_text(c.cr(), o.title.c_str());
  cairo_set_font_size(c.cr(), 12);
  double y = 46;
  for (const auto& line : o.caption) {
    cairo_move_to(c.cr(), kLeft, y);
    cairo_show_text(c.cr(), line.c_str());
    y += 15;
  }
  return c;
}

void colour(cairo_t* cr, std::size_t k, double alpha = 1.0) {
  const auto& p = kPalette[k % std::size(kPalette)];
  cairo_set_source_rgba(cr, p[0], p[1], p[2], alpha);
}

/// An axis: value -> pixel, with ticks (decades on a log axis).
struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  double p0 = 0, p1 = 1;  // pixels of lo and hi
  double t(double v) const { return log ? std::log10(v) : v; }
  double px(double v) const { return p0 + (t(v) - t(lo)) / (t(hi) - t(lo)) * (p1 - p0); }
  std::vector<double> ticks() const {
    std::vector<double> out;
    if (log) {
      for (double d = std::pow(10.0, std::floor(std::log10(lo))); d <= hi * 1.0001; d *= 10)
        if (d >= lo * 0.9999) out.push_back(d);
    } else {
      const double span = hi - lo, step0 = std::pow(10.0, std::floor(std::log10(span / 5)));
      const double step = span / step0 > 25 ? 5 * step0 : span / step0 > 10 ? 2 * step0 : step0;
      for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push_back(v);
    }
    return out;
  }
};

Axis axis_of(std::vector<double> values, bool log, double p0, double p1, bool from_zero) {
  Axis a;
  a.log = log, a.p0 = p0, a.p1 = p1;
  values.erase(std::remove_if(values.begin(), values.end(), [&](double v) { return !std::isfinite(v) || (log && v <= 0); }),
               values.end());
  if (values.empty()) throw InvalidInput("chart: no point to draw");
  a.lo = *std::min_element(values.begin(), values.end()), a.hi = *std::max_element(values.begin(), values.end());
  if (log) {
    a.lo = std::pow(10.0, std::floor(std::log10(a.lo))), a.hi = std::pow(10.0, std::ceil(std::log10(a.hi)));
    if (a.lo == a.hi) a.hi = a.lo * 10;
  } else {
    if (from_zero) a.lo = std::min(a.lo, 0.0);
    if (a.lo == a.hi) a.hi = a.lo + 1;
    a.hi += 0.05 * (a.hi - a.lo);
  }
  return a;
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, std::abs(v) >= 1e4 || (std::abs(v) < 1e-2 && v != 0) ? "%.0e" : "%g", v);
  return b;
}

void frame(cairo_t* cr, const Axis& x, const Axis& y, const ChartOptions& o, bool x_ticks = true) {
  cairo_set_line_width(cr, 1);
  for (double v : y.ticks()) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, x.p0, y.px(v));
    cairo_line_to(cr, x.p1, y.px(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string s = number(v);
    cairo_move_to(cr, x.p0 - 8 - 7.0 * s.size(), y.px(v) + 4);
    cairo_show_text(cr, s.c_str());
  }
  if (x_ticks)
    for (double v : x.ticks()) {
      cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
      cairo_move_to(cr, x.px(v), y.p0);
      cairo_line_to(cr, x.px(v), y.p1);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      const std::string s = number(v);
      cairo_move_to(cr, x.px(v) - 3.5 * s.size(), y.p0 + 18);
      cairo_show_text(cr, s.c_str());
    }
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  cairo_rectangle(cr, x.p0, y.p1, x.p1 - x.p0, y.p0 - y.p1);
  cairo_stroke(cr);
  cairo_move_to(cr, 0.5 * (x.p0 + x.p1) - 3.5 * o.x_label.size(), o.height - 20);
  cairo_show_text(cr, o.x_label.c_str());
  cairo_save(cr);
  cairo_move_to(cr, 22, 0.5 * (y.p0 + y.p1) + 3.5 * o.y_label.size());
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, o.y_label.c_str());
  cairo_restore(cr);
}

void legend(cairo_t* cr, const std::vector<Series>& s, double x, double y, bool boxes) {
  for (std::size_t k = 0; k < s.size(); ++k) {
    colour(cr, k);
    if (boxes) {
      cairo_rectangle(cr, x, y + 18.0 * k - 9, 14, 10);
      cairo_fill(cr);
    } else {
      cairo_set_line_width(cr, 2.5);
      if (s[k].dashed) {
        const double d[] = {6, 4};
        cairo_set_dash(cr, d, 2, 0);
      }
      cairo_move_to(cr, x, y + 18.0 * k - 4);
      cairo_line_to(cr, x + 22, y + 18.0 * k - 4);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, x + 28, y + 18.0 * k);
    cairo_show_text(cr, s[k].label.c_str());
  }
}

}  // namespace

Image line_chart(const std::vector<Series>& series, const ChartOptions& o) {
  Canvas c = canvas(o);
  cairo_t* cr = c.cr();
  std::vector<double> xs, ys;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size()) throw InvalidInput("chart: series '" + s.label + "' has x and y of different lengths");
    xs.insert(xs.end(), s.x.begin(), s.x.end()), ys.insert(ys.end(), s.y.begin(), s.y.end());
  }
  const double legend_w = 230;
  const Axis x = axis_of(xs, o.log_x, kLeft, o.width - kRight - legend_w, false);
  const Axis y = axis_of(ys, o.log_y, o.height - kBottom, kTop + 15.0 * o.caption.size(), !o.log_y);
  frame(cr, x, y, o);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    colour(cr, k);
    cairo_set_line_width(cr, 2.5);
    if (s.dashed) {
      const double d[] = {6, 4};
      cairo_set_dash(cr, d, 2, 0);
    }
    bool first = true;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (o.log_x && s.x[i] <= 0) || (o.log_y && s.y[i] <= 0)) continue;
      first ? cairo_move_to(cr, x.px(s.x[i]), y.px(s.y[i])) : cairo_line_to(cr, x.px(s.x[i]), y.px(s.y[i]));
      first = false;
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (o.log_x && s.x[i] <= 0) || (o.log_y && s.y[i] <= 0)) continue;
      cairo_arc(cr, x.px(s.x[i]), y.px(s.y[i]), 3.5, 0, 2 * M_PI);
      cairo_fill(cr);
    }
  }
  legend(cr, series, o.width - kRight - legend_w + 15, kTop + 15.0 * o.caption.size() + 10, false);
  cairo_surface_flush(c.surface.get());
  return std::move(c.img);
}

Image stacked_chart(const std::vector<Series>& layers, const ChartOptions& o) {
  if (layers.empty() || layers[0].x.empty()) throw InvalidInput("chart: no layer to stack");
  const std::size_t n = layers[0].x.size();
  for (const auto& l : layers)
    if (l.y.size() != n) throw InvalidInput("chart: layer '" + l.label + "' has " + std::to_string(l.y.size()) +
                                            " values, the first " + std::to_string(n));
  std::vector<double> top(n, 0.0);
  for (const auto& l : layers)
    for (std::size_t i = 0; i < n; ++i) top[i] += std::max(0.0, std::isfinite(l.y[i]) ? l.y[i] : 0.0);
  Canvas c = canvas(o);
  cairo_t* cr = c.cr();
  const double legend_w = 170;
  const Axis x = axis_of(layers[0].x, false, kLeft, o.width - kRight - legend_w, false);
  const Axis y = axis_of(top, false, o.height - kBottom, kTop + 15.0 * o.caption.size(), true);
  std::vector<double> below(n, 0.0);
  for (std::size_t k = 0; k < layers.size(); ++k) {
    std::vector<double> above = below;
    for (std::size_t i = 0; i < n; ++i) above[i] += std::max(0.0, std::isfinite(layers[k].y[i]) ? layers[k].y[i] : 0.0);
    cairo_move_to(cr, x.px(layers[0].x[0]), y.px(below[0]));
    for (std::size_t i = 0; i < n; ++i) cairo_line_to(cr, x.px(layers[0].x[i]), y.px(above[i]));
    for (std::size_t i = n; i-- > 0;) cairo_line_to(cr, x.px(layers[0].x[i]), y.px(below[i]));
    cairo_close_path(cr);
    colour(cr, k, 0.85);
    cairo_fill(cr);
    below = above;
  }
  frame(cr, x, y, o);
  legend(cr, layers, o.width - kRight - legend_w + 15, kTop + 15.0 * o.caption.size() + 10, true);
  cairo_surface_flush(c.surface.get());
  return std::move(c.img);
}

Image bar_chart(const std::vector<std::string>& categories, const std::vector<Series>& series, const ChartOptions& o) {
  if (categories.empty() || series.empty()) throw InvalidInput("chart: no bar to draw");
  std::vector<double> ys;
  for (const auto& s : series) {
    if (s.y.size() != categories.size())
      throw InvalidInput("chart: series '" + s.label + "' needs one value per category");
    ys.insert(ys.end(), s.y.begin(), s.y.end());
  }
  Canvas c = canvas(o);
  cairo_t* cr = c.cr();
  const double legend_w = series.size() > 1 ? 170 : 0;
  Axis x;
  x.lo = 0, x.hi = static_cast<double>(categories.size()), x.p0 = kLeft, x.p1 = o.width - kRight - legend_w;
  const Axis y = axis_of(ys, false, o.height - kBottom - 20, kTop + 15.0 * o.caption.size(), true);
  frame(cr, x, y, o, false);
  const double slot = (x.p1 - x.p0) / static_cast<double>(categories.size());
  const double bar = 0.8 * slot / static_cast<double>(series.size());
  for (std::size_t i = 0; i < categories.size(); ++i) {
    for (std::size_t k = 0; k < series.size(); ++k) {
      const double v = series[k].y[i], left = x.p0 + slot * (i + 0.1) + bar * k;
      colour(cr, k);
      cairo_rectangle(cr, left, y.px(v), bar * 0.95, y.px(0) - y.px(v));
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      const std::string s = number(v);
      cairo_move_to(cr, left + 0.5 * bar - 3.5 * s.size(), y.px(v) - 4);
      cairo_show_text(cr, s.c_str());
    }
    cairo_save(cr);
    cairo_move_to(cr, x.p0 + slot * (i + 0.5) - 4, y.p0 + 12);
    cairo_rotate(cr, 0.35);
    cairo_show_text(cr, categories[i].c_str());
    cairo_restore(cr);
  }
  if (series.size() > 1) legend(cr, series, o.width - kRight - legend_w + 15, kTop + 15.0 * o.caption.size() + 10, true);
  cairo_surface_flush(c.surface.get());
  return std::move(c.img);
}

}  // namespace fastfrenet::viz
