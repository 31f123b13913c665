"""Scale-out evaluation (issue 16): one task per (scenario file, planning problem, configuration), run on this
machine's threads (`local`) or a Ray cluster (`ray`), written as they arrive, resumable, shardable for Slurm.

Layout of an output folder:
  DIR/tasks/<key>.json            one result per task (written atomically: a stopped run leaves whole files)
  DIR/tasks/<key>.solution.xml    the CommonRoad solution of a task that reached its goal (KS tracking)
  DIR/summary.json                the schema of `fastfrenet evaluate` plus `configurations` (per configuration)
A task's key is "<file stem>-<problem id>@<configuration name>"; a task whose JSON exists is not run again.
"""
from __future__ import annotations

import collections
import concurrent.futures
import itertools
import json
import os
import sys
import time
from dataclasses import dataclass

from . import _core


@dataclass(frozen=True)
class Task:
    file: str
    problem: int
    config_name: str  # "default" or the configuration file's stem
    config_text: str  # YAML ("" for the defaults)

    @property
    def key(self) -> str:
        return f"{os.path.splitext(os.path.basename(self.file))[0]}-{self.problem}@{self.config_name}"


def run_task(task: Task) -> dict:
    """One closed-loop run; the C++ work releases the GIL. Never raises: a failure is a result with status error.
    `worker` says where it ran (the process id; on Ray also the node): not part of the result's comparison."""
    result = {"key": task.key, "file": os.path.basename(task.file), "problem": task.problem,
              "configuration": task.config_name, "worker": {"pid": os.getpid()}}
    try:
        scenario = _core.read_scenario(task.file)
        config = _core.load_config(task.config_text or None)
        start = time.perf_counter()
        r = _core.simulate(scenario, task.problem, config)
        st = r.states
        result.update(status=r.status, message=r.message, final_step=r.final_step, scenario_side=r.scenario_side,
                      final_state={"x": float(st["x"][-1]), "y": float(st["y"][-1]), "velocity": float(st["velocity"][-1])},
                      seconds=time.perf_counter() - start)
        if r.success and config.tracking == "single_track":
            result["solution_xml"] = r.solution_xml(scenario, task.problem)
    except Exception as e:  # noqa: BLE001 - a task's failure is its result, the batch goes on
        result.update(status="error", message=f"the task failed: {e}", final_step=0, scenario_side=False)
    return result


def list_tasks(paths: list[str], configs: list[str]) -> tuple[list[Task], list[dict]]:
    """Every (file, problem, configuration), in a deterministic order; and the files that could not be read."""
    files = []
    for p in paths:
        if os.path.isdir(p):
            files += [os.path.join(p, f) for f in os.listdir(p) if f.endswith(".xml")]
        elif os.path.isfile(p):
            files.append(p)
        else:
            raise _core.InvalidInput(f"evaluate: no such file or directory '{p}'")
    files = sorted({os.path.realpath(f) for f in files})
    if not files:
        raise _core.InvalidInput("evaluate: no .xml scenario files given")
    named = []
    for c in configs:
        _core.load_config(c)  # a bad configuration is an error before anything runs
        named.append((os.path.splitext(os.path.basename(c))[0], open(c).read()))
    if len({n for n, _ in named}) != len(named):
        raise _core.InvalidInput("evaluate: two --config files have the same name: " + ", ".join(n for n, _ in named))
    named = named or [("default", "")]
    tasks, unreadable = [], []
    for f in files:
        try:
            problems = _core.read_scenario(f).planning_problems
        except _core.InvalidInput as e:
            unreadable.append({"file": f, "error": str(e)})
            continue
        tasks += [Task(f, p, n, t) for p in problems for n, t in named]
    seen = {}
    for t in tasks:  # a task's key names its output files: two files of one name would overwrite each other
        if t.key in seen and seen[t.key] != t.file:
            raise _core.InvalidInput(f"evaluate: {seen[t.key]} and {t.file} have the same name; give one of them "
                                     "another (outputs are named by the file's stem)")
        seen[t.key] = t.file
    return tasks, unreadable


def _write(path: str, text: str):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _save(out: str, result: dict):
    xml = result.pop("solution_xml", None)
    solution = os.path.join(out, "tasks", result["key"] + ".solution.xml")
    if xml is not None:
        _write(solution, xml)
    elif os.path.exists(solution):
        os.remove(solution)  # an earlier run's: only a task that writes a solution leaves one
    _write(os.path.join(out, "tasks", result["key"] + ".json"), json.dumps(result) + "\n")


class _Progress:
    def __init__(self, total: int, stream=sys.stderr):
        self.total, self.stream, self.start = total, stream, time.time()
        self.done = self.failed = self.running = 0

    def show(self, final=False):
        rate = self.done / max(time.time() - self.start, 1e-9)
        bar = "#" * int(30 * self.done / max(self.total, 1))
        self.stream.write(f"\r[{bar:<30}] {self.done}/{self.total} done, {self.running} running, "
                          f"{self.failed} failed, {rate:.1f} tasks/s" + ("\n" if final else ""))
        self.stream.flush()


