"""The closed loop from Python: the project's own scenarios, callbacks that see every cycle, a Python predictor and
weight adapter inside the C++ loop, errors that name their cause, the GIL released while C++ plans."""
import os
import threading
import time

import numpy as np
import pytest

import fastfrenet as ff


def scenario(data_dir, name="ZAM_FastFrenetTest-1_1_T-1.xml"):
    return ff.read_scenario(os.path.join(data_dir, name))


def test_the_test_scenario_reaches_its_goal_with_ks_states(data_dir):
    s = scenario(data_dir)
    assert s.planning_problems == [30]
    r = ff.simulate(s)
    assert r.status == "goal_reached" and r.success and not r.scenario_side
    st = r.states
    np.testing.assert_array_equal(st["time_step"], np.arange(r.final_step + 1))
    init = s.initial_state()
    assert st["x"][0] == init["x"] and st["velocity"][0] == init["velocity"]
    # consecutive states move by about v dt (the KS model's centre)
    step = np.hypot(np.diff(st["x"]), np.diff(st["y"]))
    mean_v = 0.5 * (st["velocity"][1:] + st["velocity"][:-1])
    np.testing.assert_allclose(step, mean_v * s.dt, atol=0.02)
    xml = r.solution_xml(s, 30)
    assert "KS2:SM1:" in xml and 'planningProblem="30"' in xml
    c = r.cycles
    assert len(c["step"]) == r.final_step and np.all(c["total_ms"] > 0)
    # the fallbacks after the sampled levels: one entry per cycle, braking only at the configured shares of 10 m/s^2
    assert len(c["continued_plan"]) == len(c["step"]) and set(c["continued_plan"].tolist()) <= {0, 1}
    assert set(c["emergency_braking"].tolist()) <= {0.0, 3.0, 6.0, 10.0}
    # the funnel's counts: what it turned down is part of what it checked
    assert len(c["checked"]) == len(c["step"])
    assert np.all(c["rejected_collision"] + c["rejected_road"] <= c["checked"])
    # why the others were infeasible: each check's violators are among them, and every one violates some check
    assert np.all(c["feasible"] <= c["trajectories"]) and np.all(c["checked"] <= c["feasible"])
    violations = np.stack([c[f"infeasible_{check}"] for check in ff.CHECKS])
    assert violations.shape == (len(ff.CHECKS), len(c["step"]))
    assert np.all(violations <= c["trajectories"] - c["feasible"])
    assert np.all(violations.sum(axis=0) >= c["trajectories"] - c["feasible"])


def test_on_cycle_sees_every_cycle_and_its_chosen_trajectory(data_dir):
    s = scenario(data_dir)
    seen = []

    def on_cycle(c):
        seen.append(c)
        assert c["chosen_slot"] in set(c["slots"].tolist())
        first = c["order"][0]
        assert c["feasible"][np.searchsorted(c["slots"], first)] == 1
        # the plan starts at the ego's state (the float backend: float32 positions, 4e-6 m apart at 35 m)
        assert abs(c["chosen_x"][0] - c["ego"][0]) < 1e-4 and abs(c["chosen_y"][0] - c["ego"][1]) < 1e-4

    r = ff.simulate(s, on_cycle=on_cycle)
    assert [c["step"] for c in seen] == list(r.cycles["step"])
    assert all(c["outcome"] == o for c, o in zip(seen, r.cycles["outcome"]))
    # the predictions' share is part of the obstacle time, and positive (the checker is built every cycle)
    pred, obst = r.cycles["predictions_ms"], r.cycles["obstacles_ms"]
    assert len(pred) == len(obst) and all(0.0 < p <= o for p, o in zip(pred, obst))


def constant_velocity_predictor(s, calls):
    """A causal Python predictor: every dynamic obstacle seen now, moved on at its current velocity."""
    def predict(step, points, dt):
        calls.append((step, points, dt))
        now = s.obstacles_at(step)
        out = []
        tau = np.arange(points) * dt
        for k in range(len(now["id"])):
            c, h = np.cos(now["orientation"][k]), np.sin(now["orientation"][k])
            sigma = 0.3 + 0.5 * tau
            cov = np.stack([sigma ** 2, np.zeros(points), (0.5 * sigma) ** 2], axis=1)
            out.append({"id": int(now["id"][k]), "length": float(now["length"][k]), "width": float(now["width"][k]),
                        "x": now["x"][k] + c * now["velocity"][k] * tau, "y": now["y"][k] + h * now["velocity"][k] * tau,
                        "orientation": np.full(points, now["orientation"][k]), "cov": cov})
        return out
    return predict


def test_a_python_predictor_plans_the_overtaking_scenario(data_dir):
    s = scenario(data_dir, "ZAM_Overtaking-1_1_T-1.xml")
    calls = []
    r = ff.simulate(s, predictor=constant_velocity_predictor(s, calls))
    assert r.status == "goal_reached", r.message
    assert len(calls) == len(r.cycles["step"])
    assert all(p == 31 and abs(dt - s.dt) < 1e-12 for _, p, dt in calls)
    assert [c[0] for c in calls] == list(r.cycles["step"])


