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


def test_the_initial_state_matches_the_peer_core():
    # The peer's ComputeInitialState on initial-state samples (Frenetix-Motion-Planner's first cycle): poses on and
    # beside the reference workload's road, heading offsets, speeds, accelerations and steering angles, in both
    # modes. The peer's reference heading is its polyline's segment direction, FastFrenet's the smooth path's; they
    # differ by about kappa ds / 2 = 0.002 rad here, hence the heading and d_dot tolerances.
    frenetix = pytest.importorskip("frenetix")
    points, _ = road()
    first = lambda q: float(np.asarray(q).ravel()[0])  # the peer's fields are numpy scalars or length-1 arrays
    cores = {c: c.CoordinateSystemWrapper(points) for c in (frenetix, fx)}
    compared = 0
    for i, dx, dh, v, a, steer, low in itertools.product([40, 60, 90], [-1.0, 0.0, 0.5], [-0.2, 0.0, 0.1],
                                                          [1.0, 8.0, 15.0], [-0.5, 1.0], [-0.1, 0.05], [False, True]):
        x, y = points[i]
        th = float(np.arctan2(*(points[i + 1] - points[i])[::-1]))
        out = {}
        for core, cs in cores.items():
            t = core.TrajectorySample(x0=x - dx * np.sin(th), y0=y + dx * np.cos(th), orientation0=th + dh,
                                      acceleration0=a, velocity0=v)
            core.trajectory_functions.ComputeInitialState(coordinateSystem=cs, wheelBase=2.578, steeringAngle=steer,
                                                          lowVelocityMode=low).evaluate_trajectory(t)
            c = t.curvilinear
            out[core] = {k: first(getattr(c, k)) for k in ("s", "s_dot", "s_ddot", "d", "d_dot", "d_ddot", "theta")}
        p, f = out[frenetix], out[fx]
        where = f"point {i}, offset {dx}, heading {dh}, v {v}, a {a}, steering {steer}, low {low}: {p} vs {f}"
        assert abs(f["s"] - p["s"]) < 0.002 and abs(f["d"] - p["d"]) < 0.002, where
        assert abs(f["theta"] - p["theta"]) < 0.005, where
        assert abs(f["s_dot"] - p["s_dot"]) <= 0.005 * abs(p["s_dot"]) + 1e-6, where
        rate = 0.005 if low else 0.005 * v  # d' = tan(theta), d_dot = v sin(theta): the heading difference times that
        assert abs(f["d_dot"] - p["d_dot"]) <= rate + 1e-3, where
        # the heading difference also turns that share of the lateral acceleration into the longitudinal one
        lateral = abs(p["d_ddot"]) * (p["s_dot"] ** 2 if low else 1.0)
        assert abs(f["s_ddot"] - p["s_ddot"]) <= 0.03 * abs(p["s_ddot"]) + 0.005 * lateral + 0.02, where
        assert abs(f["d_ddot"] - p["d_ddot"]) <= 0.02 * abs(p["d_ddot"]) + (0.001 if low else 0.01), where
        compared += 1
    assert compared == 3 * 3 * 3 * 3 * 2 * 2 * 2


def test_an_initial_state_sample_is_checked():
    with pytest.raises(ff.InvalidInput, match="must be finite"):
        fx.TrajectorySample(x0=0.0, y0=float("nan"), orientation0=0.0, acceleration0=0.0, velocity0=1.0)
    t = fx.TrajectorySample(x0=1.0, y0=2.0, orientation0=0.1, acceleration0=0.5, velocity0=3.0)
    assert not t.curvilinear.is_initialized and (t.cartesian.x, t.cartesian.v, t.cartesian.a) == (1.0, 3.0, 0.5)
    cs = fx.CoordinateSystemWrapper(road()[0])
    with pytest.raises(ff.InvalidInput, match="wheelBase"):
        fx.trajectory_functions.ComputeInitialState(coordinateSystem=cs, wheelBase=0.0, steeringAngle=0.0,
                                                    lowVelocityMode=False)


def predicted_object(core, object_id, xy, heading, cov):
    """A PredictedObject (the 0.1.3 two-argument form) with one pose per step from the next one on."""
    path = []
    for (x, y), c in zip(xy, cov):
        q = np.array([0.0, 0.0, np.sin(heading / 2), np.cos(heading / 2)])
        c6 = np.zeros((6, 6))
        c6[:2, :2] = c
        path.append(core.PoseWithCovariance(np.array([x, y, 0.0]), q, c6))
    return core.PredictedObject(object_id, path)


def rectangle_probability(mean, cov, centre, heading, length, width):
    """P(X in the rectangle) for X ~ N(mean, cov): in the rectangle's frame Y = R^T (X - centre) is Gaussian; the
    box's probability by inclusion-exclusion of scipy's bivariate normal CDF (an independent computation)."""
    from scipy.stats import multivariate_normal
    c, s = np.cos(heading), np.sin(heading)
    r = np.array([[c, -s], [s, c]])
    m = r.T @ (np.asarray(mean) - np.asarray(centre))
    cov_box = r.T @ np.asarray(cov) @ r
    hl, hw = length / 2, width / 2

    def cdf(x, y):
        return multivariate_normal.cdf([x, y], mean=m, cov=cov_box, abseps=1e-12, releps=1e-10)
    return cdf(hl, hw) - cdf(-hl, hw) - cdf(hl, -hw) + cdf(-hl, -hw)


