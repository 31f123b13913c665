"""python -m fastfrenet evaluate --engine ray on a two-node cluster: the local engine's results, a killed worker
retried with every result written once, a killed driver resumed, shards merged."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from fastfrenet import __main__ as cli
from fastfrenet import scale

ray = pytest.importorskip("ray", reason="ray is not installed (scripts/setup installs it into .venv)")
DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "data", "scenarios")


def comparable(results):
    return {(r["file"], r["problem"], r["configuration"]): (r["status"], r["final_step"], round(r["final_state"]["x"], 6),
                                                            round(r["final_state"]["y"], 6),
                                                            round(r["final_state"]["velocity"], 6))
            for r in results}


def task_files(out):
    return sorted(f for f in os.listdir(os.path.join(out, "tasks")) if f.endswith(".json"))


def run_task_pids():
    """Processes of this machine that run a fastfrenet task for Ray right now (Ray titles them ray::run_task)."""
    pids = []
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                with open(f"/proc/{p}/cmdline", "rb") as f:
                    if f.read().startswith(b"ray::run_task"):
                        pids.append(int(p))
            except OSError:
                pass
    return pids


@pytest.fixture(scope="session")
def local(sample, tmp_path_factory):
    return scale.evaluate(sample, str(tmp_path_factory.mktemp("local")), jobs=2, progress=False)


def test_the_cluster_gives_the_local_engines_results(cluster, sample, local, tmp_path):
    assert len([n for n in ray.nodes() if n["Alive"]]) == 2
    remote = scale.evaluate(sample, str(tmp_path / "ray"), engine="ray", progress=False)
    assert comparable(remote["results"]) == comparable(local["results"])
    assert remote["by_status"] == local["by_status"]


def test_a_sweep_runs_on_both_nodes(cluster, sample, tmp_path):
    # Twelve tasks of 0.2-2 s (the project's three scenarios at level 3 under four configurations): more than one
    # node's CPU can take, so both nodes run some (a handful of short tasks may all run on one).
    configs = []
    for i, weight in enumerate([0.1, 0.2, 0.4, 0.8]):
        c = tmp_path / f"sweep{i}.yaml"
        c.write_text(f"sampling: {{level: 3}}\nweights: {{lateral_jerk: {weight}}}\n")
        configs.append(str(c))
    project = sorted(os.path.join(DATA, f) for f in os.listdir(DATA) if f.endswith(".xml"))
    s = scale.evaluate(project, str(tmp_path / "sweep"), configs=configs, engine="ray", progress=False)
    assert len(project) == 3 and s["scenarios"] == 12
    assert len({r["worker"]["node"] for r in s["results"]}) == 2, "tasks ran on both nodes"


def test_a_killed_worker_is_retried_and_every_result_is_written_once(cluster, sample, tmp_path, monkeypatch):
    # Level 3 makes each task take long enough (0.2-2 s) to be killed while it runs.
    config = tmp_path / "level3.yaml"
    config.write_text("sampling: {level: 3}\n")
    files = sample[:5]
    expected = scale.evaluate(files, str(tmp_path / "local"), configs=[str(config)], jobs=2, progress=False)
    saved = []
    real_save = scale._save
    monkeypatch.setattr(scale, "_save", lambda out, r: saved.append(r["key"]) or real_save(out, r))
    out = str(tmp_path / "ray")
    box = {}
    driver = threading.Thread(target=lambda: box.update(s=scale.evaluate(files, out, configs=[str(config)],
                                                                         engine="ray", progress=False)))
    driver.start()
    killed = None
    deadline = time.time() + 60
    while killed is None and driver.is_alive() and time.time() < deadline:
        pids = run_task_pids()
        if pids:
            killed = pids[0]
            os.kill(killed, signal.SIGKILL)
        time.sleep(0.005)
    driver.join(120)
    assert killed is not None, "no running task was found to kill"
    assert not driver.is_alive()
    s = box["s"]
    assert sorted(saved) == sorted(set(saved)) and len(saved) == len(expected["results"]), saved
    assert len(task_files(out)) == len(expected["results"])
    assert comparable(s["results"]) == comparable(expected["results"])
    assert killed not in {r["worker"]["pid"] for r in s["results"]}, "the killed worker's task ran again elsewhere"


def test_a_killed_driver_resumes_without_redoing_finished_tasks(cluster, sample, local, tmp_path):
    out = str(tmp_path / "ray")
    cmd = [sys.executable, "-m", "fastfrenet", "evaluate", *sample, "--out", out, "--engine", "ray",
           "--address", cluster.address, "--quiet"]
    first = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and first.poll() is None:
        if os.path.isdir(os.path.join(out, "tasks")) and len(task_files(out)) >= 2:
            break
        time.sleep(0.01)
    first.send_signal(signal.SIGKILL)
    first.wait()
    finished = {f: os.stat(os.path.join(out, "tasks", f)).st_mtime_ns for f in task_files(out)}
    assert 2 <= len(finished) < len(local["results"]), f"the driver should stop part-way: {len(finished)} done"
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    for f, mtime in finished.items():
        assert os.stat(os.path.join(out, "tasks", f)).st_mtime_ns == mtime, f"{f} was run again"
    summary = json.load(open(os.path.join(out, "summary.json")))
    assert comparable(summary["results"]) == comparable(local["results"])
    assert not [f for f in os.listdir(os.path.join(out, "tasks")) if f.endswith(".tmp")]


def test_shards_on_ray_merge_into_the_unsharded_run(cluster, sample, local, tmp_path):
    for i in range(3):
        scale.evaluate(sample, str(tmp_path / f"shard{i}"), engine="ray", shard=(i, 3), progress=False)
    dirs = [str(tmp_path / f"shard{i}") for i in range(3)]
    assert cli.main(["merge", *dirs, "--out", str(tmp_path / "merged")]) == 0
    merged = json.load(open(tmp_path / "merged" / "summary.json"))
    assert comparable(merged["results"]) == comparable(local["results"])
    assert sum(len(task_files(d)) for d in dirs) == len(local["results"])
