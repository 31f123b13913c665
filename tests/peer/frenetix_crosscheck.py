#!/usr/bin/env python3
"""Cross-check of FastFrenet's Cartesian states against the public Frenetix C++ core (pip frenetix==0.4.0).

Runs the peer's TrajectoryHandler (generate_trajectories + FillCoordinates) on the same road, ego state and
sampling matrix as FastFrenet's level-2 reference workload and compares x, y, heading and velocity at every point.
The peer halves second derivatives (so curvature and acceleration are not compared), takes the heading offset as
atan(d_s) instead of atan(d_s / (1 - kappa_r d)) and builds its own reference-path tables (resampled at 0.1 mm), so
the tolerances are those differences, not rounding. Points are compared for t < t1, where both evaluate the same
polynomials: the peer ends the polynomial at int(t1 / dt) steps, which for t1 = 1.4 s (1.4 / 0.1 = 13.999...) is
one step early, and extends from the state at 1.3 s instead of the end state (seen: 0.2 m and 6 % of speed at
T = 3 s). Exits 77 (skipped) when frenetix cannot be imported.
"""
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import frenetix
except ImportError as e:  # pragma: no cover
    print(f"SKIPPED: the peer is not available here ({e}); pip install frenetix==0.4.0 to run this check")
    sys.exit(77)

# Observed at level 2: x 0.4 mm, y 0.2 mm, heading 0.011 rad, velocity 1.7 %.
TOLERANCES = {"x": 0.002, "y": 0.002, "heading": 0.015, "velocity": 0.025}  # m, m, rad, relative


def main(exporter: str, level: int) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        prefix = tmp + "/"
        subprocess.run([exporter, str(level), prefix], check=True)
        path = np.loadtxt(prefix + "path.csv", delimiter=",")
        with open(prefix + "states.csv") as f:
            header = f.readline().split()
        meta = {header[i]: float(header[i + 1]) for i in range(1, len(header) - 1, 2)}
        rows = np.loadtxt(prefix + "states.csv", delimiter=",", comments="#", ndmin=2)
    n = int(meta["points"])
    ours = {}
    for r in rows:
        t1, v1, d1 = r[:3]
        q = r[3:].reshape(4, n)
        ours[(round(t1, 6), round(v1, 9), round(d1, 9))] = q

    s0, v0, d0, dt = meta["s0"], meta["s_dot0"], meta["d0"], meta["dt"]
    matrix = np.array([[0.0, t1, s0, v0, 0.0, v1, 0.0, d0, 0.0, 0.0, d1, 0.0, 0.0] for (t1, v1, d1) in ours])
    cs = frenetix.CoordinateSystemWrapper(path)
    theta0 = float(np.interp(s0, np.array(cs.ref_pos), np.array(cs.ref_theta)))
    handler = frenetix.TrajectoryHandler(dt)
    handler.generate_trajectories(matrix, False)
    handler.add_function(frenetix.trajectory_functions.FillCoordinates(False, theta0, cs, dt * (n - 1)))
    handler.evaluate_all_current_functions(True)

    worst = {k: 0.0 for k in TOLERANCES}
    matched = 0
    for t in handler.get_sorted_trajectories():
        p = list(t.sampling_parameters)
        key = (round(p[1], 6), round(p[5], 9), round(p[10], 9))
        if key not in ours:
            continue
        matched += 1
        q = ours[key]
        peer = [np.array(t.cartesian.x), np.array(t.cartesian.y), np.array(t.cartesian.theta), np.array(t.cartesian.v)]
        # Points before t1 (see the module doc); the peer's heading is undefined at standstill.
        before = np.arange(n) * dt < t.sampling_parameters[1] - 0.5 * dt
        moving = before & (q[3] > 0.5)
        peer = [a[before] for a in peer[:2]] + [peer[2], peer[3][before]]
        q = [q[0][before], q[1][before], q[2], q[3][before]]
        worst["x"] = max(worst["x"], float(np.max(np.abs(peer[0] - q[0]))))
        worst["y"] = max(worst["y"], float(np.max(np.abs(peer[1] - q[1]))))
        dh = np.angle(np.exp(1j * (peer[2] - q[2])))
        worst["heading"] = max(worst["heading"], float(np.max(np.abs(dh[moving]), initial=0.0)))
        rel_v = np.abs(peer[3] - q[3]) / np.maximum(np.abs(q[3]), 1.0)  # q[3] is restricted to t < t1
        worst["velocity"] = max(worst["velocity"], float(np.max(rel_v)))
    print(f"peer cross-check, level {level}: {matched} of {len(ours)} trajectories matched")
    for k, v in worst.items():
        print(f"  max |peer - FastFrenet| {k}: {v:.3g} (tolerance {TOLERANCES[k]})")
    ok = matched == len(ours) and all(worst[k] <= TOLERANCES[k] for k in TOLERANCES)
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 2))
