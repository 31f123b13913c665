"""python -m fastfrenet evaluate PATHS... --out DIR [--config FILE ...] [--engine local|ray] [--address ADDR]
                                   [--jobs N] [--shard I/N]
   python -m fastfrenet merge DIR... --out DIR

evaluate: one task per (scenario, planning problem, configuration) on this machine's threads or a Ray cluster
(`--address auto` for the current one; none: a local one), results written as they arrive, finished tasks skipped
when the same --out is given again, several --config files make a sweep. merge: joins shard outputs
(docs/python.md has the Slurm example)."""
import argparse
import sys

from . import _core, scale


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fastfrenet")
    sub = ap.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("evaluate")
    ev.add_argument("paths", nargs="+")
    ev.add_argument("--out", required=True)
    ev.add_argument("--config", action="append", default=[])
    ev.add_argument("--engine", default="local", choices=["local", "ray"])
    ev.add_argument("--address", default=None)
    ev.add_argument("--jobs", type=int, default=0)
    ev.add_argument("--shard", default="0/1", help="I/N: the I-th (0-based) of N deterministic shards")
    ev.add_argument("--quiet", action="store_true")
    mg = sub.add_parser("merge")
    mg.add_argument("dirs", nargs="+")
    mg.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    try:
        if a.command == "evaluate":
            try:
                i, n = (int(x) for x in a.shard.split("/"))
            except ValueError:
                raise _core.InvalidInput(f"--shard must be I/N, got '{a.shard}'") from None
            if a.jobs < 0 or a.jobs > 4096:
                raise _core.InvalidInput(f"--jobs must be in 0..4096, got {a.jobs}")
            s = scale.evaluate(a.paths, a.out, a.config, a.engine, a.address, a.jobs, (i, n), not a.quiet)
        else:
            s = scale.write_summary(a.out, a.dirs)
    except _core.InvalidInput as e:
        print(f"python -m fastfrenet: {e}", file=sys.stderr)
        return 1
    print(f"{s['scenarios']} tasks: " + ", ".join(f"{k} {v}" for k, v in s["by_status"].items()) +
          f"; success {100 * s['success_rate_reachable']:.1f} % of the reachable")
    return 0


if __name__ == "__main__":
    sys.exit(main())
