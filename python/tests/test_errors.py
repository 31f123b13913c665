"""Every bad input named on the Python side: InvalidInput (a ValueError) with the C++ message."""
import numpy as np
import pytest

import fastfrenet as ff


def test_invalid_input_is_a_value_error():
    assert issubclass(ff.InvalidInput, ValueError)


@pytest.mark.parametrize("points, message", [
    (np.zeros((4, 3)), "2 columns"),
    (np.zeros(4), "dimensions"),
    (np.zeros((4, 2), dtype=np.float32), "float64"),
    (np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 0.0]]), "finite"),
    (np.array([[0.0, 0.0], [1.0, np.inf]]), "finite"),
    (np.zeros((6, 2))[::2], "C-contiguous"),
    (np.array([[0.0, 0.0], [0.0, 0.0]]), "distinct"),
])
def test_bad_polylines(points, message):
    with pytest.raises(ff.InvalidInput, match=message):
        ff.ReferencePath.from_polyline(points)
    with pytest.raises(ValueError):
        ff.CurvilinearFrame(points)


def test_bad_end_states(workload):
    with pytest.raises(ff.InvalidInput, match="no rows"):
        ff.sample_end_states(np.zeros((0, 7)), workload["state"], workload["sampling"])
    with pytest.raises(ff.InvalidInput, match="7 columns"):
        ff.sample_end_states(np.zeros((2, 6)), workload["state"], workload["sampling"])
    rows = np.array([[2.0, 0.0, np.nan, 0.0, 0.0, 0.0, 0.0]])
    with pytest.raises(ff.InvalidInput, match="finite"):
        ff.sample_end_states(rows, workload["state"], workload["sampling"])
    with pytest.raises(ff.InvalidInput, match="mode"):
        ff.sample_end_states(np.ones((1, 7)), workload["state"], workload["sampling"], mode="sideways")
    with pytest.raises(ff.InvalidInput):
        ff.sample_end_states(np.array([[9.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0]]), workload["state"], workload["sampling"])


def test_bad_states_and_settings(workload):
    with pytest.raises(ff.InvalidInput, match="finite"):
        ff.FrenetState(s=float("nan"))
    frame = ff.CurvilinearFrame(workload["path"])
    batch = ff.sample(1, workload["state"], workload["sampling"])
    with pytest.raises(ff.InvalidInput, match="evaluate first"):
        batch.total_cost
    with pytest.raises(ff.InvalidInput, match="precision"):
        ff.evaluate(batch, frame, workload["settings"], precision="half")
    with pytest.raises(ff.InvalidInput, match="isa"):
        ff.evaluate(batch, frame, workload["settings"], isa="neon")
    bad = ff.reference_workload()["settings"]
    bad.dt = -0.1
    with pytest.raises(ff.InvalidInput, match="dt"):
        ff.evaluate(batch, frame, bad)
    with pytest.raises(ff.InvalidInput, match="unknown cost term"):
        bad.weights = {"comfort": 1.0}
    with pytest.raises(ff.InvalidInput, match=">= 0"):
        bad.weights = {"jerk": -1.0}
    ff.evaluate(batch, frame, workload["settings"])
    with pytest.raises(ff.InvalidInput, match="unknown check"):
        batch.first_violation("speed")
    padding = np.setdiff1d(np.arange(batch.slot_count), batch.real_slots())
    if len(padding):
        with pytest.raises(ff.InvalidInput, match="not a trajectory"):
            batch.states(padding[:1].astype(np.int64))
    with pytest.raises(ff.InvalidInput, match="not a trajectory"):
        batch.states(np.array([batch.slot_count], dtype=np.int64))
    with pytest.raises(ff.InvalidInput, match="integer"):
        batch.states(np.array([0.0]))
    with pytest.raises(ff.InvalidInput, match="unknown point quantity"):
        batch.states(batch.real_slots()[:1], ["temperature"])
    with pytest.raises(ff.InvalidInput):
        ff.evaluate(batch, frame, workload["settings"], threads=-3)


def test_bad_scenarios_and_configs(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<commonRoad><lanelet id='1'>")
    with pytest.raises(ff.InvalidInput, match="bad.xml"):
        ff.read_scenario(str(bad))
    with pytest.raises(ff.InvalidInput):
        ff.read_scenario(str(tmp_path / "missing.xml"))
    with pytest.raises(ff.InvalidInput, match="levle"):
        ff.load_config({"sampling": {"levle": 3}})
    with pytest.raises(ff.InvalidInput, match="neither a file"):
        ff.load_config("no-such-config.yaml")
    with pytest.raises(ff.InvalidInput, match="jobs"):
        ff.evaluate_scenarios([], jobs=-1)
