#include <algorithm>
#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include <pugixml.hpp>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/scenario/scenario.hpp"

namespace fastfrenet::planner {

std::size_t Scenario::count(Obstacle::Role role) const noexcept {
  return static_cast<std::size_t>(
      std::count_if(obstacles.begin(), obstacles.end(), [role](const Obstacle& o) { return o.role == role; }));
}

const Lanelet* Scenario::lanelet(ElementId id) const noexcept {
  if (const auto it = lanelet_index.find(id);
      it != lanelet_index.end() && it->second < lanelets.size() && lanelets[it->second].id == id)
    return &lanelets[it->second];
  for (const Lanelet& l : lanelets)
    if (l.id == id) return &l;
  return nullptr;
}

void Scenario::index_lanelets() {
  lanelet_index.clear();
  lanelet_index.reserve(lanelets.size());
  for (std::size_t i = 0; i < lanelets.size(); ++i) lanelet_index.emplace(lanelets[i].id, i);  // the first of an id
}

std::string Scenario::max_speed_sign_id() const {
  std::string_view id = benchmark_id;
  if (id.rfind("C-", 0) == 0) id.remove_prefix(2);
  const std::string country(id.substr(0, 3));
  static const std::unordered_map<std::string, std::string> table = {
      {"DEU", "274"}, {"ZAM", "274"}, {"CHN", "274"}, {"USA", "R2-1"}, {"ESP", "r301"}, {"RUS", "3.24"},
      {"ARG", "R15"}, {"BEL", "C43"}, {"FRA", "B14"}, {"GRC", "\u03a1-32"}, {"HRV", "B31"}};
  const auto it = table.find(country);
  return it == table.end() ? "274" : it->second;
}

bool is_max_speed_sign(std::string_view sign_id) {
  static const std::unordered_set<std::string_view> ids = {"274", "R2-1", "r301", "3.24", "R15", "C43", "B14",
                                                           "\u03a1-32", "B31", "MAX_SPEED"};
  return ids.count(sign_id) > 0;
}

std::optional<double> Scenario::speed_limit(std::span<const ElementId> ids) const {
  std::optional<double> limit;
  auto take = [&](double v) { limit = limit ? std::min(*limit, v) : v; };
  for (ElementId id : ids) {
    const Lanelet* l = lanelet(id);
    if (!l) continue;
    if (l->speed_limit) take(*l->speed_limit);
    for (ElementId sid : l->traffic_signs)
      for (const TrafficSign& sign : traffic_signs)
        if (sign.id == sid)
          for (const auto& e : sign.elements)
            if (is_max_speed_sign(e.sign_id) && !e.values.empty()) take(e.values.front());
  }
  return limit;
}

TrafficLight::Color TrafficLight::color_at(int k) const noexcept {
  long long total = 0;  // durations are read up to 1e9 each: sum them without overflow
  for (const Phase& p : cycle) total += p.duration;
  if (!active || cycle.empty() || total <= 0) return Color::inactive;
  const long long rel = ((static_cast<long long>(k) - time_offset) % total + total) % total;
  long long t = 0;
  for (const Phase& p : cycle) {
    if (rel < t + p.duration) return p.color;
    t += p.duration;
  }
  return cycle.back().color;
}

namespace {

/// Reader state: the scenario being built, line numbers for messages, the id registry for duplicate and
/// reference checks.
class Reader {
 public:
  explicit Reader(std::string_view xml) : text_(xml) {
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }

  Scenario read() {
    pugi::xml_document doc;
    const pugi::xml_parse_result res = doc.load_buffer(text_.data(), text_.size(), pugi::parse_default);
    if (!res) fail(static_cast<std::size_t>(res.offset), std::string("malformed XML: ") + res.description());
    const pugi::xml_node root = doc.child("commonRoad");
    if (!root) throw InvalidInput("CommonRoad: the document has no <commonRoad> root element");
    s_.version = root.attribute("commonRoadVersion").as_string();
    if (s_.version != "2020a" && s_.version != "2018b")
      fail(root, "CommonRoad version '" + s_.version + "' is not supported (2018b and 2020a are)");
    s_.benchmark_id = root.attribute("benchmarkID").as_string();
    const pugi::xml_attribute dt = root.attribute("timeStepSize");
    if (!dt) fail(root, "missing timeStepSize");
    s_.dt = number(root, dt.value(), "timeStepSize");
    if (!(s_.dt > 0.0)) fail(root, "timeStepSize must be > 0");

    for (pugi::xml_node n : root.children()) {
      const std::string_view name = n.name();
      if (name == "lanelet") lanelet(n);
      else if (name == "trafficSign") traffic_sign(n);
      else if (name == "trafficLight") traffic_light(n);
      else if (name == "intersection") intersection(n);
      else if (name == "staticObstacle") obstacle(n, Obstacle::Role::static_obstacle);
      else if (name == "dynamicObstacle") obstacle(n, Obstacle::Role::dynamic_obstacle);
      else if (name == "environmentObstacle") obstacle(n, Obstacle::Role::environment);
      else if (name == "phantomObstacle") obstacle(n, Obstacle::Role::phantom);
      else if (name == "obstacle") obstacle_2018b(n);
      else if (name == "planningProblem") planning_problem(n);
    }
    s_.index_lanelets();
    check_references();
    return std::move(s_);
  }