def test_collision_probability_is_the_gaussian_mass_in_the_ego_box_summed_over_steps():
    # Frenetix-Motion-Planner's prediction cost (weight 200 by default): CalculateCollisionProbabilityFast(name, w,
    # {id: PredictedObject(id, poses)}, 2.5 L, 2 W). Two obstacles, one ahead in the ego's lane and one beside it,
    # with growing covariance; the facade's value per trajectory against the sum over steps 1..N of the
    # rectangle probability by scipy at the facade's own trajectory points (the last step counts half: trapezoid).
    pytest.importorskip("scipy")
    points, state = road()
    m = matrix(state)
    cs = fx.CoordinateSystemWrapper(points)
    s_ref = np.array(cs.ref_pos)
    steps = 30
    objects, truth_inputs = {}, []
    for oid, (s0, d0, v) in {7: (state.s + 12.0, 0.0, 6.0), 9: (state.s + 5.0, 3.0, 9.0)}.items():
        s = s0 + v * 0.1 * np.arange(1, steps + 1)
        th = np.interp(s, s_ref, np.array(cs.ref_theta))
        st = [cs.frame.to_cartesian(ff.FrenetState(s=float(si), s_dot=v, s_ddot=0.0, d=d0, d_dot=0.0, d_ddot=0.0))
              for si in s]
        xy = [(c.x, c.y) for c in st]
        cov = [np.diag([0.2 + 0.05 * i, 0.1 + 0.02 * i]) + 0.01 for i in range(steps)]
        objects[oid] = predicted_object(fx, oid, xy, float(th[0]), cov)
        truth_inputs.append((xy, cov))
    length, width = 2.5 * 4.508, 2 * 1.61
    tf = fx.trajectory_functions
    h = fx.TrajectoryHandler(0.1)
    h.generate_trajectories(m, False)
    theta0 = float(np.interp(m[0, 2], s_ref, np.array(cs.ref_theta)))
    h.add_function(tf.FillCoordinates(False, theta0, cs, 3.0))
    h.add_cost_function(tf.cost_functions.CalculateCollisionProbabilityFast("prediction", 200.0, objects, length, width))
    h.evaluate_all_current_functions(True)
    samples = list(h.get_sorted_trajectories())
    checked = 0
    for t in samples[::7]:
        c = t.cartesian
        truth = 0.0
        for xy, cov in truth_inputs:
            for i in range(1, steps + 1):
                p = rectangle_probability(xy[i - 1], cov[i - 1], (c.x[i], c.y[i]), c.theta[i], length, width)
                truth += p * (0.5 if i == steps else 1.0)
        raw, weighted = t.costMap["prediction"]
        # the kernel's documented error per evaluation (obstacle_terms.hpp): below 3e-5, plus the 6.8e-6 outside
        # its +-4.5 sigma window; 60 obstacle-steps here (seen: at most 2e-4)
        assert raw == pytest.approx(truth, rel=1e-4, abs=60 * 3.7e-5), t.uniqueId
        assert weighted == pytest.approx(200.0 * raw)
        checked += truth > 0.1
    assert checked >= 3  # the sample includes trajectories that come near the obstacles
    costs = [t.cost for t in samples if t.feasible]
    assert costs == sorted(costs)  # the probability is part of the total the handler sorts by


def test_collision_probability_inputs_are_checked():
    cf = fx.trajectory_functions.cost_functions
    with pytest.raises(NotImplementedError, match="0.4.0"):
        cf.CalculateCollisionProbabilityFast("prediction", 1.0, {}, 4.5, 1.6, 1.4, 0.5)
    with pytest.raises(ff.InvalidInput, match="length and width"):
        cf.CalculateCollisionProbabilityFast("prediction", 1.0, {}, 0.0, 1.6)
    with pytest.raises(ff.InvalidInput, match="PoseWithCovariance needs"):
        fx.PoseWithCovariance(np.zeros(2), np.zeros(4), np.eye(6))
    with pytest.raises(TypeError, match="predictedPath"):
        fx.PredictedObject(3, [None])
    # a covariance that is not positive definite names the obstacle and the step
    points, state = road()
    cs = fx.CoordinateSystemWrapper(points)
    bad = predicted_object(fx, 42, [(0.0, 0.0)] * 3, 0.0, [np.eye(2), np.zeros((2, 2)), np.eye(2)])
    h = fx.TrajectoryHandler(0.1)
    h.generate_trajectories(matrix(state)[:4], False)
    h.add_function(fx.trajectory_functions.FillCoordinates(False, 0.0, cs, 3.0))
    h.add_cost_function(cf.CalculateCollisionProbabilityFast("prediction", 1.0, {42: bad}, 4.5, 1.6))
    with pytest.raises(ff.InvalidInput, match="42"):
        h.evaluate_all_current_functions(True)


