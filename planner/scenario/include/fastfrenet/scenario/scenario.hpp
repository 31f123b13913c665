#pragma once
/// \file
/// The CommonRoad scenario model (road network, obstacles with predictions, planning problems) and its native XML
/// reader for the 2020a and 2018b formats (../shared/reference/COMMONROAD-FORMAT.md has the subset and its pitfalls).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "fastfrenet/frame/reference_path.hpp"

namespace fastfrenet::planner {

using ElementId = std::int64_t;

/// Limits of what the reader accepts (InvalidInput naming the element and line beyond them). The shared real
/// scenarios stay far inside: UTM coordinates up to 6.2e6 m, shapes up to 160 m, polygons up to 134 vertices.
/// m, |x| and |y| of every point: twice the largest UTM northing. tests/simulation/far_coordinates_test.cpp runs the
/// test scenario shifted up to 1.99e7 m: the same statuses in float and double (final states within 1 mm in double,
/// 12 mm in float at 1.99e7); at 9e7 m the float run no longer reaches its goal.
inline constexpr double kMaxCoordinate = 2e7;
inline constexpr double kMaxShapeExtent = 1e4;       ///< m, a rectangle's length and width, a circle's radius
inline constexpr std::size_t kMaxPolygonVertices = 1000;

/// Closed interval [lo, hi] (CommonRoad `Interval.contains` is closed at both ends).
struct Interval {
  double lo = 0.0, hi = 0.0;
  bool contains(double x) const noexcept { return x >= lo && x <= hi; }
};

/// A rectangle (length along its orientation), circle or polygon. Obstacle shapes are in the obstacle's frame
/// (centre at the origin, heading along +x); goal and occupancy shapes are in world coordinates.
struct Shape {
  enum class Kind : std::uint8_t { rectangle, circle, polygon };
  Kind kind = Kind::rectangle;
  double length = 0.0, width = 0.0, radius = 0.0, orientation = 0.0;
  Point2 center{};
  std::vector<Point2> vertices;  ///< polygon only

  /// Where the shape is: `center` for rectangles and circles, the mean of the vertices for polygons.
  Point2 centre() const noexcept {
    if (kind != Kind::polygon || vertices.empty()) return center;
    Point2 m{};
    for (const Point2& v : vertices) m.x += v.x, m.y += v.y;
    return {m.x / static_cast<double>(vertices.size()), m.y / static_cast<double>(vertices.size())};
  }
};

/// A state of an obstacle or the ego. Uncertain values (intervals) are reduced to their midpoint, with a warning;
/// an uncertain position keeps its region in position_region and has its centre in position.
struct State {
  int time_step = 0;
  Point2 position{};
  std::vector<Shape> position_region;     ///< uncertain position: shapes (world frame) that contain the centre
  double orientation = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
  double yaw_rate = 0.0;
  double slip_angle = 0.0;
};

struct Lanelet {
  ElementId id = 0;
  std::vector<Point2> left, right, center;  ///< bounds in driving direction; centre = (left + right) / 2
  std::vector<ElementId> predecessors, successors;
  struct Neighbour {
    ElementId id = 0;
    bool same_direction = true;
  };
  std::optional<Neighbour> adjacent_left, adjacent_right;
  std::vector<std::string> types;            ///< 2020a laneletType values
  std::vector<ElementId> traffic_signs;      ///< 2020a trafficSignRef
  std::vector<ElementId> traffic_lights;     ///< 2020a trafficLightRef
  std::optional<double> speed_limit;         ///< 2018b speedLimit (m/s)
};

struct TrafficSign {
  ElementId id = 0;
  struct Element {
    std::string sign_id;                    ///< country-specific, e.g. "274" (DEU max speed), "R2-1" (USA)
    std::vector<double> values;             ///< additionalValue entries that are numbers (speeds in m/s)
  };
  std::vector<Element> elements;
};

struct TrafficLight {
  enum class Color : std::uint8_t { red, red_yellow, green, yellow, inactive };
  ElementId id = 0;
  struct Phase {
    int duration = 0;                       ///< time steps
    Color color = Color::inactive;
  };
  std::vector<Phase> cycle;
  int time_offset = 0;
  bool active = true;
  /// Colour at time step k (commonroad-io traffic_light.py: the cycle repeats from time_offset).
  Color color_at(int k) const noexcept;
};

/// One occupancy-set entry: the region an obstacle may occupy (world frame) during a time-step interval.
struct Occupancy {
  Interval time;                          ///< time steps, closed (exact: lo == hi)
  std::vector<Shape> shape;
};

struct Obstacle {
  enum class Role : std::uint8_t { static_obstacle, dynamic_obstacle, environment, phantom };
  enum class Prediction : std::uint8_t { none, trajectory, occupancy_set };
  ElementId id = 0;
  Role role = Role::static_obstacle;
  std::string type;
  std::vector<Shape> shape;               ///< several children form a shape group
  std::optional<State> initial;           ///< absent for environment and phantom obstacles
  Prediction prediction = Prediction::none;
  std::vector<State> trajectory;          ///< states after the initial one (a repeated initial state is dropped)
  std::vector<Occupancy> occupancies;     ///< occupancy-set prediction, in file order