 private:
  // ---- messages
  std::size_t line_of(std::size_t offset) const {
    return static_cast<std::size_t>(std::upper_bound(line_starts_.begin(), line_starts_.end(), offset) -
                                    line_starts_.begin());
  }
  [[noreturn]] void fail(std::size_t offset, const std::string& what) const {
    throw InvalidInput("CommonRoad line " + std::to_string(line_of(offset)) + ": " + what);
  }
  [[noreturn]] void fail(pugi::xml_node n, const std::string& what) const {
    fail(static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, n.offset_debug())), "<" + std::string(n.name()) + "> " + what);
  }
  void warn(pugi::xml_node n, const std::string& what) {
    s_.warnings.push_back("line " + std::to_string(line_of(static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, n.offset_debug())))) +
                          ": <" + n.name() + "> " + what);
  }

  // ---- values
  double number(pugi::xml_node n, std::string_view text, const char* what) const {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
      fail(n, std::string(what) + " '" + std::string(text) + "' is not a number");
    return v;
  }
  double child_number(pugi::xml_node n, const char* child) const {
    const pugi::xml_node c = n.child(child);
    if (!c) fail(n, std::string("missing <") + child + ">");
    return number(c, c.child_value(), child);
  }
  /// v as an integer in [lo, hi] (converting a larger or fractional double would be undefined or lossy).
  template <class Int>
  Int integer(pugi::xml_node n, double v, const char* what, double lo, double hi) const {
    if (!(v == std::floor(v) && v >= lo && v <= hi))
      fail(n, std::string(what) + " must be an integer in [" + std::to_string(static_cast<long long>(lo)) + ", " +
                  std::to_string(static_cast<long long>(hi)) + "], got " + std::to_string(v));
    return static_cast<Int>(v);
  }
  static constexpr double kMaxId = 9007199254740992.0;  // 2^53: every id up to it is exact in a double
  static constexpr double kMaxStep = 1e9;
  ElementId id(pugi::xml_node n) const {
    const pugi::xml_attribute a = n.attribute("id");
    if (!a) fail(n, "missing id");
    return integer<ElementId>(n, number(n, a.value(), "id"), "id", -kMaxId, kMaxId);
  }
  ElementId ref(pugi::xml_node n) const {
    const pugi::xml_attribute a = n.attribute("ref");
    if (!a) fail(n, "missing ref");
    return integer<ElementId>(n, number(n, a.value(), "ref"), "ref", -kMaxId, kMaxId);
  }
  void register_id(pugi::xml_node n) {
    const ElementId i = id(n);
    if (!ids_.insert(i).second) fail(n, "duplicate id " + std::to_string(i));
  }
  /// <exact>v</exact> or <intervalStart>a</intervalStart><intervalEnd>b</intervalEnd>.
  std::optional<Interval> interval(pugi::xml_node n) const {
    if (!n) return std::nullopt;
    if (const pugi::xml_node e = n.child("exact")) {
      const double v = number(e, e.child_value(), n.name());
      return Interval{v, v};
    }
    const pugi::xml_node a = n.child("intervalStart"), b = n.child("intervalEnd");
    if (!a || !b) fail(n, "needs <exact> or <intervalStart> and <intervalEnd>");
    const Interval iv{number(a, a.child_value(), n.name()), number(b, b.child_value(), n.name())};
    if (iv.lo > iv.hi) fail(n, "interval start is after its end");
    return iv;
  }
  /// An exact value; an interval is reduced to its midpoint (reported).
  double value(pugi::xml_node n, double fallback) {
    const auto iv = interval(n);
    if (!iv) return fallback;
    if (iv->lo != iv->hi) warn(n, "uncertain value [" + std::to_string(iv->lo) + ", " + std::to_string(iv->hi) +
                                      "] read as its midpoint");
    return 0.5 * (iv->lo + iv->hi);
  }
  int time_value(pugi::xml_node n) {
    return integer<int>(n, value(n, 0.0), "time step", -kMaxStep, kMaxStep);
  }
  Point2 point(pugi::xml_node p) const {
    const Point2 q{child_number(p, "x"), child_number(p, "y")};
    if (!(std::abs(q.x) <= kMaxCoordinate && std::abs(q.y) <= kMaxCoordinate))
      fail(p, "coordinate (" + std::to_string(q.x) + ", " + std::to_string(q.y) + ") lies beyond +-2e7 m");
    return q;
  }
  std::vector<Point2> points(pugi::xml_node n) const {
    std::vector<Point2> out;
    for (pugi::xml_node p : n.children("point")) out.push_back(point(p));
    return out;
  }

  // ---- shapes and states
  std::optional<Shape> shape_of(pugi::xml_node c) const {
    const std::string_view k = c.name();
    Shape sh;
    if (k == "rectangle") {
      sh.kind = Shape::Kind::rectangle;
      sh.length = child_number(c, "length");
      sh.width = child_number(c, "width");
      if (c.child("orientation")) sh.orientation = child_number(c, "orientation");
      if (const pugi::xml_node ct = c.child("center")) sh.center = point(ct);
      if (!(sh.length >= 0.0 && sh.width >= 0.0)) fail(c, "length and width must be >= 0");
      if (!(sh.length <= kMaxShapeExtent && sh.width <= kMaxShapeExtent))
        fail(c, "length and width must be at most 1e4 m, got " + std::to_string(sh.length) + " x " + std::to_string(sh.width));
    } else if (k == "circle") {
      sh.kind = Shape::Kind::circle;
      sh.radius = child_number(c, "radius");
      if (const pugi::xml_node ct = c.child("center")) sh.center = point(ct);
      if (!(sh.radius >= 0.0)) fail(c, "radius must be >= 0");
      if (!(sh.radius <= kMaxShapeExtent)) fail(c, "radius must be at most 1e4 m, got " + std::to_string(sh.radius));
    } else if (k == "polygon") {
      sh.kind = Shape::Kind::polygon;
      sh.vertices = points(c);
      if (sh.vertices.size() < 3) fail(c, "a polygon needs at least 3 points");
      if (sh.vertices.size() > kMaxPolygonVertices)
        fail(c, "a polygon may have at most 1000 points, got " + std::to_string(sh.vertices.size()));
      // What the collision checks cannot use: fewer than 3 distinct vertices, or no area (all on one line).
      std::vector<Point2> distinct;
      for (const Point2& v : sh.vertices)
        if (distinct.empty() || std::hypot(v.x - distinct.back().x, v.y - distinct.back().y) > 1e-9) distinct.push_back(v);
      if (distinct.size() > 1 && std::hypot(distinct.front().x - distinct.back().x, distinct.front().y - distinct.back().y) <= 1e-9)
        distinct.pop_back();
      double area2 = 0.0;  // relative to the first vertex: no cancellation at UTM coordinates
      for (std::size_t i = 1; i + 1 < distinct.size(); ++i) {
        const double ax = distinct[i].x - distinct[0].x, ay = distinct[i].y - distinct[0].y;
        const double bx = distinct[i + 1].x - distinct[0].x, by = distinct[i + 1].y - distinct[0].y;
        area2 += ax * by - bx * ay;
      }
      if (distinct.size() < 3 || !(std::abs(area2) > 1e-9))
        fail(c, "a polygon needs 3 distinct points that enclose an area, got " + std::to_string(distinct.size()) +
                    " distinct point(s) and area " + std::to_string(0.5 * std::abs(area2)) + " m^2");
    } else {
      return std::nullopt;
    }
    return sh;
  }
  std::vector<Shape> shapes(pugi::xml_node n) const {
    std::vector<Shape> out;
    for (pugi::xml_node c : n.children())
      if (auto sh = shape_of(c)) out.push_back(std::move(*sh));
    return out;
  }
  State state(pugi::xml_node n) {
    State st;
    const pugi::xml_node pos = n.child("position");
    if (!pos) fail(n, "missing <position>");
    if (const pugi::xml_node p = pos.child("point")) {
      st.position = point(p);
    } else {
      const auto sh = shapes(pos);
      if (sh.empty()) fail(pos, "needs a <point> or a shape");
      st.position = sh.front().centre();
      st.position_region = sh;
    }
    if (!n.child("time")) fail(n, "missing <time>");
    st.time_step = time_value(n.child("time"));
    st.orientation = value(n.child("orientation"), 0.0);
    st.velocity = value(n.child("velocity"), 0.0);
    st.acceleration = value(n.child("acceleration"), 0.0);
    st.yaw_rate = value(n.child("yawRate"), 0.0);
    st.slip_angle = value(n.child("slipAngle"), 0.0);
    return st;
  }

  // ---- elements
  void lanelet(pugi::xml_node n) {
    register_id(n);
    Lanelet l;
    l.id = id(n);
    const pugi::xml_node lb = n.child("leftBound"), rb = n.child("rightBound");
    if (!lb || !rb) fail(n, "needs <leftBound> and <rightBound>");
    l.left = points(lb);
    l.right = points(rb);
    if (l.left.size() < 2 || l.right.size() < 2) fail(n, "bounds need at least 2 points each");
    if (l.left.size() != l.right.size()) fail(n, "left and right bounds have different point counts");
    for (std::size_t i = 0; i < l.left.size(); ++i)
      l.center.push_back({0.5 * (l.left[i].x + l.right[i].x), 0.5 * (l.left[i].y + l.right[i].y)});
    for (pugi::xml_node c : n.children("predecessor")) l.predecessors.push_back(ref(c));
    for (pugi::xml_node c : n.children("successor")) l.successors.push_back(ref(c));
    auto neighbour = [&](const char* name) -> std::optional<Lanelet::Neighbour> {
      const pugi::xml_node c = n.child(name);
      if (!c) return std::nullopt;
      const std::string dir = c.attribute("drivingDir").as_string();
      if (dir != "same" && dir != "opposite") fail(c, "drivingDir must be 'same' or 'opposite', got '" + dir + "'");
      return Lanelet::Neighbour{ref(c), dir == "same"};
    };
    l.adjacent_left = neighbour("adjacentLeft");
    l.adjacent_right = neighbour("adjacentRight");
    for (pugi::xml_node c : n.children("laneletType")) l.types.emplace_back(c.child_value());
    // 2020a elements; some 2018b test files carry them too (read; unknown targets are then only reported).
    for (pugi::xml_node c : n.children("trafficSignRef")) l.traffic_signs.push_back(ref(c));
    for (pugi::xml_node c : n.children("trafficLightRef")) l.traffic_lights.push_back(ref(c));
    if (const pugi::xml_node c = n.child("speedLimit")) {
      l.speed_limit = number(c, c.child_value(), "speedLimit");
      if (!(*l.speed_limit > 0.0)) fail(c, "speedLimit must be > 0 m/s, got " + std::to_string(*l.speed_limit));
    }
    s_.lanelets.push_back(std::move(l));
  }

  void traffic_sign(pugi::xml_node n) {
    register_id(n);
    traffic_sign_ids_.insert(id(n));
    TrafficSign sign;
    sign.id = id(n);
    for (pugi::xml_node e : n.children("trafficSignElement")) {
      TrafficSign::Element el;
      el.sign_id = e.child_value("trafficSignID");
      for (pugi::xml_node v : e.children("additionalValue")) {
        std::string_view text = v.child_value();
        double x = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
        const std::string_view rest(end, static_cast<std::size_t>(text.data() + text.size() - end));
        // Values are m/s; two map-designer files write "30kmh" (read with the unit, reported).
        static constexpr std::pair<std::string_view, double> units[] = {{"", 1.0}, {"kmh", 1.0 / 3.6},
                                                                        {"km/h", 1.0 / 3.6}, {"mph", 0.44704}};
        const auto unit = std::find_if(std::begin(units), std::end(units), [&](auto& u) { return u.first == rest; });
        if (ec == std::errc() && std::isfinite(x) && unit != std::end(units)) {
          // A speed limit of 0 or less would make the ego crawl (or stand) where the sign applies.
          if (is_max_speed_sign(el.sign_id) && !(x > 0.0))
            fail(v, "the maximum-speed sign " + el.sign_id + " has the value " + std::string(text) + " (must be > 0)");
          el.values.push_back(x * unit->second);
          if (!rest.empty())
            warn(v, "speed '" + std::string(text) + "' read as " + std::to_string(x * unit->second) + " m/s");
        } else {
          warn(v, "additionalValue '" + std::string(text) + "' is not a number; ignored");
        }
      }
      sign.elements.push_back(std::move(el));
    }
    s_.traffic_signs.push_back(std::move(sign));
  }

  void traffic_light(pugi::xml_node n) {
    register_id(n);
    traffic_light_ids_.insert(id(n));
    TrafficLight tl;
    tl.id = id(n);
    static const std::unordered_map<std::string, TrafficLight::Color> colors = {
        {"red", TrafficLight::Color::red}, {"redYellow", TrafficLight::Color::red_yellow},
        {"green", TrafficLight::Color::green}, {"yellow", TrafficLight::Color::yellow},
        {"inactive", TrafficLight::Color::inactive}};
    if (const pugi::xml_node cycle = n.child("cycle")) {
      for (pugi::xml_node e : cycle.children("cycleElement")) {
        TrafficLight::Phase ph;
        ph.duration = integer<int>(e, child_number(e, "duration"), "duration", 0, kMaxStep);
        const auto it = colors.find(e.child_value("color"));
        if (it == colors.end()) fail(e, "unknown traffic light colour '" + std::string(e.child_value("color")) + "'");
        ph.color = it->second;
        tl.cycle.push_back(ph);
      }
      if (cycle.child("timeOffset")) tl.time_offset = integer<int>(cycle, child_number(cycle, "timeOffset"), "timeOffset", -kMaxStep, kMaxStep);
    }
    if (const pugi::xml_node a = n.child("active")) tl.active = std::string_view(a.child_value()) != "false";
    s_.traffic_lights.push_back(std::move(tl));
  }

  void intersection(pugi::xml_node n) {
    register_id(n);
    ++s_.intersections;
    for (pugi::xml_node inc : n.children("incoming")) register_id(inc);
  }

  void obstacle(pugi::xml_node n, Obstacle::Role role) {
    register_id(n);
    Obstacle o;
    o.id = id(n);
    o.role = role;
    o.type = n.child_value("type");
    o.shape = shapes(n.child("shape"));
    if (role != Obstacle::Role::phantom && o.shape.empty()) fail(n, "missing <shape>");
    if (const pugi::xml_node init = n.child("initialState")) {
      o.initial = state(init);
    } else if (role == Obstacle::Role::static_obstacle || role == Obstacle::Role::dynamic_obstacle) {
      fail(n, "missing <initialState>");
    }
    if (const pugi::xml_node tr = n.child("trajectory")) {
      o.prediction = Obstacle::Prediction::trajectory;
      for (pugi::xml_node st : tr.children("state")) {
        State x = state(st);
        if (o.initial && x.time_step == o.initial->time_step && o.trajectory.empty()) {
          warn(st, "trajectory repeats the initial state's time step; the repeat is dropped");
          continue;
        }
        if (!o.trajectory.empty() ? x.time_step != o.trajectory.back().time_step + 1
                                  : (o.initial && x.time_step != o.initial->time_step + 1))
          warn(st, "obstacle " + std::to_string(o.id) + ": trajectory time steps are not consecutive");
        o.trajectory.push_back(x);
      }
    } else if (const pugi::xml_node occ = n.child("occupancySet")) {
      o.prediction = Obstacle::Prediction::occupancy_set;
      for (pugi::xml_node c : occ.children("occupancy")) {
        Occupancy oc;
        const auto t = interval(c.child("time"));
        if (!t) fail(c, "missing <time>");
        oc.time = {static_cast<double>(integer<int>(c, t->lo, "occupancy time", -kMaxStep, kMaxStep)),
                   static_cast<double>(integer<int>(c, t->hi, "occupancy time", -kMaxStep, kMaxStep))};
        oc.shape = shapes(c.child("shape"));
        if (oc.shape.empty()) fail(c, "missing <shape>");
        o.occupancies.push_back(std::move(oc));
      }
    } else if (role == Obstacle::Role::dynamic_obstacle) {
      warn(n, "dynamic obstacle without prediction: it exists only at its initial time step");
    }
    s_.obstacles.push_back(std::move(o));
  }

  void obstacle_2018b(pugi::xml_node n) {
    const std::string role = n.child_value("role");
    if (role == "static") obstacle(n, Obstacle::Role::static_obstacle);
    else if (role == "dynamic") obstacle(n, Obstacle::Role::dynamic_obstacle);
    else fail(n, "role must be 'static' or 'dynamic', got '" + role + "'");
  }

  void planning_problem(pugi::xml_node n) {
    // Real files reuse an obstacle's or lanelet's id for the planning problem (6 of the shared scenarios);
    // commonroad-io reads them, so only a repeat among planning problems is an error.
    const ElementId pid = id(n);
    if (!problem_ids_.insert(pid).second) fail(n, "duplicate planning problem id " + std::to_string(pid));
    if (ids_.count(pid)) warn(n, "id " + std::to_string(pid) + " is also used by another element");
    PlanningProblem p;
    p.id = id(n);
    const pugi::xml_node init = n.child("initialState");
    if (!init) fail(n, "missing <initialState>");
    p.initial = state(init);
    for (pugi::xml_node g : n.children("goalState")) {
      GoalState goal;
      if (const pugi::xml_node t = g.child("time")) {
        goal.time_step = interval(t);
      } else {
        warn(g, "goal state without <time>: any time step counts");
      }
      goal.velocity = interval(g.child("velocity"));
      goal.orientation = interval(g.child("orientation"));
      if (const pugi::xml_node pos = g.child("position")) {
        goal.position = shapes(pos);
        for (pugi::xml_node l : pos.children("lanelet")) goal.lanelets.push_back(ref(l));
        if (goal.position.empty() && goal.lanelets.empty()) {
          if (const pugi::xml_node pt = pos.child("point")) {  // a point goal: a degenerate circle
            Shape sh;
            sh.kind = Shape::Kind::circle;
            sh.center = point(pt);
            goal.position.push_back(sh);
          } else {
            fail(pos, "needs shapes, lanelet references or a point");
          }
        }
        for (ElementId l : goal.lanelets) lanelet_refs_.push_back({l, pos});
      }
      p.goals.push_back(std::move(goal));
    }
    if (p.goals.empty())
      warn(n, n.child("goalRegion") ? "pre-2018b <goalRegion> is not read (as commonroad-io): no goal states"
                                    : "planning problem without goal states");
    s_.planning_problems.push_back(std::move(p));
  }

  void check_references() {
    std::unordered_set<ElementId> lanelet_ids;
    for (const Lanelet& l : s_.lanelets) lanelet_ids.insert(l.id);
    for (Lanelet& l : s_.lanelets) {
      auto check = [&](ElementId r, const char* what) {
        if (!lanelet_ids.count(r))
          throw InvalidInput("CommonRoad: lanelet " + std::to_string(l.id) + " references unknown " + what + " " +
                             std::to_string(r));
      };
      for (ElementId r : l.predecessors) check(r, "predecessor lanelet");
      for (ElementId r : l.successors) check(r, "successor lanelet");
      if (l.adjacent_left) check(l.adjacent_left->id, "left neighbour lanelet");
      if (l.adjacent_right) check(l.adjacent_right->id, "right neighbour lanelet");
      auto check_other = [&](std::vector<ElementId>& refs, const std::unordered_set<ElementId>& known,
                             const char* what) {
        for (ElementId r : refs) {
          if (known.count(r)) continue;
          const std::string msg = "lanelet " + std::to_string(l.id) + " references unknown " + what + " " +
                                  std::to_string(r);
          if (s_.version == "2020a") throw InvalidInput("CommonRoad: " + msg);
          s_.warnings.push_back(msg + " (ignored: not a 2018b element)");
        }
        std::erase_if(refs, [&](ElementId r) { return !known.count(r); });
      };
      check_other(l.traffic_signs, traffic_sign_ids_, "traffic sign");
      check_other(l.traffic_lights, traffic_light_ids_, "traffic light");
    }
    for (const auto& [r, node] : lanelet_refs_)
      if (!lanelet_ids.count(r)) fail(node, "goal references unknown lanelet " + std::to_string(r));
  }

  std::string_view text_;
  std::vector<std::size_t> line_starts_{0};
  Scenario s_;
  std::unordered_set<ElementId> ids_, problem_ids_, traffic_sign_ids_, traffic_light_ids_;
  std::vector<std::pair<ElementId, pugi::xml_node>> lanelet_refs_;
};

}  // namespace

Scenario read_commonroad(std::string_view xml) { return Reader(xml).read(); }

Scenario read_commonroad_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InvalidInput("CommonRoad: '" + path + "' is a folder, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput("CommonRoad: cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  try {
    return read_commonroad(text);
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
}

}  // namespace fastfrenet::planner
