"""Many scenario files in closed loop on a thread pool: ``simulate`` releases the GIL, so threads run in parallel."""
from __future__ import annotations

import collections
import concurrent.futures
import os
from typing import Iterable

from . import _core


def _run_file(path: str, config) -> list[dict]:
    name = os.path.basename(path)
    try:
        scenario = _core.read_scenario(path)
    except _core.InvalidInput as e:
        return [{"file": name, "problem": None, "status": "unreadable", "message": str(e), "scenario_side": False}]
    out = []
    for problem in scenario.planning_problems:
        try:
            r = _core.simulate(scenario, problem, config)
            out.append({"file": name, "problem": problem, "status": r.status, "message": r.message,
                        "final_step": r.final_step, "scenario_side": r.scenario_side})
        except Exception as e:  # one task's failure does not cost the batch
            out.append({"file": name, "problem": problem, "status": "error",
                        "message": f"the task failed: {e}", "scenario_side": False})
    return out


def evaluate_scenarios(paths: Iterable[str], jobs: int = 0, config=None) -> dict:
    """Runs every planning problem of every file; returns the summary of ``fastfrenet evaluate`` (``by_status``,
    ``success_rate``, ``unreachable``, ``success_rate_reachable``, ``results`` in input order, ``unreadable``).

    jobs: worker threads (0: one per core). config: None, a ``Config``, a dict of sections or a YAML path.
    """
    paths = list(paths)
    if not isinstance(jobs, int) or jobs < 0:
        raise _core.InvalidInput(f"jobs must be an integer >= 0, got {jobs!r}")
    cfg = config if isinstance(config, _core.Config) else _core.load_config(config)
    workers = jobs or os.cpu_count() or 1
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        per_file = list(pool.map(lambda p: _run_file(p, cfg), paths))
    results = [r for rs in per_file for r in rs if r["status"] != "unreadable"]
    unreadable = [{"file": r["file"], "error": r["message"]} for rs in per_file for r in rs
                  if r["status"] == "unreadable"]
    by_status = collections.Counter(r["status"] for r in results)
    successes = sum(1 for r in results if r["status"].startswith("goal_reached"))
    unreachable = sum(1 for r in results if r["scenario_side"])
    reachable = len(results) - unreachable
    return {"scenarios": len(results), "unreadable": unreadable, "by_status": dict(sorted(by_status.items())),
            "success_rate": successes / len(results) if results else 0.0, "unreachable": unreachable,
            "success_rate_reachable": successes / reachable if reachable else 0.0, "results": results}
