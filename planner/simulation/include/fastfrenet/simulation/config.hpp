#pragma once
/// \file
/// The planner's configuration as YAML (yaml-cpp). Every key is optional and starts from
/// PlannerConfig::defaults(); an unknown key, a value of the wrong type or out of range is an InvalidInput that
/// names the key (and, for unknown keys, the keys allowed there). data/config/planner.yaml lists every key with its
/// default and meaning (a test compares it with planner_config_values(defaults()) key by key); docs/configuration.md
/// explains the sections. The schema (one table of setters and getters) is in src/config.cpp.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fastfrenet/simulation/closed_loop.hpp"

namespace fastfrenet::planner {

/// Parses a YAML document into a configuration (defaults for what it leaves out). A relative `adaptation.policy`
/// path is read relative to `base_dir` (empty: the working directory).
PlannerConfig load_planner_config(std::string_view yaml, const std::string& base_dir = {});
/// The same from a file (InvalidInput naming the file when it cannot be read); relative paths in it are relative to
/// its folder.
PlannerConfig load_planner_config_file(const std::string& path);

/// Every key of the YAML configuration as ("section.key", value) in the order of data/config/planner.yaml, the value
/// as YAML text that reads back to the same (numbers in their shortest exact form, `inf`, names of choices). Left
/// out: `adaptation.policy` (a loaded policy is not a file name any more). What a test iterates to compare whole
/// configurations, and what `planner_config_to_yaml` writes.
std::vector<std::pair<std::string, std::string>> planner_config_values(const PlannerConfig& config);

/// The configuration as a YAML document that load_planner_config reads back to the same values.
std::string planner_config_to_yaml(const PlannerConfig& config);

}  // namespace fastfrenet::planner
