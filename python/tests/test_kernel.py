"""The kernel API: zero-copy result views, the same numbers on every backend, states against the frame's own
transform and finite differences, the ordering against numpy's sort."""
import gc

import numpy as np
import pytest

import fastfrenet as ff


def evaluated(workload, level=2, precision="float", isa="best"):
    frame = ff.CurvilinearFrame(workload["path"])
    batch = ff.sample(level, workload["state"], workload["sampling"])
    ff.evaluate(batch, frame, workload["settings"], precision=precision, isa=isa)
    return batch, frame


def test_level_two_has_the_papers_800_trajectories(workload):
    batch, _ = evaluated(workload)
    assert batch.trajectory_count == 800
    real = batch.real_slots()
    assert len(real) == 800
    assert sorted(batch.trajectory[real].tolist()) == list(range(800))
    padding = np.setdiff1d(np.arange(batch.slot_count), real)
    assert np.all(batch.trajectory[padding] == 0xFFFFFFFF)


def test_result_columns_are_read_only_views_of_the_batch(workload):
    batch, _ = evaluated(workload)
    for name, column in [("total_cost", batch.total_cost), ("feasible", batch.feasible),
                         ("trajectory", batch.trajectory), ("velocity_offset", batch.cost("velocity_offset"))]:
        assert column.__array_interface__["data"][0] == batch._column_address(name), name
        assert not column.flags.writeable
        with pytest.raises(ValueError):
            column[0] = 1
    # the view shows the next evaluation (same memory), and keeps the batch alive after the last reference goes
    cost = batch.total_cost
    before = cost.copy()
    settings = ff.reference_workload()["settings"]
    settings.weights = {"velocity_offset": 0.0}
    ff.evaluate(batch, ff.CurvilinearFrame(ff.reference_workload()["path"]), settings)
    assert not np.array_equal(before, cost)
    after = cost.copy()
    del batch
    gc.collect()
    # the view still owns its batch: a batch sampled now gets other storage (recycling waits for the last view)
    other, _ = evaluated(workload)
    assert other._column_address("total_cost") != cost.__array_interface__["data"][0]
    np.testing.assert_array_equal(cost, after)


def test_every_backend_gives_the_scalar_references_verdicts_and_costs(workload):
    ref, _ = evaluated(workload, precision="double", isa="scalar")
    real = ref.real_slots()
    for precision in ("float", "double"):
        for isa in ("scalar", "avx2", "avx512"):
            if not ff.isa_supported(isa) or (isa == "scalar" and precision == "float"):
                continue
            b, _ = evaluated(workload, precision=precision, isa=isa)
            agree = np.mean(b.feasible[real] == ref.feasible[real])
            assert agree >= (1.0 if precision == "double" else 0.99), (precision, isa, agree)
            ok = (b.feasible[real] == 1) & (ref.feasible[real] == 1)
            rel = np.abs(b.total_cost[real][ok] - ref.total_cost[real][ok]) / np.maximum(1.0, ref.total_cost[real][ok])
            assert rel.max() < (1e-9 if precision == "double" else 1e-4), (precision, isa, rel.max())


def test_total_cost_is_the_weighted_sum_of_the_kernel_terms(workload):
    batch, _ = evaluated(workload, precision="double", isa="scalar")
    real = batch.real_slots()
    weights = workload["settings"].weights
    total = np.zeros(len(real))
    for term in ff.COST_TERMS[:6]:
        total += weights[term] * batch.cost(term)[real].astype(float)
    np.testing.assert_allclose(total, batch.total_cost[real], rtol=1e-6)
    with pytest.raises(ff.InvalidInput, match="obstacle term"):
        batch.cost("collision_probability")


def test_order_is_feasible_first_then_by_cost_ties_by_slot(workload):
    batch, _ = evaluated(workload)
    real = batch.real_slots()
    expected = real[np.lexsort((real, batch.total_cost[real], 1 - batch.feasible[real]))]
    np.testing.assert_array_equal(batch.order(), expected)
    np.testing.assert_array_equal(batch.order(threads=2), expected)


def test_states_agree_with_the_frame_and_their_own_derivatives(workload):
    batch, frame = evaluated(workload, precision="double", isa="scalar")
    slots = batch.order()[:5]
    st = batch.states(slots)
    state = workload["state"]
    dt = workload["settings"].dt
    assert st["x"].shape == (5, workload["settings"].points)
    np.testing.assert_allclose(st["s"][:, 0], state.s, atol=1e-9)
    np.testing.assert_allclose(st["d"][:, 0], state.d, atol=1e-9)
    for k in range(5):
        for i in (0, 10, 30):
            c = frame.to_cartesian(ff.FrenetState(s=st["s"][k, i], d=st["d"][k, i]))
            assert abs(c.x - st["x"][k, i]) < 1e-6 and abs(c.y - st["y"][k, i]) < 1e-6
        # speed from central differences of the positions
        vx = (st["x"][k, 2:] - st["x"][k, :-2]) / (2 * dt)
        vy = (st["y"][k, 2:] - st["y"][k, :-2]) / (2 * dt)
        np.testing.assert_allclose(np.hypot(vx, vy), st["velocity"][k, 1:-1], rtol=2e-3, atol=2e-3)
    only = batch.states(slots[:1], ["x", "y"])
    assert set(only) == {"x", "y"}


