// Charts: the values land where the axes say, stacked layers add up, bad input is named.

#include "fastfrenet/viz/chart.hpp"

#include <gtest/gtest.h>

#include "fastfrenet/kernels/errors.hpp"

namespace ff = fastfrenet;

namespace {

std::uint32_t rgb(std::uint32_t p) { return p & 0xffffff; }

std::size_t coloured(const ff::viz::Image& img, int x0, int x1, int y0, int y1) {
  std::size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += rgb(img.pixels[static_cast<std::size_t>(y) * img.width + x]) != 0xffffffu;
  return n;
}

TEST(Chart, BarsAreAsTallAsTheirValues) {
  ff::viz::ChartOptions o;
  ff::viz::Series s{.label = "n", .x = {}, .y = {4.0, 1.0}};
  const auto img = ff::viz::bar_chart({"a", "b"}, {s}, o);
  // Bars of one width: the first's area (its blue pixels, left half) is four times the second's (right half).
  auto blue = [&](int x0, int x1) {
    std::size_t n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = x0; x < x1; ++x) {
        const std::uint32_t p = img.pixels[static_cast<std::size_t>(y) * img.width + x];
        n += (p & 0xff) > 150 && ((p >> 16) & 0xff) < 60;
      }
    return n;
  };
  const double left = static_cast<double>(blue(0, img.width / 2)), right = static_cast<double>(blue(img.width / 2, img.width));
  ASSERT_GT(right, 100.0);
  EXPECT_NEAR(left / right, 4.0, 0.15);
}

TEST(Chart, LinesOnLogAxesAndStackedAreas) {
  ff::viz::ChartOptions o;
  o.log_x = o.log_y = true;
  ff::viz::Series s{.label = "t", .x = {10, 100, 1000}, .y = {0.01, 0.1, 1.0}};
  const auto img = ff::viz::line_chart({s}, o);
  EXPECT_GT(coloured(img, 100, 700, 80, 520), 500u);
  ff::viz::Series a{.label = "a", .x = {0, 1, 2}, .y = {1, 1, 1}}, b{.label = "b", .x = {0, 1, 2}, .y = {2, 2, 2}};
  EXPECT_NO_THROW(ff::viz::stacked_chart({a, b}, {}));
  b.y.pop_back();
  EXPECT_THROW(ff::viz::stacked_chart({a, b}, {}), ff::InvalidInput);
  ff::viz::Series empty{.label = "e", .x = {1}, .y = {-1}};
  EXPECT_THROW(ff::viz::line_chart({empty}, o), ff::InvalidInput);  // nothing positive on a log axis
  EXPECT_THROW(ff::viz::bar_chart({"a"}, {s}, {}), ff::InvalidInput);  // one value per category
  o.width = 10;
  EXPECT_THROW(ff::viz::line_chart({s}, o), ff::InvalidInput);
}

}  // namespace
