/// \file
/// The kernel API for Python: reference path and curvilinear frame from numpy, sampling, the fused evaluation on a
/// chosen backend, results as read-only views of the batch's columns, ordering and per-point states.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>
#include <nanobind/stl/unique_ptr.h>

#include <array>
#include <memory>
#include <string>

#include "arrays.hpp"
#include "bindings.hpp"
#include "fastfrenet/frame/curvilinear_frame.hpp"
#include "fastfrenet/frame/spline_fit.hpp"
#include "fastfrenet/kernels/evaluate.hpp"
#include "fastfrenet/kernels/obstacles.hpp"
#include "fastfrenet/kernels/ordering.hpp"
#include "fastfrenet/motion/sampling.hpp"
#include "fastfrenet/motion/vehicle.hpp"
#include "fastfrenet/workload/reference_workload.hpp"

namespace fastfrenet::python {
namespace {

using planner::CurvilinearFrame;
using planner::Point2;
using planner::ReferencePath;

std::vector<Point2> points_of(const nb::ndarray<nb::ro>& a, const char* name) {
  std::size_t rows = 0;
  const auto v = checked_matrix(a, 2, name, &rows);
  std::vector<Point2> p(rows);
  for (std::size_t i = 0; i < rows; ++i) p[i] = {v[2 * i], v[2 * i + 1]};
  return p;
}

/// Storage of batches no Python object refers to any more (and so no numpy view either: views keep their batch
/// alive). sample() refills one of them instead of allocating: a planning loop that samples a new batch per cycle
/// then touches no fresh memory, as a C++ loop that reuses its batch. Used with the GIL held.
struct Recycled {
  soa::TrajectoryBatch batch;
  std::vector<std::uint32_t> order;
  kernels::OrderingWorkspace ordering;
};
std::vector<Recycled>& recycled() {
  static auto* pool = new std::vector<Recycled>();  // never destroyed: batches may die at interpreter exit
  return *pool;
}
constexpr std::size_t kRecycledBatches = 4;

/// One Python TrajectoryBatch: the SoA batch plus what its last evaluation used, so that states() re-runs the same
/// kernel on the same path (the frame object is kept alive by the reference). Its layout is fixed when it is
/// sampled, so its columns never move and views of them stay valid as long as the batch.
struct PyBatch {
  PyBatch() {
    if (!recycled().empty()) {
      Recycled& r = recycled().back();
      batch = std::move(r.batch), order = std::move(r.order), ordering = std::move(r.ordering);
      recycled().pop_back();
    }
  }
  ~PyBatch() {
    if (recycled().size() < kRecycledBatches)
      recycled().push_back({std::move(batch), std::move(order), std::move(ordering)});
  }
  PyBatch(const PyBatch&) = delete;
  PyBatch& operator=(const PyBatch&) = delete;
  soa::TrajectoryBatch batch;
  std::vector<std::uint32_t> order;
  kernels::EvaluationSettings settings;
  kernels::Backend backend;
  nb::object frame;  ///< the CurvilinearFrame or ReferencePath of the last evaluate (None before)
  kernels::OrderingWorkspace ordering;
  std::unique_ptr<kernels::Executor> executor;
  bool evaluated = false;
  bool obstacles_added = false;  ///< evaluate_obstacles ran since the last evaluate

  const kernels::Executor* executor_for(int threads) {
    if (threads == 1) return nullptr;
    if (!executor || executor->threads() != (threads == 0 ? executor->threads() : threads))
      executor = std::make_unique<kernels::Executor>(threads);
    return executor.get();
  }
  void require_evaluated(const char* what) const {
    if (!evaluated) throw InvalidInput(std::string(what) + " needs an evaluated batch (call fastfrenet.evaluate first)");
  }
};

soa::CostTerm cost_term_of(const std::string& name) {
  for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
    if (soa::cost_term_name(static_cast<soa::CostTerm>(t)) == name) return static_cast<soa::CostTerm>(t);
  std::string known;
  for (std::size_t t = 0; t < soa::kNumCostTerms; ++t) known += std::string(t ? ", " : "") + std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t)));
  throw InvalidInput("unknown cost term '" + name + "' (known: " + known + ")");
}

