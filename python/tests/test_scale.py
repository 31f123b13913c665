"""python -m fastfrenet evaluate / merge: the same results as `fastfrenet evaluate`, resume, shards, sweeps."""
import json
import os
import shutil
import subprocess

import pytest

import fastfrenet as ff
from fastfrenet import __main__ as cli
from fastfrenet import scale

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FASTFRENET = os.environ.get("FASTFRENET_CLI", os.path.join(ROOT, "build", "bin", "fastfrenet"))


def comparable(results):
    return {(r["file"], r["problem"]): (r["status"], r["final_step"], round(r["final_state"]["x"], 6),
                                        round(r["final_state"]["y"], 6), round(r["final_state"]["velocity"], 6))
            for r in results}


def test_local_engine_gives_the_clis_results(data_dir, tmp_path):
    if not os.access(FASTFRENET, os.X_OK):
        pytest.skip(f"no {FASTFRENET} (build the C++ tree first)")
    subprocess.run([FASTFRENET, "evaluate", data_dir, "--jobs", "2", "--out", str(tmp_path / "cli")], check=True,
                   capture_output=True)
    cli_results = json.load(open(tmp_path / "cli" / "summary.json"))["results"]
    s = scale.evaluate([data_dir], str(tmp_path / "py"), jobs=2, progress=False)
    assert comparable(s["results"]) == comparable(cli_results)
    assert s["configurations"]["default"]["by_status"] == {"goal_reached": 3}
    # solution files for the runs that reached their goal, beside each task's JSON
    assert len([f for f in os.listdir(tmp_path / "py" / "tasks") if f.endswith(".solution.xml")]) == 3


def test_a_stopped_run_resumes_without_repeating_finished_tasks(data_dir, tmp_path, monkeypatch):
    out = str(tmp_path / "out")
    first = scale.evaluate([data_dir], out, jobs=2, progress=False)
    tasks = sorted(os.listdir(os.path.join(out, "tasks")))
    os.remove(os.path.join(out, "tasks", [t for t in tasks if t.endswith(".json")][0]))
    calls = []
    real = scale.run_task
    monkeypatch.setattr(scale, "run_task", lambda t: calls.append(t.key) or real(t))
    again = scale.evaluate([data_dir], out, jobs=2, progress=False)
    assert len(calls) == 1
    assert comparable(again["results"]) == comparable(first["results"])
    assert not [f for f in os.listdir(os.path.join(out, "tasks")) if f.endswith(".tmp")]


def test_shards_merge_into_the_whole(data_dir, tmp_path):
    whole = scale.evaluate([data_dir], str(tmp_path / "whole"), jobs=1, progress=False)
    for i in range(2):
        scale.evaluate([data_dir], str(tmp_path / f"shard{i}"), jobs=1, shard=(i, 2), progress=False)
    counts = [len(os.listdir(tmp_path / f"shard{i}" / "tasks")) for i in range(2)]
    assert all(c > 0 for c in counts)
    assert cli.main(["merge", str(tmp_path / "shard0"), str(tmp_path / "shard1"), "--out", str(tmp_path / "merged")]) == 0
    merged = json.load(open(tmp_path / "merged" / "summary.json"))
    assert comparable(merged["results"]) == comparable(whole["results"])


def test_several_configurations_make_a_sweep(data_dir, tmp_path):
    a, b = tmp_path / "level1.yaml", tmp_path / "level2.yaml"
    a.write_text("sampling: {level: 1}\n")
    b.write_text("sampling: {level: 2}\n")
    s = scale.evaluate([data_dir], str(tmp_path / "out"), configs=[str(a), str(b)], jobs=2, progress=False)
    assert s["scenarios"] == 6 and set(s["configurations"]) == {"level1", "level2"}
    assert {r["configuration"] for r in s["results"]} == {"level1", "level2"}


def test_bad_arguments_are_named(data_dir, tmp_path, capsys):
    with pytest.raises(ff.InvalidInput, match="shard"):
        scale.evaluate([data_dir], str(tmp_path), shard=(2, 2))
    with pytest.raises(ff.InvalidInput, match="engine"):
        scale.evaluate([data_dir], str(tmp_path), engine="spark")
    with pytest.raises(ff.InvalidInput, match="no such file"):
        scale.evaluate([str(tmp_path / "none")], str(tmp_path))
    bad = tmp_path / "bad.yaml"
    bad.write_text("weights: {jerkk: 1}\n")
    with pytest.raises(ff.InvalidInput, match="jerkk"):
        scale.evaluate([data_dir], str(tmp_path), configs=[str(bad)])
    assert cli.main(["evaluate", data_dir, "--out", str(tmp_path / "x"), "--shard", "a/b"]) == 1
    assert "--shard must be I/N" in capsys.readouterr().err
    for d in ("a", "b"):
        os.makedirs(tmp_path / d, exist_ok=True)
        shutil.copy(os.path.join(data_dir, "ZAM_FastFrenetTest-1_1_T-1.xml"), tmp_path / d / "same.xml")
    with pytest.raises(ff.InvalidInput, match="have the same name"):
        scale.evaluate([str(tmp_path / "a"), str(tmp_path / "b")], str(tmp_path / "o"))
    with pytest.raises(ff.InvalidInput, match="no tasks/ folder"):
        scale.write_summary(str(tmp_path / "m"), [str(tmp_path / "nothing")])

# The Ray engine's tests (a two-node cluster) are in python/tests_ray, run in a pytest process of their own.


def test_a_task_without_a_solution_leaves_no_stale_solution_file(tmp_path):
    # A re-run task that writes no solution (it did not reach its goal, or perfect tracking) removes the solution
    # file an earlier run left under its key: CommonRoad's check would judge that file as this run's.
    out = str(tmp_path)
    os.makedirs(os.path.join(out, "tasks"))
    stale = os.path.join(out, "tasks", "a-1@default.solution.xml")
    open(stale, "w").write("<CommonRoadSolution/>")
    scale._save(out, {"key": "a-1@default", "status": "collision"})
    assert not os.path.exists(stale)
    assert json.load(open(os.path.join(out, "tasks", "a-1@default.json")))["status"] == "collision"
    scale._save(out, {"key": "b-1@default", "status": "goal_reached", "solution_xml": "<x/>"})
    assert open(os.path.join(out, "tasks", "b-1@default.solution.xml")).read() == "<x/>"
