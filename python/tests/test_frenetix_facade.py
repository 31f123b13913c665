"""fastfrenet.frenetix: the peer's API on FastFrenet's kernel. Judged against the peer's own core (frenetix 0.4.0,
in the project's venv) on the same matrix, with the tolerances of tests/peer/frenetix_crosscheck.py, and on its own
contract (counts, order, cost maps, errors)."""
import itertools

import numpy as np
import pytest

import fastfrenet as ff
import fastfrenet.frenetix as fx

# tests/peer/frenetix_crosscheck.py: the peer's heading offset atan(d_s), halved second derivatives and 0.1 mm
# tables differ from FastFrenet's by these at level 2.
TOLERANCES = {"x": 0.002, "y": 0.002, "heading": 0.015, "velocity": 0.025}


def road():
    w = ff.reference_workload()
    return np.stack([w["path"].x, w["path"].y], axis=1), w["state"]


def matrix(state):
    rows = [[0.0, t1, state.s, state.s_dot, 0.0, v1, 0.0, state.d, 0.0, 0.0, d1, 0.0, 0.0]
            for t1, v1, d1 in itertools.product([1.1, 2.0, 2.5, 3.0], [4.0, 8.0, 10.0, 12.0, 15.0],
                                                [-3.0, -1.5, 0.0, 1.5, 3.0])]
    return np.array(rows)


def run(core, points, m, dt=0.1, horizon=3.0):
    tf = core.trajectory_functions
    cs = core.CoordinateSystemWrapper(points)
    h = core.TrajectoryHandler(dt)
    h.generate_trajectories(m, False)
    theta0 = float(np.interp(m[0, 2], np.array(cs.ref_pos), np.array(cs.ref_theta)))
    h.add_function(tf.FillCoordinates(False, theta0, cs, horizon))
    h.add_feasability_function(tf.feasability_functions.CheckAccelerationConstraint(7.319, 11.5, False))
    h.add_feasability_function(tf.feasability_functions.CheckCurvatureConstraint(1.066, 2.578, False))
    h.add_cost_function(tf.cost_functions.CalculateJerkCost("jerk", 0.5))
    h.add_cost_function(tf.cost_functions.CalculateDistanceToReferencePathCost("distance_to_reference", 5.0))
    h.evaluate_all_current_functions(True)
    h.sort()
    return h


def test_the_states_match_the_peer_core_within_the_crosschecks_tolerances():
    frenetix = pytest.importorskip("frenetix")
    points, state = road()
    m = matrix(state)
    ours = {t.uniqueId: t for t in run(fx, points, m).get_sorted_trajectories()}
    peer = {tuple(np.round(t.sampling_parameters, 9)): t for t in run(frenetix, points, m).get_sorted_trajectories()}
    assert len(ours) == len(peer) == len(m)
    n = 31
    worst = dict.fromkeys(TOLERANCES, 0.0)
    for k, row in enumerate(m):
        a, b = ours[k], peer[tuple(np.round(row, 9))]
        np.testing.assert_array_equal(a.sampling_parameters, row)
        before = np.arange(n) * 0.1 < row[1] - 0.05  # where both evaluate the same polynomials (module doc)
        ca, cb = a.cartesian, b.cartesian
        moving = before & (np.asarray(ca.v) > 0.5)
        worst["x"] = max(worst["x"], np.max(np.abs(np.asarray(ca.x)[before] - np.asarray(cb.x)[before])))
        worst["y"] = max(worst["y"], np.max(np.abs(np.asarray(ca.y)[before] - np.asarray(cb.y)[before])))
        dh = np.angle(np.exp(1j * (np.asarray(ca.theta) - np.asarray(cb.theta))))
        worst["heading"] = max(worst["heading"], np.max(np.abs(dh[moving]), initial=0.0))
        rel = np.abs(np.asarray(ca.v)[before] - np.asarray(cb.v)[before]) / np.maximum(np.abs(np.asarray(ca.v)[before]), 1.0)
        worst["velocity"] = max(worst["velocity"], np.max(rel))
    for key, tol in TOLERANCES.items():
        assert worst[key] <= tol, (key, worst[key])


def test_order_counts_and_cost_maps_follow_the_kernel():
    points, state = road()
    m = matrix(state)
    h = run(fx, points, m)
    samples = list(h.get_sorted_trajectories())
    assert len(samples) == len(m) == h.get_feasible_count() + h.get_infeasible_count()
    feasible = [t.feasible for t in samples]
    assert feasible == sorted(feasible, reverse=True)  # feasible first
    costs = [t.cost for t in samples if t.feasible]
    assert costs == sorted(costs)
    for t in samples[:5]:
        cm = t.costMap
        assert set(cm) == {"jerk", "distance_to_reference"}
        assert abs(sum(w for _, w in cm.values()) - t.cost) <= 1e-6 * max(1.0, t.cost)
        assert cm["jerk"][1] == pytest.approx(0.5 * cm["jerk"][0])
        assert set(t.feasabilityMap) == {"Acceleration Constraint", "Curvature Constraint"}
        assert len(t.cartesian.x) == 31 and abs(t.curvilinear.s[0] - state.s) < 1e-9


def test_what_is_not_supported_says_so():
    cf = fx.trajectory_functions.cost_functions
    with pytest.raises(NotImplementedError, match="CalculateYawCost"):
        cf.CalculateYawCost("yaw", 1.0)
    h = fx.TrajectoryHandler(0.1)
    with pytest.raises(ff.InvalidInput, match="13 columns"):
        h.generate_trajectories(np.zeros((3, 12)), False)
    with pytest.raises(ff.InvalidInput, match="no rows"):
        h.generate_trajectories(np.zeros((0, 13)), False)
    points, state = road()
    m = matrix(state)
    m[3, 3] += 1.0
    with pytest.raises(ff.InvalidInput, match="same state"):
        h.generate_trajectories(m, False)
    with pytest.raises(ff.InvalidInput, match="generate_trajectories first"):
        h.evaluate_all_current_functions()
    with pytest.raises(NotImplementedError):
        h.generate_stopping_trajectories()


def test_install_puts_the_facade_in_place_of_frenetix(monkeypatch):
    import sys
    for name in [n for n in sys.modules if n == "frenetix" or n.startswith("frenetix.")]:
        monkeypatch.delitem(sys.modules, name)
    fx.install()
    import frenetix
    import frenetix.trajectory_functions.feasability_functions as feas
    assert frenetix is fx and feas.CheckAccelerationConstraint is fx.trajectory_functions.feasability_functions.CheckAccelerationConstraint