soa::Check check_of(const std::string& name) {
  for (std::size_t c = 0; c < soa::kNumChecks; ++c)
    if (soa::check_name(static_cast<soa::Check>(c)) == name) return static_cast<soa::Check>(c);
  throw InvalidInput("unknown check '" + name + "' (known: frenet_validity, acceleration, curvature, curvature_rate, yaw_rate)");
}

soa::PointQuantity quantity_of(const std::string& name) {
  for (std::size_t q = 0; q < soa::kNumPointQuantities; ++q)
    if (soa::point_quantity_name(static_cast<soa::PointQuantity>(q)) == name) return static_cast<soa::PointQuantity>(q);
  throw InvalidInput("unknown point quantity '" + name + "'");
}

nb::dict weights_dict(const kernels::CostWeights& w) {
  nb::dict d;
  for (std::size_t t = 0; t < soa::kNumCostTerms; ++t)
    d[std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t))).c_str()] = w.weight[t];
  return d;
}

void set_weights(kernels::CostWeights& w, const nb::dict& d) {
  for (auto [k, v] : d) {
    const auto term = cost_term_of(nb::cast<std::string>(k));
    const double x = nb::cast<double>(v);
    if (!(std::isfinite(x) && x >= 0.0))
      throw InvalidInput("weight " + nb::cast<std::string>(k) + " must be finite and >= 0, got " + std::to_string(x));
    w[term] = x;
  }
}

std::unique_ptr<PyBatch> new_batch() { return std::make_unique<PyBatch>(); }

/// The kernels' view of a CurvilinearFrame (its extended path) or of a bare ReferencePath.
kernels::ReferencePathView path_view(nb::handle path_or_frame) {
  if (nb::isinstance<CurvilinearFrame>(path_or_frame)) return nb::cast<const CurvilinearFrame&>(path_or_frame).view();
  if (nb::isinstance<ReferencePath>(path_or_frame)) return nb::cast<const ReferencePath&>(path_or_frame).view();
  throw InvalidInput("path must be a CurvilinearFrame or a ReferencePath");
}

}  // namespace

kernels::Backend backend_of(const std::string& precision, const std::string& isa) {
  kernels::Backend b;
  if (precision == "float" || precision == "float32") b.precision = kernels::Precision::float32;
  else if (precision == "double" || precision == "float64") b.precision = kernels::Precision::float64;
  else throw InvalidInput("precision must be 'float' or 'double', got '" + precision + "'");
  if (isa == "best") b.isa = kernels::best_isa();
  else if (isa == "scalar") b.isa = kernels::Isa::scalar;
  else if (isa == "avx2") b.isa = kernels::Isa::avx2;
  else if (isa == "avx512") b.isa = kernels::Isa::avx512;
  else throw InvalidInput("isa must be best, scalar, avx2 or avx512, got '" + isa + "'");
  if (!kernels::isa_supported(b.isa))
    throw InvalidInput("isa " + isa + " is not supported by this CPU or build");
  return b;
}

