#!/usr/bin/env python3
"""CommonRoad's own checker judges the closed loop's solution files (ctest entries official_check_*).

usage: official_check.py FASTFRENET SCENARIOS OUT [--all-valid] [--min-valid-rate R] [--every N]

Runs `fastfrenet evaluate SCENARIOS --out OUT`, then `scripts/check-solutions --merge` (commonroad-drivability-
checker's valid_solution on every solution file), and asserts:
- every solution file is readable by commonroad-io and passes the KS feasibility check (the ego moved by
  CommonRoad's KS model: no file may fail `feasibility` or be `unreadable`);
- every problem whose run ended goal_reached has a valid solution, unless the checker names an obstacle
  collision or a road-boundary contact (CommonRoad's geometry differs from FastFrenet's at the edges);
- --all-valid: every planning problem ends goal_reached and its solution is valid (the project's own scenarios);
- --min-valid-rate R: the official valid rate of the reachable problems is at least R (a regression floor).
Exit 77 (skipped) when SCENARIOS is missing or the checker's environment is not there.
"""
import argparse
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXCLUDED = {"parser-test", "map-only", "legacy"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("fastfrenet")
    ap.add_argument("scenarios")
    ap.add_argument("out")
    ap.add_argument("--all-valid", action="store_true")
    ap.add_argument("--min-valid-rate", type=float, default=0.0)
    ap.add_argument("--every", type=int, default=1, help="a sample: every N-th scenario file (sorted by name)")
    a = ap.parse_args()
    if not os.path.isdir(a.scenarios):
        print(f"official_check: no scenarios at {a.scenarios}: skipped")
        return 77
    files = sorted(glob.glob(os.path.join(a.scenarios, "*.xml")))
    index = os.path.join(a.scenarios, "index.json")
    if os.path.exists(index):  # the shared set: the categories the evaluation covers
        category = {e["file"]: e.get("category", "?") for e in json.load(open(index))}
        files = [f for f in files if category.get(os.path.basename(f), "?") not in EXCLUDED]
    files = files[::max(1, a.every)]
    subprocess.run([a.fastfrenet, "evaluate", *files, "--jobs", str(os.cpu_count() or 1), "--out", a.out],
                   check=True, stdout=subprocess.DEVNULL)
    check = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "check-solutions"), a.scenarios, a.out,
                            "--merge", "--bin", a.fastfrenet], capture_output=True, text=True)
    if check.returncode == 77:
        print(check.stderr.strip() + ": skipped")
        return 77
    print(check.stdout.strip()[-4000:])
    if check.returncode != 0:
        print(f"official_check: check-solutions failed ({check.returncode}): {check.stderr}")
        return 1
    summary = json.load(open(os.path.join(a.out, "summary.json")))
    failures = []
    for r in summary["results"]:
        v = r["official"]
        name = f"{r['file']} #{r['problem']}"
        if v["check"] in ("feasibility", "unreadable"):
            failures.append(f"{name}: {v['check']}: {v['message']}")
        if r["status"] == "goal_reached" and not v["valid"] and v["check"] not in ("obstacle_collision", "road_boundary"):
            failures.append(f"{name}: goal_reached, but the official check says {v['check']}: {v['message']}")
        if a.all_valid and not (r["status"] == "goal_reached" and v["valid"]):
            failures.append(f"{name}: {r['status']} ({r['message']}), official: {v['check']} {v['message']}")
    # `fastfrenet summary` (run by --merge) read the merged summary.json back in C++: its valid count must be the
    # one check-solutions computed, and the picture must have been redrawn.
    redrawn = [l for l in check.stdout.splitlines() if l.startswith("CommonRoad-valid solutions: ")]
    reachable = sum(1 for r in summary["results"] if not r.get("scenario_side"))
    valid_reachable = sum(1 for r in summary["results"] if not r.get("scenario_side") and r["official"]["valid"])
    if redrawn != [f"CommonRoad-valid solutions: {valid_reachable} of the {reachable} reachable = "
                   f"{100.0 * valid_reachable / reachable if reachable else 0.0:.1f} %"]:
        failures.append(f"fastfrenet summary disagrees with the merged verdicts: {redrawn}")
    if not open(os.path.join(a.out, "summary.png"), "rb").read(4) == b"\x89PNG":
        failures.append("summary.png is not a PNG after the merge")
    rate = summary["valid_rate_reachable"]
    print(f"official_check: {summary['valid_solutions']} valid solutions, {100 * rate:.1f} % of the reachable "
          f"problems; by check: {summary['official_by_check']}")
    if rate < a.min_valid_rate:
        failures.append(f"valid rate {100 * rate:.1f} % below the floor {100 * a.min_valid_rate:.1f} %")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
