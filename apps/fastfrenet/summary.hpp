#pragma once
// The counts behind an evaluation's status table and its picture (summary.png), shared by `fastfrenet evaluate`,
// which has them in memory, and `fastfrenet summary`, which reads them back from summary.json.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

namespace fastfrenet::app {

struct EvaluationCounts {
  std::map<std::string, std::size_t> problems;  ///< planning problems per status
  std::map<std::string, std::size_t> valid;     ///< of those, CommonRoad-valid solutions (when `official`)
  std::size_t total = 0, successes = 0;         ///< successes: any goal_reached* (the paper's measure)
  std::size_t reachable = 0;                    ///< problems that did not end for a scenario-side reason
  std::size_t valid_reachable = 0;              ///< CommonRoad-valid among the reachable (when `official`)
  bool official = false;                        ///< CommonRoad's verdicts are known (check-solutions --merge)
};

/// out_dir/summary.png (written atomically): bars of problems per status, the paper's success rate in the caption;
/// with CommonRoad's verdicts, two bars per status (valid, not valid) and the official valid rate.
void write_summary_picture(const std::filesystem::path& out_dir, const EvaluationCounts& counts);

/// `fastfrenet summary DIR`: reads DIR/summary.json, prints the status table (with CommonRoad's verdicts when merged)
/// and draws DIR/summary.png again. Throws InvalidInput naming the file and the field that is missing or malformed.
int summary(const std::string& out_dir);

}  // namespace fastfrenet::app