void bind_kernel(nb::module_& m) {
  {
    nb::list terms, checks, quantities;
    for (std::size_t t = 0; t < soa::kNumCostTerms; ++t) terms.append(std::string(soa::cost_term_name(static_cast<soa::CostTerm>(t))));
    for (std::size_t c = 0; c < soa::kNumChecks; ++c) checks.append(std::string(soa::check_name(static_cast<soa::Check>(c))));
    for (std::size_t q = 0; q < soa::kNumPointQuantities; ++q)
      quantities.append(std::string(soa::point_quantity_name(static_cast<soa::PointQuantity>(q))));
    m.attr("COST_TERMS") = nb::tuple(terms);
    m.attr("CHECKS") = nb::tuple(checks);
    m.attr("POINT_QUANTITIES") = nb::tuple(quantities);
  }
  m.def("best_isa", [] { return std::string(kernels::isa_name(kernels::best_isa())); },
        "The widest instruction set this CPU and build run (FASTFRENET_ISA narrows it).");
  m.def("isa_supported", [](const std::string& isa) {
    try { backend_of("float", isa); return true; } catch (const InvalidInput&) { return false; } }, nb::arg("isa"));

  nb::class_<kernels::FrenetState>(m, "FrenetState", "A state in the Frenet frame (time derivatives; d_s, d_ss: arc-length ones).")
      .def("__init__", [](kernels::FrenetState* f, double s, double s_dot, double s_ddot, double d, double d_dot, double d_ddot,
                          double d_s, double d_ss) {
        for (double v : {s, s_dot, s_ddot, d, d_dot, d_ddot, d_s, d_ss}) require_finite(v, "FrenetState value");
        new (f) kernels::FrenetState{s, s_dot, s_ddot, d, d_dot, d_ddot, d_s, d_ss};
      }, nb::arg("s") = 0.0, nb::arg("s_dot") = 0.0, nb::arg("s_ddot") = 0.0, nb::arg("d") = 0.0, nb::arg("d_dot") = 0.0,
         nb::arg("d_ddot") = 0.0, nb::arg("d_s") = 0.0, nb::arg("d_ss") = 0.0)
      .def_rw("s", &kernels::FrenetState::s).def_rw("s_dot", &kernels::FrenetState::s_dot)
      .def_rw("s_ddot", &kernels::FrenetState::s_ddot).def_rw("d", &kernels::FrenetState::d)
      .def_rw("d_dot", &kernels::FrenetState::d_dot).def_rw("d_ddot", &kernels::FrenetState::d_ddot)
      .def_rw("d_s", &kernels::FrenetState::d_s).def_rw("d_ss", &kernels::FrenetState::d_ss)
      .def("__repr__", [](const kernels::FrenetState& f) {
        return "FrenetState(s=" + std::to_string(f.s) + ", s_dot=" + std::to_string(f.s_dot) + ", d=" + std::to_string(f.d) + ")";
      });

  nb::class_<planner::CartesianState>(m, "CartesianState", "A Cartesian state of the planned point.")
      .def("__init__", [](planner::CartesianState* c, double x, double y, double heading, double velocity,
                          double acceleration, double curvature) {
        new (c) planner::CartesianState{x, y, heading, velocity, acceleration, curvature};
      }, nb::arg("x") = 0.0, nb::arg("y") = 0.0, nb::arg("heading") = 0.0, nb::arg("velocity") = 0.0,
         nb::arg("acceleration") = 0.0, nb::arg("curvature") = 0.0)
      .def_rw("x", &planner::CartesianState::x).def_rw("y", &planner::CartesianState::y)
      .def_rw("heading", &planner::CartesianState::heading).def_rw("velocity", &planner::CartesianState::velocity)
      .def_rw("acceleration", &planner::CartesianState::acceleration)
      .def_rw("curvature", &planner::CartesianState::curvature);

  nb::class_<ReferencePath>(m, "ReferencePath", "A reference curve as uniform arc-length tables (x, y, theta, kappa, dkappa).")
      .def_static("from_polyline", [](const nb::ndarray<nb::ro>& points, double spacing) {
        return ReferencePath::from_polyline(points_of(points, "points"), spacing);
      }, nb::arg("points"), nb::arg("spacing") = 0.5,
         "From an (N, 2) float64 array: resampled by arc length, heading and curvature by central differences.")
      .def_static("fit", [](const nb::ndarray<nb::ro>& points, double tolerance, double spacing, double knot_spacing) {
        planner::SplineFitOptions o;
        o.tolerance = tolerance, o.spacing = spacing, o.knot_spacing = knot_spacing;
        return planner::fit_reference_path(points_of(points, "points"), o).path;
      }, nb::arg("points"), nb::arg("tolerance") = 0.2, nb::arg("spacing") = 0.5, nb::arg("knot_spacing") = 1.0,
         "A smoothing quintic spline through an (N, 2) array within `tolerance` m (the closed loop's reference fit).")
      .def_prop_ro("length", &ReferencePath::length)
      .def_prop_ro("s_begin", &ReferencePath::s_begin)
      .def_prop_ro("s_end", &ReferencePath::s_end)
      .def_prop_ro("spacing", &ReferencePath::spacing)
      .def_prop_ro("knots", &ReferencePath::knots)
      .def_prop_ro("x", [](nb::handle self) { const auto& p = nb::cast<const ReferencePath&>(self); return view(p.x().data(), p.knots(), self); })
      .def_prop_ro("y", [](nb::handle self) { const auto& p = nb::cast<const ReferencePath&>(self); return view(p.y().data(), p.knots(), self); })
      .def_prop_ro("theta", [](nb::handle self) { const auto& p = nb::cast<const ReferencePath&>(self); return view(p.theta().data(), p.knots(), self); })
      .def_prop_ro("kappa", [](nb::handle self) { const auto& p = nb::cast<const ReferencePath&>(self); return view(p.kappa().data(), p.knots(), self); })
      .def_prop_ro("dkappa", [](nb::handle self) { const auto& p = nb::cast<const ReferencePath&>(self); return view(p.dkappa().data(), p.knots(), self); });

  nb::class_<CurvilinearFrame>(m, "CurvilinearFrame", "The Frenet frame of a reference path (with straight extensions).")
      .def("__init__", [](CurvilinearFrame* f, const ReferencePath& path, double extension) {
        CurvilinearFrame::Options o;
        o.extension = extension;
        new (f) CurvilinearFrame(path, o);
      }, nb::arg("path"), nb::arg("extension") = 30.0)
      .def("__init__", [](CurvilinearFrame* f, const nb::ndarray<nb::ro>& points, double extension) {
        CurvilinearFrame::Options o;
        o.extension = extension;
        new (f) CurvilinearFrame(ReferencePath::from_polyline(points_of(points, "points"), 0.5), o);
      }, nb::arg("points"), nb::arg("extension") = 30.0, "From an (N, 2) polyline (0.5 m spacing).")
      .def_prop_ro("path", [](const CurvilinearFrame& f) -> const ReferencePath& { return f.path(); }, nb::rv_policy::reference_internal)
      .def_prop_ro("s_min", &CurvilinearFrame::s_min).def_prop_ro("s_max", &CurvilinearFrame::s_max)
      .def("project", [](const CurvilinearFrame& f, const nb::ndarray<nb::ro>& points) {
        const auto p = points_of(points, "points");
        std::vector<planner::Projection> out(p.size());
        {
          nb::gil_scoped_release release;
          f.project(p, out);
        }
        std::vector<double> s(p.size()), d(p.size());
        std::vector<bool> in_range(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) s[i] = out[i].s, d[i] = out[i].d;
        nb::dict r;
        r["s"] = owned(std::move(s));
        r["d"] = owned(std::move(d));
        std::vector<std::uint8_t> ok(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) ok[i] = out[i].in_range;
        r["in_range"] = owned(std::move(ok));
        return r;
      }, nb::arg("points"), "Projects an (M, 2) array: dict of arrays s, d, in_range (each search starts at the previous point).")
      .def("to_frenet", [](const CurvilinearFrame& f, const planner::CartesianState& c) { return f.to_frenet(c); }, nb::arg("state"))
      .def("to_cartesian", [](const CurvilinearFrame& f, const kernels::FrenetState& s) { return f.to_cartesian(s); }, nb::arg("state"));

  nb::class_<planner::SamplingSettings>(m, "SamplingSettings", "The sampling configuration (the peer's planning.yaml defaults).")
      .def(nb::init<>())
      .def_rw("dt", &planner::SamplingSettings::dt).def_rw("horizon", &planner::SamplingSettings::horizon)
      .def_rw("t_min", &planner::SamplingSettings::t_min).def_rw("d_min", &planner::SamplingSettings::d_min)
      .def_rw("d_max", &planner::SamplingSettings::d_max).def_rw("a_max", &planner::SamplingSettings::a_max)
      .def_rw("v_max", &planner::SamplingSettings::v_max).def_rw("v_cap", &planner::SamplingSettings::v_cap)
      .def_rw("low_velocity_threshold", &planner::SamplingSettings::low_velocity_threshold)
      .def_rw("low_velocity_min_arc_length", &planner::SamplingSettings::low_velocity_min_arc_length)
      .def_rw("low_velocity_end_in_arc_length", &planner::SamplingSettings::low_velocity_end_in_arc_length);

  using ES = kernels::EvaluationSettings;
  nb::class_<ES>(m, "EvaluationSettings", "Time grid, kinematic limits and cost weights of the fused kernel.")
      .def(nb::init<>())
      .def_prop_rw("dt", [](const ES& s) { return s.grid.dt; }, [](ES& s, double v) { s.grid.dt = v; })
      .def_prop_rw("points", [](const ES& s) { return s.grid.points; }, [](ES& s, std::size_t v) { s.grid.points = v; })
      .def_prop_rw("a_max", [](const ES& s) { return s.limits.a_max; }, [](ES& s, double v) { s.limits.a_max = v; })
      .def_prop_rw("v_switch", [](const ES& s) { return s.limits.v_switch; }, [](ES& s, double v) { s.limits.v_switch = v; })
      .def_prop_rw("kappa_max", [](const ES& s) { return s.limits.kappa_max; }, [](ES& s, double v) { s.limits.kappa_max = v; })
      .def_prop_rw("kappa_dot_max", [](const ES& s) { return s.limits.kappa_dot_max; }, [](ES& s, double v) { s.limits.kappa_dot_max = v; })
      .def_prop_rw("desired_velocity", [](const ES& s) { return s.weights.desired_velocity; }, [](ES& s, double v) { s.weights.desired_velocity = v; })
      .def_prop_rw("velocity_offset_form",
                   [](const ES& s) {
                     return std::string(s.weights.velocity_offset_form == kernels::VelocityOffsetForm::integral
                                            ? "integral" : "frenetix_tail_norm");
                   },
                   [](ES& s, const std::string& f) {
                     if (f == "integral") s.weights.velocity_offset_form = kernels::VelocityOffsetForm::integral;
                     else if (f == "frenetix_tail_norm") s.weights.velocity_offset_form = kernels::VelocityOffsetForm::frenetix_tail_norm;
                     else throw InvalidInput("velocity_offset_form must be 'integral' or 'frenetix_tail_norm', got '" + f + "'");
                   },
                   "'integral': int |v - v_des| dt + (v(T) - v_des)^2 (FastFrenet's); 'frenetix_tail_norm': the L2 norm of\n"
                   "v - v_des over the last points // 2 points + (v(T) - v_des)^2 (the frenetix 0.1.3 core's)")
      .def_prop_rw("desired_offset", [](const ES& s) { return s.weights.desired_offset; }, [](ES& s, double v) { s.weights.desired_offset = v; })
      .def_rw("check_whole_horizon", &ES::check_whole_horizon)
      .def_prop_rw("weights", [](const ES& s) { return weights_dict(s.weights); },
                   [](ES& s, const nb::dict& d) { set_weights(s.weights, d); },
                   "dict term -> weight; setting it changes the terms named (unknown names are an error)")
      .def("validate", [](const ES& s, const CurvilinearFrame& f) { kernels::validate(f.view(), s); }, nb::arg("frame"));

  m.def("reference_workload", [] {
    auto w = planner::reference_workload();
    nb::dict d;
    d["path"] = nb::cast(std::move(w.path));
    d["state"] = nb::cast(w.state);
    d["sampling"] = nb::cast(w.sampling);
    d["settings"] = nb::cast(w.evaluation);
    return d;
  }, "The paper's timing workload (docs/benchmarks.md): dict with path, state, sampling, settings.");

  nb::class_<PyBatch>(m, "TrajectoryBatch",
      "Sampled trajectories, structure-of-arrays. Columns are indexed by slot; padding slots (trajectory == -1 in\n"
      "`trajectory`) are evaluated but never reported. Result properties are read-only numpy views of the batch's\n"
      "columns (no copy): they stay valid while the batch lives and show the latest evaluation.")
      .def_prop_ro("trajectory_count", [](const PyBatch& b) { return b.batch.trajectory_count; })
      .def_prop_ro("slot_count", [](const PyBatch& b) { return b.batch.slot_size(); })
      .def_prop_ro("group_count", [](const PyBatch& b) { return b.batch.group_size(); })
      .def_prop_ro("evaluated", [](const PyBatch& b) { return b.evaluated; })
      .def_prop_ro("trajectory", [](nb::handle self) {
        const auto& b = nb::cast<const PyBatch&>(self).batch;
        return view(b.slot_trajectory.data(), b.slot_size(), self);
      }, "slot -> the caller's trajectory index (4294967295 for padding)")
      .def("real_slots", [](const PyBatch& b) {
        std::vector<std::uint32_t> s;
        for (std::size_t i = 0; i < b.batch.slot_size(); ++i)
          if (!b.batch.is_padding(i)) s.push_back(static_cast<std::uint32_t>(i));
        return owned(std::move(s));
      }, "the slots that hold trajectories (not padding), ascending")
      .def_prop_ro("feasible", [](nb::handle self) {
        const auto& b = nb::cast<const PyBatch&>(self);
        b.require_evaluated("feasible");
        return view(b.batch.feasible.data(), b.batch.slot_size(), self);
      })
      .def_prop_ro("total_cost", [](nb::handle self) {
        const auto& b = nb::cast<const PyBatch&>(self);
        b.require_evaluated("total_cost");
        return view(b.batch.total_cost.data(), b.batch.slot_size(), self);
      })
      .def("cost", [](nb::handle self, const std::string& term) {
        const auto& b = nb::cast<const PyBatch&>(self);
        b.require_evaluated("cost");
        const auto& c = b.batch.cost[static_cast<std::size_t>(cost_term_of(term))];
        if (c.size() != b.batch.slot_size())
          throw InvalidInput("cost term " + term + " is an obstacle term: the kernel alone does not compute it (run evaluate_obstacles)");
        return view(c.data(), c.size(), self);
      }, nb::arg("term"), "unweighted cost term per slot (float32 view)")
      .def("first_violation", [](nb::handle self, const std::string& check) {
        const auto& b = nb::cast<const PyBatch&>(self);
        b.require_evaluated("first_violation");
        const auto& c = b.batch.first_violation[static_cast<std::size_t>(check_of(check))];
        return view(c.data(), c.size(), self);
      }, nb::arg("check"), "first violating point per slot, -1 where the check holds")
      .def("order", [](nb::handle self, int threads) {
        auto& b = nb::cast<PyBatch&>(self);
        b.require_evaluated("order");
        {
          nb::gil_scoped_release release;
          kernels::order_trajectories(b.batch, b.order, b.executor_for(threads), &b.ordering);
        }
        return view(b.order.data(), b.order.size(), self);
      }, nb::arg("threads") = 1,
         "every real slot: feasible first, then by total cost, ties by slot (a read-only view the batch owns: the\n"
         "next order() call rewrites it; copy it to keep one)")
      .def("states", [](PyBatch& b, const nb::ndarray<nb::ro>& slots, std::optional<std::vector<std::string>> quantities) {
        b.require_evaluated("states");
        if (slots.dtype() != nb::dtype<std::uint32_t>() && slots.dtype() != nb::dtype<std::int64_t>())
          throw InvalidInput("slots must be an integer array (uint32 or int64)");
        if (slots.ndim() != 1) throw InvalidInput("slots must be 1-dimensional");
        std::vector<std::uint32_t> s(slots.shape(0));
        for (std::size_t i = 0; i < s.size(); ++i) {
          const std::int64_t v = slots.dtype() == nb::dtype<std::uint32_t>()
                                     ? static_cast<const std::uint32_t*>(slots.data())[i * slots.stride(0)]
                                     : static_cast<const std::int64_t*>(slots.data())[i * slots.stride(0)];
          if (v < 0 || static_cast<std::size_t>(v) >= b.batch.slot_size() || b.batch.is_padding(static_cast<std::size_t>(v)))
            throw InvalidInput("slot " + std::to_string(v) + " is not a trajectory of this batch");
          s[i] = static_cast<std::uint32_t>(v);
        }
        std::vector<soa::PointQuantity> qs;
        if (quantities) for (const auto& q : *quantities) qs.push_back(quantity_of(q));
        else for (std::size_t q = 0; q < soa::kNumPointQuantities; ++q) qs.push_back(static_cast<soa::PointQuantity>(q));
        soa::PointStates out;
        const kernels::ReferencePathView path = path_view(b.frame);
        {
          nb::gil_scoped_release release;
          kernels::evaluate_states(b.batch, s, path, b.settings, b.backend, out, qs);
        }
        nb::dict r;
        for (const auto q : qs) {
          std::vector<double> v(out.size() * out.points());
          for (std::size_t k = 0; k < out.size(); ++k) {
            const auto row = out.row(q, k);
            std::copy(row.begin(), row.end(), v.begin() + static_cast<std::ptrdiff_t>(k * out.points()));
          }
          r[std::string(soa::point_quantity_name(q)).c_str()] = owned(std::move(v), out.size(), out.points());
        }
        return r;
      }, nb::arg("slots"), nb::arg("quantities") = nb::none(),
         "per-point states of these slots by the same fused kernel: dict quantity -> (len(slots), points) array")
      .def("_column_address", [](const PyBatch& b, const std::string& name) {
        if (name == "total_cost") return reinterpret_cast<std::uintptr_t>(b.batch.total_cost.data());
        if (name == "feasible") return reinterpret_cast<std::uintptr_t>(b.batch.feasible.data());
        if (name == "trajectory") return reinterpret_cast<std::uintptr_t>(b.batch.slot_trajectory.data());
        return reinterpret_cast<std::uintptr_t>(b.batch.cost[static_cast<std::size_t>(cost_term_of(name))].data());
      }, "the address of a column's first value (tests check that the views alias it)");

  m.def("sample", [](int level, const kernels::FrenetState& state, const planner::SamplingSettings& sampling) {
    auto b = new_batch();
    {
      nb::gil_scoped_release release;
      planner::fill_batch(planner::reference_grid(level, state, sampling), state, sampling, b->batch);
    }
    return b;
  }, nb::arg("level"), nb::arg("state"), nb::arg("sampling") = planner::SamplingSettings{},
     "The paper's sampling grid at `level` (0: 48 trajectories ... 5: ~90,000) around `state`.");

  m.def("sample_end_states", [](const nb::ndarray<nb::ro>& end_states, const kernels::FrenetState& state,
                                const planner::SamplingSettings& sampling, const std::string& mode) {
    planner::LongitudinalMode lm;
    if (mode == "velocity") lm = planner::LongitudinalMode::velocity;
    else if (mode == "position") lm = planner::LongitudinalMode::position;
    else throw InvalidInput("mode must be 'velocity' or 'position', got '" + mode + "'");
    std::size_t rows = 0;
    const auto v = checked_matrix(end_states, 7, "end_states", &rows);
    if (rows == 0) throw InvalidInput("end_states has no rows (zero samples)");
    std::vector<planner::EndState> es(rows);
    for (std::size_t i = 0; i < rows; ++i) {
      const double* r = &v[7 * i];
      es[i] = {r[0], lm, r[1], r[2], r[3], r[4], r[5], r[6]};
    }
    auto b = new_batch();
    {
      nb::gil_scoped_release release;
      planner::fill_batch(std::span<const planner::EndState>(es), state, sampling, b->batch);
    }
    return b;
  }, nb::arg("end_states"), nb::arg("state"), nb::arg("sampling") = planner::SamplingSettings{},
     nb::arg("mode") = "velocity",
     "A batch of the caller's end states: an (K, 7) float64 array of t1, s1 (position mode), v1, a1, d1, d1_dot,\n"
     "d1_ddot; trajectory k is row k.");

  m.def("evaluate", [](nb::handle batch, nb::handle frame_obj, const kernels::EvaluationSettings& settings,
                       const std::string& precision, const std::string& isa, int threads) {
    auto& b = nb::cast<PyBatch&>(batch);
    const kernels::ReferencePathView path = path_view(frame_obj);
    const kernels::Backend backend = backend_of(precision, isa);
    const kernels::Executor* ex = b.executor_for(threads);
    {
      nb::gil_scoped_release release;
      kernels::evaluate(b.batch, path, settings, backend, ex);
    }
    b.settings = settings, b.backend = backend, b.frame = nb::borrow(frame_obj), b.evaluated = true;
    b.obstacles_added = false;
  }, nb::arg("batch"), nb::arg("path"), nb::arg("settings"), nb::arg("precision") = "float", nb::arg("isa") = "best",
     nb::arg("threads") = 1,
     "Runs the fused kernel along `path` (a CurvilinearFrame or a ReferencePath) (Frenet -> Cartesian -> feasibility -> costs) over the batch; the GIL is released.\n"
     "threads: 1 (this thread), 0 (every core) or a count.");

  m.def("evaluate_obstacles", [](nb::handle batch, const nb::ndarray<nb::ro>& predictions, double ego_length,
                                 double ego_width, std::optional<std::vector<std::int64_t>> ids, bool skip_infeasible,
                                 int threads) {
    auto& b = nb::cast<PyBatch&>(batch);
    b.require_evaluated("evaluate_obstacles");
    if (b.obstacles_added) throw InvalidInput("evaluate_obstacles already ran on this evaluation (evaluate again first)");
    if (predictions.device_type() != nb::device::cpu::value || predictions.dtype() != nb::dtype<double>() ||
        predictions.ndim() != 3 || predictions.shape(2) != 5)
      throw InvalidInput("predictions must be a float64 (obstacles, steps, 5) array of x, y, cov_xx, cov_xy, cov_yy");
    const std::size_t k = predictions.shape(0), steps = predictions.shape(1);
    const bool contiguous = predictions.stride(2) == 1 && predictions.stride(1) == 5 &&
                            (k <= 1 || predictions.stride(0) == static_cast<std::int64_t>(5 * steps));
    if (k > 0 && steps > 0 && !contiguous) throw InvalidInput("predictions must be C-contiguous (numpy.ascontiguousarray)");
    if (ids && ids->size() != k)
      throw InvalidInput("ids has " + std::to_string(ids->size()) + " entries for " + std::to_string(k) + " obstacles");
    kernels::ObstacleSteps table;
    table.resize(k, steps);
    if (ids) table.ids = *ids;
    const double* v = static_cast<const double*>(predictions.data());
    for (std::size_t o = 0; o < k; ++o)
      for (std::size_t i = 0; i < steps; ++i) {
        const double* r = v + 5 * (o * steps + i);
        int finite = 0;
        for (int c = 0; c < 5; ++c) finite += std::isfinite(r[c]) ? 1 : 0;
        if (finite == 0) continue;  // all NaN: the obstacle has no prediction at this step
        if (finite != 5)
          throw InvalidInput("predictions of obstacle " + std::to_string(ids ? (*ids)[o] : static_cast<std::int64_t>(o)) +
                             " at step " + std::to_string(i) + " mix finite and non-finite values (NaN in all five marks "
                             "a step without prediction)");
        table.set(o, i, r[0], r[1], r[2], r[3], r[4]);
      }
    if (k > 0) table.prepare();
    kernels::ObstacleCostSettings cs;
    cs.ego_half_length = ego_length / 2.0, cs.ego_half_width = ego_width / 2.0;
    cs.skip_infeasible = skip_infeasible;
    const kernels::ReferencePathView path = path_view(b.frame);
    const kernels::Executor* ex = b.executor_for(threads);
    {
      nb::gil_scoped_release release;
      kernels::evaluate_obstacle_costs(b.batch, path, b.settings, table, cs, b.backend, ex);
    }
    b.obstacles_added = true;
  }, nb::arg("batch"), nb::arg("predictions"), nb::arg("ego_length"), nb::arg("ego_width"), nb::arg("ids") = nb::none(),
     nb::arg("skip_infeasible") = true, nb::arg("threads") = 1,
     "Adds the obstacle cost terms (collision_probability, distance_to_obstacles, mahalanobis; weights from the\n"
     "settings of the last evaluate) to an evaluated batch, as the planner's obstacle stage: `predictions` is an\n"
     "(obstacles, points, 5) float64 array of Gaussian positions on the batch's time grid (x, y, cov_xx, cov_xy,\n"
     "cov_yy; all five NaN where an obstacle has no prediction), the ego a length x width rectangle centred on the\n"
     "planned point along its heading. Their unweighted values are then cost(term); total_cost includes them.\n"
     "skip_infeasible: leave the terms of vectors of infeasible trajectories at 0. The GIL is released.");
}

}  // namespace fastfrenet::python