def test_low_velocity_mode_reports_arc_length_derivatives_as_the_peer():
    # In low-velocity mode the peer's curvilinear d_dot / d_ddot are d' and d'' (Frenetix-Motion-Planner passes them
    # back as the next cycle's dd0 / ddd0, which generate_trajectories reads as d' and d'' in that mode): the start
    # values are the matrix's, and along the trajectory they are the derivatives of d over s (finite differences).
    x = np.linspace(0, 100, 1001)
    cs = fx.CoordinateSystemWrapper(np.stack([x, np.zeros_like(x)], 1))
    h = fx.TrajectoryHandler(0.1)
    m = np.array([[0.0, 2.0, 10.0, 1.5, 0.0, v1, 0.0, 0.5, 0.1, 0.05, 0.0, 0.0, 0.0] for v1 in (1.0, 1.5, 2.0)])
    h.generate_trajectories(m, True)
    h.add_function(fx.trajectory_functions.FillCoordinates(True, 0.0, cs, 3.0))
    h.evaluate_all_current_functions(True)
    for t in h.get_sorted_trajectories():
        c = t.curvilinear
        s, d, d_s, d_ss = (np.asarray(v) for v in (c.s, c.d, c.d_dot, c.d_ddot))
        assert d_s[0] == pytest.approx(0.1, abs=1e-9) and d_ss[0] == pytest.approx(0.05, abs=1e-9)
        before = np.arange(len(s)) * 0.1 < 2.0 - 1e-9
        mid = (s[2:] - s[:-2]) > 1e-3
        fd = (d[2:] - d[:-2]) / np.where(mid, s[2:] - s[:-2], 1.0)
        np.testing.assert_allclose(d_s[1:-1][mid & before[1:-1]], fd[mid & before[1:-1]], atol=1e-2)  # central differences: d''' h^2 / 6 ~ 8e-3 here
        fd2 = (d_s[2:] - d_s[:-2]) / np.where(mid, s[2:] - s[:-2], 1.0)
        np.testing.assert_allclose(d_ss[1:-1][mid & before[1:-1]], fd2[mid & before[1:-1]], atol=3e-2)  # a time derivative instead would be off by s_dot^2 = 2.25x
    peer = pytest.importorskip("frenetix")
    hp = peer.TrajectoryHandler(dt=0.1)
    hp.generate_trajectories(m, True)
    hp.add_function(peer.trajectory_functions.FillCoordinates(True, 0.0, peer.CoordinateSystemWrapper(
        np.stack([x, np.zeros_like(x)], 1)), 3))
    hp.evaluate_all_current_functions(True)
    ours = {tuple(t.sampling_parameters): np.asarray(t.curvilinear.d_dot) for t in h.get_sorted_trajectories()}
    for t in hp.get_sorted_trajectories():
        np.testing.assert_allclose(ours[tuple(t.sampling_parameters)][:20], np.asarray(t.curvilinear.d_dot)[:20],
                                   atol=2e-3)


def test_velocity_offset_has_the_peer_form_in_its_three_argument_form():
    # frenetix 0.1.3's CalculateVelocityOffsetCost(name, weight, v_des), whose weights Frenetix-Motion-Planner's
    # defaults are tuned to: the L2 norm of v - v_des over the last points // 2 points plus (v(T) - v_des)^2, from
    # the facade's own velocities; the 0.4.0 arguments give FastFrenet's integral form.
    points, state = road()
    m = matrix(state)
    cf = fx.trajectory_functions.cost_functions
    for function, expected in [(cf.CalculateVelocityOffsetCost("velocity_offset", 1.0, 9.0), "tail"),
                               (cf.CalculateVelocityOffsetCost("velocity_offset", 1.0, 9.0, 0.1, 1.1, False, 1), "integral")]:
        cs = fx.CoordinateSystemWrapper(points)
        h = fx.TrajectoryHandler(0.1)
        h.generate_trajectories(m, False)
        h.add_function(fx.trajectory_functions.FillCoordinates(False, 0.0, cs, 3.0))
        h.add_cost_function(function)
        h.evaluate_all_current_functions(True)
        for t in list(h.get_sorted_trajectories())[::9]:
            v = np.asarray(t.cartesian.v)
            n = len(v)
            if expected == "tail":
                want = np.sqrt(np.sum((v[n - n // 2:] - 9.0) ** 2)) + (v[-1] - 9.0) ** 2
            else:
                e = np.abs(v - 9.0)
                want = 0.1 * (e.sum() - 0.5 * (e[0] + e[-1])) + (v[-1] - 9.0) ** 2
            assert t.costMap["velocity_offset"][0] == pytest.approx(want, rel=2e-5, abs=1e-5), (expected, t.uniqueId)
    with pytest.raises(TypeError, match="unexpected"):
        cf.CalculateVelocityOffsetCost("velocity_offset", 1.0, 9.0, speed=3)