@pytest.mark.parametrize("bad, message", [
    (lambda p: {"x": np.zeros(p - 1)}, "rows"),
    (lambda p: {"speed": 3.0}, "unknown key 'speed'"),
    (lambda p: {"x": np.full(p, np.nan)}, "finite"),
    (lambda p: {"cov": np.tile([-1.0, 0.0, 1.0], (p, 1))}, "positive semi-definite"),
])
def test_a_bad_prediction_ends_the_run_with_error_naming_it(data_dir, bad, message):
    s = scenario(data_dir)

    def predict(step, points, dt):
        o = {"id": 7, "length": 4.0, "width": 2.0, "x": np.zeros(points) + 500, "y": np.zeros(points),
             "orientation": np.zeros(points), "cov": np.tile([1.0, 0.0, 1.0], (points, 1))}
        o.update(bad(points))
        return [o]

    r = ff.simulate(s, predictor=predict)
    assert r.status == "error" and message in r.message, r.message


def test_an_exception_in_a_callback_reaches_the_caller(data_dir):
    s = scenario(data_dir)

    def predict(step, points, dt):
        raise RuntimeError("model not loaded")

    with pytest.raises(RuntimeError, match="model not loaded"):
        ff.simulate(s, predictor=predict)


def test_a_python_weight_adapter_sets_each_cycles_weights(data_dir):
    s = scenario(data_dir)
    features_seen = []

    def adapter(features, weights):
        features_seen.append(features)
        assert weights["distance_to_reference"] == 5.0  # the configured weights on entry
        return {"distance_to_reference": 20.0}

    r = ff.simulate(s, weight_adapter=adapter)
    assert r.status == "goal_reached"
    assert len(features_seen) == len(r.cycles["step"])
    assert set(features_seen[0]) >= {"ego_speed", "target_speed", "leader_gap", "last_optimal"}
    r = ff.simulate(s, weight_adapter=lambda f, w: {"jerk": -1.0})
    assert r.status == "error" and "weights must be finite and >= 0" in r.message
    r = ff.simulate(s, weight_adapter=lambda f, w: {"comfort": 1.0})
    assert r.status == "error" and "unknown cost term 'comfort'" in r.message


def test_configs_from_dicts_files_and_text(data_dir):
    root = os.path.dirname(data_dir)
    assert ff.load_config({"sampling": {"level": 1}}).level == 1
    assert ff.load_config("sampling: {level: 3}").level == 3
    shipped = ff.load_config(os.path.join(root, "config", "planner.yaml"))
    assert shipped.weights == ff.load_config().weights and shipped.tracking == "single_track"
    s = scenario(data_dir)
    assert ff.simulate(s, config={"sampling": {"level": 1}}).status == "goal_reached"
    with pytest.raises(ff.InvalidInput, match="emergency_deceleration"):
        ff.load_config({"funnel": {"emergency_deceleration": -1.0}})
    with pytest.raises(ff.InvalidInput, match="no planning problem 99"):
        ff.simulate(s, problem=99)


def test_evaluate_scenarios_matches_one_by_one_runs(data_dir, tmp_path):
    files = sorted(os.path.join(data_dir, f) for f in os.listdir(data_dir) if f.endswith(".xml"))
    broken = tmp_path / "broken.xml"
    broken.write_text("<commonRoad")
    summary = ff.evaluate_scenarios(files + [str(broken)], jobs=2)
    assert [u["file"] for u in summary["unreadable"]] == ["broken.xml"]
    one_by_one = [ff.simulate(ff.read_scenario(f)) for f in files]
    assert [r["status"] for r in summary["results"]] == [r.status for r in one_by_one]
    assert [r["final_step"] for r in summary["results"]] == [r.final_step for r in one_by_one]
    assert summary["by_status"] == {"goal_reached": 3} and summary["success_rate_reachable"] == 1.0


def test_the_gil_is_released_while_cpp_plans(data_dir):
    s = scenario(data_dir, "ZAM_Overtaking-1_1_T-1.xml")
    # level 4 (12,716 trajectories a cycle), runs one after the other for at least 0.5 s: long enough to tell on
    # any machine (one run took 0.5 s on one machine and 0.19 s on a faster one)
    config = ff.load_config({"sampling": {"level": 4}})
    done = []

    def plan_for_half_a_second():
        begin = time.perf_counter()
        while not done or time.perf_counter() - begin < 0.5:
            done.append(ff.simulate(s, config=config))

    t = threading.Thread(target=plan_for_half_a_second)
    start = time.perf_counter()
    t.start()
    ticks, gap, last = 0, 0.0, time.perf_counter()
    while t.is_alive():
        now = time.perf_counter()
        gap, last, ticks = max(gap, now - last), now, ticks + 1
    t.join()
    run = time.perf_counter() - start
    assert done and all(r.status == "goal_reached" for r in done)
    assert run >= 0.5
    # with the GIL held for the run, this loop would stall for all of it
    assert ticks > 1000 and gap < 0.25 * run, (ticks, gap, run)