  /// Lifetime as commonroad-io defines it: static and environment obstacles exist at every step; a dynamic or
  /// phantom obstacle from its initial step (0 without one) to its last trajectory state or occupancy (only at
  /// its initial step without a prediction). last_step is nullopt for "forever".
  int first_step() const noexcept;
  std::optional<int> last_step() const noexcept;
  bool exists_at(int step) const noexcept;
  /// The state at a time step: the initial state for static obstacles and at the initial step, else the
  /// trajectory state with that time step; nullopt where the obstacle does not exist or has no state there.
  std::optional<State> state_at(int step) const;
  /// The world-frame region the obstacle occupies at a step: its occupancy-set entries whose time contains the
  /// step, or its shape placed at the state there (every shape of a group), or the shape itself for an obstacle
  /// without initial state and occupancies (environment obstacles are given in the world frame). For a state with an uncertain
  /// position the region is enclosing and conservative: one circle around each position-region shape, its
  /// radius grown by the obstacle shape's circumradius. Empty where the obstacle does not exist.
  std::vector<Shape> occupancy_at(int step) const;
};

struct GoalState {
  std::optional<Interval> time_step;      ///< mandatory in the format; missing ones are reported
  std::optional<Interval> velocity, orientation;
  std::vector<Shape> position;            ///< rectangles / circles / polygons (any of them), world frame
  std::vector<ElementId> lanelets;        ///< lanelet goal: the vehicle centre inside any of these lanelets
};

struct PlanningProblem {
  ElementId id = 0;
  State initial;
  std::vector<GoalState> goals;           ///< alternatives (OR); may be empty in non-conforming files
};

/// True for any country's MAX_SPEED sign id (274, R2-1, r301, 3.24, R15, C43, B14, Ρ-32, B31) or MAX_SPEED.
bool is_max_speed_sign(std::string_view sign_id);

struct Scenario {
  std::string version;                    ///< "2020a" or "2018b"
  std::string benchmark_id;
  double dt = 0.1;
  std::vector<Lanelet> lanelets;
  std::vector<Obstacle> obstacles;
  std::vector<TrafficSign> traffic_signs;
  std::vector<TrafficLight> traffic_lights;
  std::size_t intersections = 0;
  std::vector<PlanningProblem> planning_problems;
  /// What could not be read or was read with a repair, each with its element and line ("line 120: ...").
  std::vector<std::string> warnings;

  /// Position in `lanelets` by id: read_commonroad builds it, index_lanelets() again after changing `lanelets`.
  /// lanelet() checks every hit and otherwise searches, so a stale or missing index costs time, never a wrong
  /// answer (the search was a linear scan per call: 12 % of a closed-loop run on a map of some hundred lanelets).
  std::unordered_map<ElementId, std::size_t> lanelet_index;

  std::size_t count(Obstacle::Role role) const noexcept;
  const Lanelet* lanelet(ElementId id) const noexcept;
  void index_lanelets();
  /// The sign id that means "maximum speed" in this scenario's country (first letters of the benchmark id, as
  /// commonroad-io: DEU/ZAM/CHN 274, USA R2-1, ESP r301, ...; unknown countries use ZAM's).
  std::string max_speed_sign_id() const;
  /// Speed limit (m/s) on these lanelets: the minimum over their MAX_SPEED signs (2020a) or speedLimit values
  /// (2018b); nullopt if none applies. A sign counts as MAX_SPEED when its id is any country's MAX_SPEED id: the
  /// shared files write the German 274 in Spain, Croatia, Argentina, ... and the US R2-1 in ZAM test files.
  std::optional<double> speed_limit(std::span<const ElementId> lanelets) const;
};

/// Reads a CommonRoad 2020a or 2018b document. Throws InvalidInput, naming the line, for malformed XML, an
/// unsupported version (2017a and others), missing mandatory values, values that are not numbers, duplicate ids
/// and references to ids that do not exist. Deviations that real files have (missing goal states, obstacles
/// without prediction, initial time not 0, 3D points, repeated initial states) are read and listed in warnings.
Scenario read_commonroad(std::string_view xml);
/// The same for a file (the error names the file).
Scenario read_commonroad_file(const std::string& path);

}  // namespace fastfrenet::planner