def test_end_states_are_reached(workload):
    state = workload["state"]
    rows = np.array([[2.0, 0.0, 12.0, 0.0, 1.5, 0.0, 0.0],
                     [3.0, 0.0, 8.0, 0.0, -1.0, 0.0, 0.0]])
    batch = ff.sample_end_states(rows, state, workload["sampling"])
    assert batch.trajectory_count == 2
    frame = ff.CurvilinearFrame(workload["path"])
    ff.evaluate(batch, frame, workload["settings"], precision="double", isa="scalar")
    slots = np.array([np.flatnonzero(batch.trajectory == k)[0] for k in range(2)], dtype=np.int64)
    st = batch.states(slots)
    dt = workload["settings"].dt
    for k, (t1, _, v1, _, d1, _, _) in enumerate(rows):
        i = int(round(t1 / dt))
        assert abs(st["s_dot"][k, i] - v1) < 1e-9
        assert abs(st["d"][k, i] - d1) < 1e-9


def test_frame_projects_its_own_points(workload):
    frame = ff.CurvilinearFrame(workload["path"])
    pts = np.array([[frame.to_cartesian(ff.FrenetState(s=s, d=d)).x, frame.to_cartesian(ff.FrenetState(s=s, d=d)).y]
                    for s, d in [(10.0, 0.5), (50.0, -1.0), (120.0, 2.0)]])
    p = frame.project(pts)
    np.testing.assert_allclose(p["s"], [10.0, 50.0, 120.0], atol=1e-6)
    np.testing.assert_allclose(p["d"], [0.5, -1.0, 2.0], atol=1e-6)
    assert p["in_range"].all()
    path = ff.ReferencePath.from_polyline(np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]]))
    assert abs(path.length - 20.0) < 1e-9
    assert path.x.__array_interface__["data"][0] == path.x.__array_interface__["data"][0]
    np.testing.assert_allclose(path.kappa, 0.0, atol=1e-12)


def obstacle_predictions(workload, points):
    """Two obstacles on the reference path: one ahead in the lane (all steps), one beside it from step 10 on."""
    frame = ff.CurvilinearFrame(workload["path"])
    s0 = workload["state"].s
    pred = np.full((2, points, 5), np.nan)
    for i in range(points):
        a = frame.to_cartesian(ff.FrenetState(s=s0 + 15.0 + 0.8 * i, s_dot=8.0, s_ddot=0.0, d=0.0, d_dot=0.0, d_ddot=0.0))
        pred[0, i] = (a.x, a.y, 0.3 + 0.02 * i, 0.05, 0.2 + 0.01 * i)
        if i >= 10:
            b = frame.to_cartesian(ff.FrenetState(s=s0 + 5.0 + 1.2 * i, s_dot=12.0, s_ddot=0.0, d=3.0, d_dot=0.0, d_ddot=0.0))
            pred[1, i] = (b.x, b.y, 0.5, 0.0, 0.5)
    return pred


def test_obstacle_stage_adds_its_weighted_terms_on_every_backend(workload):
    settings = workload["settings"]
    weights = settings.weights
    weights.update(collision_probability=2.0, distance_to_obstacles=0.5)
    settings.weights = weights
    ref = None
    for precision, isa in [("double", "scalar"), ("double", "best"), ("float", "best")]:
        frame = ff.CurvilinearFrame(workload["path"])
        batch = ff.sample(2, workload["state"], workload["sampling"])
        ff.evaluate(batch, frame, settings, precision=precision, isa=isa)
        before = batch.total_cost.copy()
        ff.evaluate_obstacles(batch, obstacle_predictions(workload, settings.points), 4.5, 1.8, ids=[5, 6],
                              skip_infeasible=False)
        real = batch.real_slots()
        prob, dist = batch.cost("collision_probability")[real], batch.cost("distance_to_obstacles")[real]
        assert prob.max() > 0.05 and dist.min() > 0.0 and np.all(prob >= 0)
        np.testing.assert_allclose(batch.total_cost[real], before[real] + 2.0 * prob + 0.5 * dist, rtol=1e-5, atol=1e-6)
        if ref is None:
            ref = prob.astype(float)
        else:
            np.testing.assert_allclose(prob, ref, rtol=1e-3, atol=1e-4)
        with pytest.raises(ff.InvalidInput, match="already ran"):
            ff.evaluate_obstacles(batch, obstacle_predictions(workload, settings.points), 4.5, 1.8)


@pytest.mark.parametrize("change, message", [
    (lambda p: p[:, :, :4].copy(), r"\(obstacles, steps, 5\)"),
    (lambda p: p.astype(np.float32), "float64"),
    (lambda p: p[:, :-1].copy(), "steps, the time grid has"),
    (lambda p: np.asfortranarray(p), "C-contiguous"),
    (lambda p: p.__setitem__((0, 3, 2), np.nan) or p, "obstacle 5 at step 3 mix"),
    (lambda p: p.__setitem__((1, 12, 2), -1.0) or p, "6"),
])
def test_bad_obstacle_predictions(workload, change, message):
    settings = workload["settings"]
    frame = ff.CurvilinearFrame(workload["path"])
    batch = ff.sample(0, workload["state"], workload["sampling"])
    with pytest.raises(ff.InvalidInput, match="evaluated batch"):
        ff.evaluate_obstacles(batch, obstacle_predictions(workload, settings.points), 4.5, 1.8)
    ff.evaluate(batch, frame, settings)
    with pytest.raises(ff.InvalidInput, match=message):
        ff.evaluate_obstacles(batch, change(obstacle_predictions(workload, settings.points)), 4.5, 1.8, ids=[5, 6])
    with pytest.raises(ff.InvalidInput, match="ids has 1"):
        ff.evaluate_obstacles(batch, obstacle_predictions(workload, settings.points), 4.5, 1.8, ids=[5])
    with pytest.raises(ff.InvalidInput, match="half length"):
        ff.evaluate_obstacles(batch, obstacle_predictions(workload, settings.points), 0.0, 1.8)
