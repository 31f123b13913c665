#include "fastfrenet/scenario/solution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "fastfrenet/kernels/errors.hpp"

namespace fastfrenet::planner {

std::string write_solution(const Scenario& scenario, std::span<const SolutionTrajectory> trajectories,
                           const std::string& cost_id, double computation_time) {
  const std::string cost_ids[] = {"JB1", "SA1", "WX1", "SM1", "SM2", "SM3", "MW1", "TR1", "TR2"};
  if (std::find(std::begin(cost_ids), std::end(cost_ids), cost_id) == std::end(cost_ids))
    throw InvalidInput("solution: unknown cost function '" + cost_id + "'");
  if (trajectories.empty()) throw InvalidInput("solution: no trajectories");
  if (!(std::isfinite(computation_time) && computation_time > 0.0))
    throw InvalidInput("solution: computation_time must be finite and > 0 (CommonRoad's reader rejects it), got " +
                       std::to_string(computation_time));
  // The ids come from the input file: XML's special characters are escaped so the document stays well-formed.
  auto escaped = [](const std::string& v) {
    std::string out;
    for (const char c : v) {
      switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default: out += c;
      }
    }
    return out;
  };
  std::ostringstream o;
  o << std::setprecision(17);
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%S", std::gmtime(&now));
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<CommonRoadSolution benchmark_id=\"KS2:" << escaped(cost_id) << ":" << escaped(scenario.benchmark_id) << ":" << escaped(scenario.version)
    << "\" date=\"" << date << "\" computation_time=\"" << computation_time
    << "\" processor_name=\"FastFrenet\">\n";
  for (const SolutionTrajectory& t : trajectories) {
    const bool known = std::any_of(scenario.planning_problems.begin(), scenario.planning_problems.end(),
                                   [&](const PlanningProblem& p) { return p.id == t.planning_problem; });
    if (!known) throw InvalidInput("solution: the scenario has no planning problem " + std::to_string(t.planning_problem));
    if (t.states.empty()) throw InvalidInput("solution: empty trajectory for planning problem " + std::to_string(t.planning_problem));
    o << "  <ksTrajectory planningProblem=\"" << t.planning_problem << "\">\n";
    for (std::size_t i = 0; i < t.states.size(); ++i) {
      const KsState& s = t.states[i];
      if (!(std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.steering_angle) && std::isfinite(s.velocity) &&
            std::isfinite(s.orientation)))
        throw InvalidInput("solution: state " + std::to_string(i) + " is not finite");
      if (i > 0 && s.time_step != t.states[i - 1].time_step + 1)
        throw InvalidInput("solution: time steps must be consecutive (state " + std::to_string(i) + ")");
      o << "    <ksState><x>" << s.x << "</x><y>" << s.y << "</y><steeringAngle>" << s.steering_angle
        << "</steeringAngle><velocity>" << s.velocity << "</velocity><orientation>" << s.orientation
        << "</orientation><time>" << s.time_step << "</time></ksState>\n";
    }
    o << "  </ksTrajectory>\n";
  }
  o << "</CommonRoadSolution>\n";
  return o.str();
}

}  // namespace fastfrenet::planner
