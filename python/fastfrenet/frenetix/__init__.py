"""fastfrenet.frenetix: the part of the frenetix Python API (the peer's C++ core, PyPI frenetix 0.1.3 / 0.4.0)
that a sampling planner drives, on FastFrenet's kernel. Put it in place of frenetix without changing the planner::

    import fastfrenet.frenetix
    fastfrenet.frenetix.install()   # `import frenetix` (and its submodules) now give this facade

Same class names, constructor arguments and attribute names; FastFrenet's math underneath. Deliberate differences
from the peer's numbers (docs/python.md): the exact Werling heading atan(d_s / (1 - kappa_r d)), full second
derivatives, the polynomials end at t1 exactly (the peer: int(t1 / dt) steps), FastFrenet's cost definitions
(docs/math.md), feasabilityMap values 1 for a violated check (the peer counts the violating points), and a
trajectory that leaves the Frenet frame is infeasible. Trajectory objects are made lazily: a planner that looks
at the best few pays for the best few. What is not supported raises NotImplementedError naming it.
"""
from __future__ import annotations

import numpy as np

import fastfrenet as _ff

from . import trajectory_functions  # noqa: F401
from .trajectory_functions import FillCoordinates
from .trajectory_functions.cost_functions import CostStrategy
from .trajectory_functions.feasability_functions import FeasabilityStrategy

_UNLIMITED = 1e9  # a limit no trajectory reaches: the check of a feasibility function that was not added


