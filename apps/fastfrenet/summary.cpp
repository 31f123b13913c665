// fastfrenet summary: an evaluation folder's table and picture read back from its summary.json, so the picture can
// show CommonRoad's verdicts, which scripts/check-solutions --merge adds after `fastfrenet evaluate` has finished.

#include "summary.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/viz/chart.hpp"

namespace fastfrenet::app {
namespace fs = std::filesystem;

void write_summary_picture(const fs::path& out_dir, const EvaluationCounts& c) {
  if (c.problems.empty()) return;
  std::vector<std::string> names;
  viz::Series all, valid, not_valid;
  all.label = "problems", valid.label = "CommonRoad-valid", not_valid.label = "not valid";
  for (const auto& [status, n] : c.problems) {
    names.push_back(status);
    const auto v = c.valid.count(status) ? c.valid.at(status) : std::size_t{0};
    all.y.push_back(static_cast<double>(n));
    valid.y.push_back(static_cast<double>(v));
    not_valid.y.push_back(static_cast<double>(n - v));
  }
  viz::ChartOptions chart;
  chart.title = "fastfrenet evaluate: " + std::to_string(c.total) + " planning problems";
  chart.y_label = "problems";
  const auto pct = [](std::size_t a, std::size_t b) { return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; };
  char line[200];
  std::snprintf(line, sizeof line, "success (goal_reached*) %.1f %% of all, %.1f %% of the %zu reachable",
                pct(c.successes, c.total), pct(c.successes, c.reachable), c.reachable);
  chart.caption = {line};
  if (c.official) {
    std::snprintf(line, sizeof line, "CommonRoad valid_solution: %zu of the %zu reachable (%.1f %%)",
                  c.valid_reachable, c.reachable, pct(c.valid_reachable, c.reachable));
    chart.caption.emplace_back(line);
  }
  const auto series = c.official ? std::vector<viz::Series>{valid, not_valid} : std::vector<viz::Series>{all};
  const auto tmp = (out_dir / "summary.png.tmp").string();
  viz::write_png(viz::bar_chart(names, series, chart), tmp);
  fs::rename(tmp, out_dir / "summary.png");
}

namespace {

EvaluationCounts read_counts(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InvalidInput("summary: cannot read " + file.string() + " (run fastfrenet evaluate --out first)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput("summary: " + file.string() + " is not valid JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("results") || !j["results"].is_array())
    throw InvalidInput("summary: " + file.string() + " has no 'results' array");
  EvaluationCounts c;
  const auto& results = j["results"];
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    const auto where = file.string() + ": results[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("status") || !r["status"].is_string())
      throw InvalidInput("summary: " + where + " has no 'status' string");
    const std::string status = r["status"];
    const bool side = r.contains("scenario_side") && r["scenario_side"].is_boolean() && r["scenario_side"].get<bool>();
    ++c.problems[status], ++c.total;
    c.successes += status.rfind("goal_reached", 0) == 0;
    c.reachable += !side;
    if (r.contains("official")) {
      const auto& o = r["official"];
      if (!o.is_object() || !o.contains("valid") || !o["valid"].is_boolean())
        throw InvalidInput("summary: " + where + ".official has no 'valid' boolean");
      if (i > 0 && !c.official) throw InvalidInput("summary: " + where + " has CommonRoad's verdict, earlier results not");
      c.official = true;
      if (o["valid"].get<bool>()) ++c.valid[status], c.valid_reachable += !side;
    } else if (c.official) {
      throw InvalidInput("summary: " + where + " lacks CommonRoad's verdict ('official') that earlier results have");
    }
  }
  return c;
}

}  // namespace

int summary(const std::string& out_dir) {
  const EvaluationCounts c = read_counts(fs::path(out_dir) / "summary.json");
  const auto pct = [](std::size_t a, std::size_t b) { return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0; };
  std::printf(c.official ? "| status | count | share | CommonRoad-valid |\n|---|---|---|---|\n"
                         : "| status | count | share |\n|---|---|---|\n");
  for (const auto& [status, n] : c.problems) {
    std::printf("| %s | %zu | %.1f %% |", status.c_str(), n, pct(n, c.total));
    if (c.official) std::printf(" %zu |", c.valid.count(status) ? c.valid.at(status) : std::size_t{0});
    std::printf("\n");
  }
  std::printf("success (goal region reached): %zu of %zu = %.1f %%; of the %zu reachable: %.1f %%\n", c.successes,
              c.total, pct(c.successes, c.total), c.reachable, pct(c.successes, c.reachable));
  if (c.official)
    std::printf("CommonRoad-valid solutions: %zu of the %zu reachable = %.1f %%\n", c.valid_reachable, c.reachable,
                pct(c.valid_reachable, c.reachable));
  write_summary_picture(out_dir, c);
  return 0;
}

}  // namespace fastfrenet::app