def _run_local(todo: list[Task], jobs: int, on_result):
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        futures = [pool.submit(run_task, t) for t in todo]
        for f in concurrent.futures.as_completed(futures):
            on_result(f.result())


def _run_ray(todo: list[Task], address: str | None, on_result, retries: int = 3):
    try:
        import ray
    except ImportError as e:
        raise _core.InvalidInput("--engine ray needs the package ray (pip install ray)") from e
    if not ray.is_initialized():
        ray.init(address=address if address else None, ignore_reinit_error=True, log_to_driver=False)
    def run_on_ray(task: Task) -> dict:
        result = run_task(task)
        result["worker"]["node"] = ray.get_runtime_context().get_node_id()
        return result

    run_on_ray.__name__ = run_on_ray.__qualname__ = "run_task"  # the worker process title: ray::run_task
    # A worker that dies is retried by Ray; SPREAD hands the tasks to every node (the default keeps short tasks on
    # the driver's node while its workers keep up, so a second node could stay idle).
    remote = ray.remote(max_retries=retries, scheduling_strategy="SPREAD")(run_on_ray)
    # A bounded window of tasks in flight (4 per CPU of the cluster, at least 64): the driver's wait is over the
    # window, not over every task of a 100,000-task sweep, and results are written while the rest run.
    window = max(64, 4 * int(ray.cluster_resources().get("CPU", 1)))
    queue = iter(todo)
    pending = {}

    def refill():
        for t in itertools.islice(queue, window - len(pending)):
            pending[remote.remote(t)] = t

    refill()
    while pending:
        ray.wait(list(pending), num_returns=1)  # block for one, then take every one that is ready
        ready, _ = ray.wait(list(pending), num_returns=len(pending), timeout=0)
        for ref in ready:
            pending.pop(ref)
            on_result(ray.get(ref))
        refill()


def summarize(results: list[dict], unreadable: list[dict]) -> dict:
    def block(rs):
        by = collections.Counter(r["status"] for r in rs)
        ok = sum(1 for r in rs if r["status"].startswith("goal_reached"))
        side = sum(1 for r in rs if r.get("scenario_side"))
        reach = len(rs) - side
        return {"scenarios": len(rs), "by_status": dict(sorted(by.items())),
                "success_rate": ok / len(rs) if rs else 0.0, "unreachable": side,
                "success_rate_reachable": ok / reach if reach else 0.0}
    results = sorted(results, key=lambda r: r["key"])
    out = block(results)
    out["unreadable"] = unreadable
    configs = sorted({r["configuration"] for r in results})
    out["configurations"] = {c: block([r for r in results if r["configuration"] == c]) for c in configs}
    out["results"] = results
    return out


def evaluate(paths, out: str, configs=(), engine="local", address=None, jobs=0, shard=(0, 1), progress=True) -> dict:
    """Runs every task not yet in `out` (resume), writes each result as it arrives and then summary.json over
    every result in `out`. shard=(I, N): only the tasks whose index in the deterministic list is I mod N."""
    i, n = shard
    if not (isinstance(n, int) and n >= 1 and 0 <= i < n):
        raise _core.InvalidInput(f"--shard must be I/N with 0 <= I < N, got {i}/{n}")
    if engine not in ("local", "ray"):
        raise _core.InvalidInput(f"--engine must be local or ray, got '{engine}'")
    tasks, unreadable = list_tasks(list(paths), list(configs))
    tasks = tasks[i::n]
    os.makedirs(os.path.join(out, "tasks"), exist_ok=True)
    done_keys = {f[:-5] for f in os.listdir(os.path.join(out, "tasks")) if f.endswith(".json")}
    todo = [t for t in tasks if t.key not in done_keys]
    bar = _Progress(len(tasks))
    bar.done = len(tasks) - len(todo)
    bar.running = len(todo)

    def on_result(r):
        _save(out, r)
        bar.done += 1
        bar.running -= 1
        bar.failed += r["status"] == "error"
        if progress:
            bar.show()

    if todo:
        (_run_local(todo, jobs, on_result) if engine == "local" else _run_ray(todo, address, on_result))
    if progress:
        bar.show(final=True)
    keys = {t.key for t in tasks}
    return write_summary(out, [out], unreadable, keys)


def write_summary(out: str, dirs: list[str], unreadable=(), keys=None) -> dict:
    results = {}
    for d in dirs:
        tdir = os.path.join(d, "tasks")
        if not os.path.isdir(tdir):
            raise _core.InvalidInput(f"merge: {d} has no tasks/ folder (not an evaluation output)")
        for f in sorted(os.listdir(tdir)):
            if f.endswith(".json") and (keys is None or f[:-5] in keys):
                r = json.load(open(os.path.join(tdir, f)))
                if r["key"] in results and results[r["key"]] != r:
                    raise _core.InvalidInput(f"merge: task {r['key']} differs between the folders")
                results[r["key"]] = r
    summary = summarize(list(results.values()), list(unreadable))
    os.makedirs(out, exist_ok=True)
    _write(os.path.join(out, "summary.json"), json.dumps(summary, indent=1) + "\n")
    return summary
