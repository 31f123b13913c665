#!/usr/bin/env python3
"""Reads every shared CommonRoad scenario with `fastfrenet info` and checks it against independent statistics
(../shared/scenarios/index.json, gathered with other tools): version, benchmark id, dt, element counts, planning
problem ids and goal-state counts. Exits 77 (skipped) when the shared scenarios are not there."""
import json
import os
import subprocess
import sys


# Files where FastFrenet follows commonroad-io and the statistics' tool did something else.
KNOWN = {
    # pre-release tutorial with planningProblem/goalRegion: commonroad-io reads no goal state from it
    "ZAM_Tutorial-1_1_T-1__commonroad-search.xml": {"planning_problems", "route"},
}


def main(fastfrenet: str, folder: str) -> int:
    index_path = os.path.join(folder, "index.json")
    if not os.path.exists(index_path):
        print(f"SKIPPED: no {index_path} (the shared scenarios are not on this machine)")
        return 77
    index = json.load(open(index_path))
    failures = 0
    warnings = 0
    routes = lanelet_goal_problems = 0
    for entry in index:
        path = os.path.join(folder, entry["file"] if "file" in entry else entry["benchmarkID"] + ".xml")
        if not os.path.exists(path):
            # index entries are named by benchmark id; file names may differ
            candidates = [f for f in os.listdir(folder) if f.endswith(".xml") and f.startswith(entry["benchmarkID"])]
            if not candidates:
                continue
            path = os.path.join(folder, candidates[0])
        r = subprocess.run([fastfrenet, "info", path], capture_output=True, text=True)
        if entry["version"] not in ("2018b", "2020a"):  # must be refused, with a message that says why
            if r.returncode == 0 or "is not supported" not in r.stderr:
                print(f"FAIL {os.path.basename(path)}: version {entry['version']} was not refused clearly")
                failures += 1
            continue
        if r.returncode != 0:
            print(f"FAIL {os.path.basename(path)}: {r.stderr.strip()}")
            failures += 1
            continue
        got = json.loads(r.stdout)
        warnings += len(got["warnings"])
        expect = {
            "version": entry["version"], "benchmark_id": entry["benchmarkID"], "dt": float(entry["dt"]),
            "lanelets": entry["n_lanelets"], "static_obstacles": entry["n_static"],
            "dynamic_obstacles": entry["n_dynamic"], "environment_obstacles": entry["n_environment"],
            "phantom_obstacles": entry["n_phantom"], "traffic_signs": entry["n_traffic_signs"],
            "traffic_lights": entry["n_traffic_lights"], "intersections": entry["n_intersections"],
        }
        bad = {k: (got[k], v) for k, v in expect.items() if got[k] != v}
        def mps(v):  # the statistics keep the two map-designer values like "30kmh" verbatim
            return round(float(v[:-3]) / 3.6, 2) if isinstance(v, str) and v.endswith("kmh") else round(float(v), 2)
        if sorted(got["speed_limits"]) != sorted(set(mps(v) for v in entry["speed_limits_mps"])):
            bad["speed_limits"] = (got["speed_limits"], entry["speed_limits_mps"])
        problems = [(int(p["id"]), len(p["goals"])) for p in entry["planning_problems"]]
        ours = [(p["id"], p["goal_states"]) for p in got["planning_problems"]]
        if sorted(problems) != sorted(ours):
            bad["planning_problems"] = (ours, problems)
        # Routes to lanelet goals end in a goal lanelet (the goal lanelets come from the statistics).
        for p_index, p_ours in zip(sorted(entry["planning_problems"], key=lambda p: int(p["id"])),
                                   sorted(got["planning_problems"], key=lambda p: p["id"])):
            goal_lanelets = {l for g in p_index["goals"] if "lanelet" in g.get("position", {}) for l in g.get("lanelets", [])}
            if goal_lanelets and len(goal_lanelets) == sum(len(g.get("lanelets", [])) for g in p_index["goals"]):
                lanelet_goal_problems += 1
                if not p_ours["route_lanelets"]:  # every lanelet goal in the shared files is reachable
                    bad["route"] = (f"no route for planning problem {p_ours['id']}", sorted(goal_lanelets))
                if p_ours["route_lanelets"]:
                    routes += 1
                    if p_ours["route_lanelets"][-1] not in goal_lanelets:
                        bad["route"] = (p_ours["route_lanelets"], sorted(goal_lanelets))
        for k in KNOWN.get(os.path.basename(path), ()):
            bad.pop(k, None)
        if bad:
            print(f"FAIL {os.path.basename(path)}: {bad}")
            failures += 1
    print(f"{len(index)} scenarios, {failures} mismatches, {warnings} warnings reported; "
          f"routes found for {routes} of {lanelet_goal_problems} planning problems with lanelet goals")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