class CoordinateSystemWrapper:
    """The curvilinear frame of a reference polyline ((N, 2) float64), with the peer's attribute names."""

    def __init__(self, ref_path):
        pts = np.ascontiguousarray(ref_path, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise _ff.InvalidInput(f"ref_path must be an (N, 2) array with N >= 2, got shape {pts.shape}")
        seg = np.hypot(*np.diff(pts, axis=0).T)
        spacing = float(min(0.5, max(np.median(seg[seg > 0]) if np.any(seg > 0) else 0.5, 1e-3)))
        self._path = _ff.ReferencePath.from_polyline(pts, spacing)
        self.frame = _ff.CurvilinearFrame(self._path)
        p = self._path
        self.ref_line = pts
        self.ref_pos = p.s_begin + p.spacing * np.arange(p.knots)
        self.ref_theta = np.array(p.theta)
        self.ref_curv = np.array(p.kappa)
        self.ref_curv_d = np.array(p.dkappa)
        self.ref_curv_dd = np.gradient(self.ref_curv_d, p.spacing)


class PoseWithCovariance:
    """A predicted pose: position (x, y, z), orientation as a quaternion (x, y, z, w), 6 x 6 covariance (the first
    two rows and columns are the position's)."""

    def __init__(self, position, orientation, covariance):
        self.position = np.asarray(position, dtype=float).reshape(-1)
        self.orientation = np.asarray(orientation, dtype=float).reshape(-1)
        self.covariance = np.asarray(covariance, dtype=float)
        if self.position.shape != (3,) or self.orientation.shape != (4,) or self.covariance.shape != (6, 6):
            raise _ff.InvalidInput(f"PoseWithCovariance needs a position of 3, an orientation of 4 and a 6 x 6 "
                                   f"covariance, got {self.position.shape}, {self.orientation.shape}, "
                                   f"{self.covariance.shape}")


class PredictedObject:
    """An obstacle's predicted path (PoseWithCovariance per step from the next one on). frenetix 0.1.3 takes
    (object_id, predictedPath), 0.4.0 also length and width (kept; the collision probability uses the ego box)."""

    def __init__(self, object_id: int, predictedPath, length: float = 0.0, width: float = 0.0):
        self.object_id, self.predictedPath = int(object_id), list(predictedPath)
        self.length, self.width = float(length), float(width)
        for i, p in enumerate(self.predictedPath):
            if not isinstance(p, PoseWithCovariance):
                raise TypeError(f"PredictedObject {object_id}: predictedPath[{i}] is not a PoseWithCovariance")


class CartesianSample:
    def __init__(self, st):
        self.x, self.y, self.theta = st["x"][0], st["y"][0], st["heading"][0]
        self.v, self.a = st["velocity"][0], st["acceleration"][0]
        self.kappa, self.kappa_dot = st["curvature"][0], st["curvature_rate"][0]
        self.is_initialized = True


def _arc_length_derivatives(d_dot, d_ddot, s_dot, s_ddot):
    """d' = d_dot / s_dot and d'' = (d_ddot - d' s_ddot) / s_dot^2, exact where the car moves; where it stands
    (|s_dot| < 1e-6) the last moving point's values are kept."""
    moving = np.abs(s_dot) >= 1e-6
    safe = np.where(moving, s_dot, 1.0)
    d_s = np.where(moving, d_dot / safe, np.nan)
    d_ss = np.where(moving, (d_ddot - d_s * s_ddot) / (safe * safe), np.nan)
    for v in (d_s, d_ss):
        idx = np.where(moving, np.arange(len(v)), 0)
        np.maximum.accumulate(idx, out=idx)
        v[:] = np.where(np.isnan(v[idx]), 0.0, v[idx])
    return d_s, d_ss


class CurviLinearSample:
    """The Frenet states of a trajectory. In low-velocity mode d_dot and d_ddot are the derivatives along the arc
    length, d' and d'' (as the peer stores them, and as a planner passes them back as the next start state: dd0,
    ddd0 of the sampling matrix); otherwise time derivatives."""

    def __init__(self, st, cs: CoordinateSystemWrapper, low_velocity: bool = False):
        self.s, self.s_dot, self.s_ddot = st["s"][0], st["s_dot"][0], st["s_ddot"][0]
        self.d, self.d_dot, self.d_ddot = st["d"][0], st["d_dot"][0], st["d_ddot"][0]
        if low_velocity:
            self.d_dot, self.d_ddot = _arc_length_derivatives(self.d_dot, self.d_ddot, self.s_dot, self.s_ddot)
        # heading relative to the reference direction at s
        ref = np.interp(self.s, cs.ref_pos, cs.ref_theta)
        self.theta = np.angle(np.exp(1j * (st["heading"][0] - ref)))
        self.is_initialized = True


class InitialCartesianSample:
    """The Cartesian start state of an initial-state TrajectorySample (scalars, as the peer's)."""

    def __init__(self, x, y, theta, v, a):
        self.x, self.y, self.theta, self.v, self.a = float(x), float(y), float(theta), float(v), float(a)
        self.kappa = self.kappa_dot = 0.0
        self.is_initialized = True


class InitialCurviLinearSample:
    """The Frenet start state ComputeInitialState fills in (zeros and not initialized before)."""

    def __init__(self):
        self.s = self.s_dot = self.s_ddot = self.d = self.d_dot = self.d_ddot = self.theta = 0.0
        self.is_initialized = False


class TrajectorySample:
    """One trajectory; its states are computed on first access (by the same fused kernel as the verdicts).

    `TrajectorySample(x0, y0, orientation0, acceleration0, velocity0)` is the peer's initial-state sample: a
    Cartesian start state whose `curvilinear` state `trajectory_functions.ComputeInitialState` fills in."""

    def __init__(self, x0: float, y0: float, orientation0: float, acceleration0: float, velocity0: float):
        values = [x0, y0, orientation0, acceleration0, velocity0]
        if not all(np.isfinite(float(v)) for v in values):
            raise _ff.InvalidInput(f"TrajectorySample: the initial state must be finite, got {values}")
        self._ev, self._slot, self.uniqueId = None, 0, 0
        self._initial_cartesian = InitialCartesianSample(x0, y0, orientation0, velocity0, acceleration0)
        self._initial_curvilinear = InitialCurviLinearSample()
        self._initial_parameters = np.zeros(13)
        self.dt, self.valid, self.feasible, self.cost = 0.0, True, True, 0.0
        self._coll_detected = False
        self._states = None

    @classmethod
    def _of_batch(cls, ev: "_Evaluation", slot: int, index: int, feasible: bool, cost: float) -> "TrajectorySample":
        t = cls.__new__(cls)
        t._ev, t._slot, t.uniqueId = ev, slot, index
        t.dt = ev.dt
        t.valid = True
        t._coll_detected = False
        t._states = None
        t.feasible, t.cost = feasible, cost
        return t

    @property
    def sampling_parameters(self) -> np.ndarray:
        if self._ev is None:
            return self._initial_parameters
        return self._ev.matrix[self.uniqueId].copy()

    def _st(self):
        if self._states is None:
            self._states = self._ev.batch.states(np.array([self._slot], dtype=np.int64))
        return self._states

    @property
    def cartesian(self) -> CartesianSample:
        if self._ev is None:
            return self._initial_cartesian
        return CartesianSample(self._st())

    @property
    def curvilinear(self) -> CurviLinearSample:
        if self._ev is None:
            return self._initial_curvilinear
        return CurviLinearSample(self._st(), self._ev.coordinate_system, self._ev.low_velocity)

    @property
    def costMap(self) -> dict:
        if self._ev is None:
            return {}
        return {name: (float(raw[self._slot]), float(weighted[self._slot]))
                for name, raw, weighted in self._ev.cost_columns()}

    @property
    def feasabilityMap(self) -> dict:
        if self._ev is None:
            return {}
        return {name: float(violated[self._slot]) for name, violated in self._ev.violation_columns()}


class _Evaluation:
    """What one evaluate_all_current_functions computed, as its trajectory samples need it: they stay valid (and
    lazy) after the handler moves on to the next cycle. The per-slot columns of the cost and feasibility maps are
    made once, on the first sample that asks (a planner that logs every infeasible trajectory's map pays a dict
    per trajectory, not a pass over the batch)."""
    __slots__ = ("batch", "matrix", "coordinate_system", "costs", "feasibility", "dt", "low_velocity", "_cost_cols",
                 "_violation_cols")

    def __init__(self, batch, matrix, coordinate_system, costs, feasibility, dt, low_velocity):
        self.batch, self.matrix, self.coordinate_system = batch, matrix, coordinate_system
        self.costs, self.feasibility, self.dt = list(costs), list(feasibility), dt
        self.low_velocity = low_velocity
        self._cost_cols = self._violation_cols = None

    def cost_columns(self):
        if self._cost_cols is None:
            cols = []
            for f in self.costs:
                raw = f.scale(self.dt) * self.batch.cost(f.term).astype(float)
                cols.append((f.function_name, raw, f.cost_weight * raw))
            self._cost_cols = cols
        return self._cost_cols

    def violation_columns(self):
        if self._violation_cols is None:
            self._violation_cols = [(f.name, (self.batch.first_violation(f.check) >= 0).astype(float))
                                    for f in self.feasibility if f.check]
        return self._violation_cols


class TrajectoryHandler:
    def __init__(self, dt: float):
        if not (dt > 0):
            raise _ff.InvalidInput(f"dt must be > 0, got {dt}")
        self.dt = float(dt)
        self._costs: dict[str, CostStrategy] = {}
        self._feasibility: dict[str, FeasabilityStrategy] = {}
        self._coordinates: FillCoordinates | None = None
        self.precision, self.isa = "double", "best"  # the peer computes in double
        self.reset_Trajectories()

    # ---- functions
    def add_function(self, function):
        if not isinstance(function, FillCoordinates):
            raise NotImplementedError(f"fastfrenet.frenetix: {type(function).__name__} is not supported "
                                      "(FillCoordinates is)")
        self._coordinates = function

    def add_feasability_function(self, function: FeasabilityStrategy):
        if not isinstance(function, FeasabilityStrategy):
            raise TypeError("add_feasability_function needs a feasability_functions.* object")
        self._feasibility[function.name] = function

    def add_cost_function(self, function: CostStrategy):
        if not isinstance(function, CostStrategy):
            raise TypeError("add_cost_function needs a cost_functions.* object")
        for other in self._costs.values():
            if other.term == function.term and other.function_name != function.function_name:
                raise _ff.InvalidInput(f"cost functions {other.function_name} and {function.function_name} "
                                       "compute the same term")
        self._costs[function.function_name] = function

    def clear_cost_functions(self):
        self._costs.clear()

    def set_all_cost_weights_to_zero(self):
        for f in self._costs.values():
            f.cost_weight = 0.0

    def get_cost_functions(self):
        return iter(self._costs.items())

    def get_feasability_functions(self):
        return iter(self._feasibility.items())

    def get_other_functions(self):
        return iter([("FillCoordinates", self._coordinates)] if self._coordinates else [])

    # ---- trajectories
    def reset_Trajectories(self):
        self._matrix = np.zeros((0, 13))
        self._low_velocity = False
        self._batch = None
        self._order = None

    def generate_trajectories(self, samplingMatrix, lowVelocityMode: bool):
        m = np.ascontiguousarray(samplingMatrix, dtype=float)
        if m.ndim != 2 or m.shape[1] != 13:
            raise _ff.InvalidInput(f"samplingMatrix must have 13 columns (t0, t1, s0, ss0, sss0, ss1, sss1, d0, dd0, "
                                   f"ddd0, d1, dd1, ddd1), got shape {m.shape}")
        if len(m) == 0:
            raise _ff.InvalidInput("samplingMatrix has no rows (zero samples)")
        if not np.all(np.isfinite(m)):
            raise _ff.InvalidInput("samplingMatrix must be finite")
        initial = m[:, [0, 2, 3, 4, 7, 8, 9]]
        if np.any(np.abs(initial - initial[0]) > 1e-12):
            raise _ff.InvalidInput("fastfrenet.frenetix: every row must start from the same state (t0, s0, ss0, "
                                   "sss0, d0, dd0, ddd0): FastFrenet samples one batch per planning cycle")
        if initial[0, 0] != 0.0:
            raise _ff.InvalidInput(f"t0 must be 0, got {initial[0, 0]}")
        self._matrix = np.concatenate([self._matrix, m]) if len(self._matrix) else m
        self._low_velocity = bool(lowVelocityMode)
        self._batch, self._order = None, None

    def generate_stopping_trajectories(self, *args):
        raise NotImplementedError("fastfrenet.frenetix: generate_stopping_trajectories is not supported yet")

    def _settings(self):
        if self._coordinates is None:
            raise _ff.InvalidInput("add FillCoordinates (add_function) before evaluating")
        e = _ff.EvaluationSettings()
        e.dt = self.dt
        e.points = int(round(self._coordinates.horizon / self.dt)) + 1
        e.a_max = e.v_switch = e.kappa_max = e.kappa_dot_max = _UNLIMITED
        for f in self._feasibility.values():
            f.apply(e)
        e.check_whole_horizon = any(f.whole for f in self._feasibility.values())
        weights = {t: 0.0 for t in _ff.COST_TERMS}
        for f in self._costs.values():
            weights[f.term] = f.cost_weight * f.scale(self.dt)
            if f.term == "velocity_offset":
                e.desired_velocity = f.desired_speed
                e.velocity_offset_form = f.form
        e.weights = weights
        return e

    def _sample(self):
        m = self._matrix
        r = m[0]
        low = self._low_velocity
        state = _ff.FrenetState(s=r[2], s_dot=r[3], s_ddot=r[4], d=r[7],
                                d_dot=r[8] * r[3] if low else r[8], d_ddot=r[9] if not low else 0.0,
                                d_s=r[8] if low else 0.0, d_ss=r[9] if low else 0.0)
        sampling = _ff.SamplingSettings()
        sampling.dt, sampling.horizon = self.dt, self._coordinates.horizon
        sampling.low_velocity_threshold = _UNLIMITED if low else 0.0
        sampling.low_velocity_min_arc_length = 0.0
        sampling.low_velocity_end_in_arc_length = False
        ends = np.ascontiguousarray(np.stack([m[:, 1], np.zeros(len(m)), m[:, 5], m[:, 6], m[:, 10], m[:, 11], m[:, 12]], 1))
        return _ff.sample_end_states(ends, state, sampling)

    def evaluate_all_current_functions(self, calculateAllCosts: bool = False, threads: int = 1):
        if len(self._matrix) == 0:
            raise _ff.InvalidInput("no trajectories: call generate_trajectories first")
        settings = self._settings()
        self._batch = self._sample()
        _ff.evaluate(self._batch, self._coordinates.coordinate_system.frame, settings, precision=self.precision,
                     isa=self.isa, threads=threads)
        for f in self._costs.values():
            if f.term == "collision_probability":
                _ff.evaluate_obstacles(self._batch, f.predictions_on_grid(settings.points), f.length, f.width,
                                       ids=f.ids, skip_infeasible=not calculateAllCosts, threads=threads)
        b = self._batch
        ok = b.first_violation("frenet_validity") < 0  # per slot: only the added functions' checks count
        for f in self._feasibility.values():
            if f.check:
                ok &= b.first_violation(f.check) < 0
        self._feasible = ok
        self._order = None
        self._evaluation = _Evaluation(b, self._matrix, self._coordinates.coordinate_system, self._costs.values(),
                                       self._feasibility.values(), self.dt, self._low_velocity)

    def evaluate_all_current_functions_concurrent(self, calculateAllCosts: bool = False):
        self.evaluate_all_current_functions(calculateAllCosts, threads=0)

    def sort(self):
        b = self._require()
        real = b.real_slots()
        self._order = real[np.lexsort((real, b.total_cost[real], ~self._feasible[real]))]

    def get_sorted_trajectories(self):
        if self._order is None:
            self.sort()
        order = self._order
        rows = zip(order.tolist(), self._batch.trajectory[order].tolist(), self._feasible[order].tolist(),
                   self._batch.total_cost[order].astype(float).tolist())
        ev = self._evaluation
        return (TrajectorySample._of_batch(ev, s, i, f, c) for s, i, f, c in rows)

    def get_feasible_count(self) -> int:
        b = self._require()
        return int(np.count_nonzero(self._feasible[b.real_slots()]))

    def get_infeasible_count(self) -> int:
        return int(self._require().trajectory_count - self.get_feasible_count())

    def _require(self):
        if self._batch is None:
            raise _ff.InvalidInput("evaluate_all_current_functions first")
        return self._batch


def install():
    """Registers this facade as the module `frenetix` and its submodules in sys.modules, so that a planner written
    for the peer's core imports FastFrenet's without a change (call it before the planner's imports)."""
    import sys
    from .trajectory_functions import cost_functions, feasability_functions
    me = sys.modules[__name__]
    sys.modules["frenetix"] = me
    sys.modules["frenetix.trajectory_functions"] = trajectory_functions
    sys.modules["frenetix.trajectory_functions.cost_functions"] = cost_functions
    sys.modules["frenetix.trajectory_functions.feasability_functions"] = feasability_functions


__all__ = ["install", "CoordinateSystemWrapper", "TrajectoryHandler", "TrajectorySample", "CartesianSample",
           "CurviLinearSample", "PoseWithCovariance", "PredictedObject", "trajectory_functions"]
