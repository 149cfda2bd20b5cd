#!/usr/bin/env python
"""Compare training runs by iteration and by wall-clock time; prints JSON, optionally a PNG.

For each run: iterations, wall-clock minutes (first to last logged iteration), and the mean of
a scalar (default Train/mean_reward and Train/mean_episode_length) over the --window
iterations ending (a) at the last iteration all runs reached and (b) at the iteration each run
had reached when the shortest run ended (equal wall-clock time).

  python scripts/compare_runs.py overlapped=logs/papl/<run_a> sequential=logs/papl/<run_b> --png cmp.png
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.utils.tb_events import NoEventsError, load_scalars  # noqa: E402


def mean_ending(series, key_index: int, end, window: int):
    """Mean value of the last ``window`` points whose iteration (key_index 0) is <= end."""
    pts = [p for p in series if p[key_index] <= end][-window:]
    return statistics.mean(p[1] for p in pts) if pts else None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    p.add_argument("--tags", default="Train/mean_reward,Train/mean_episode_length")
    p.add_argument("--window", type=int, default=10)
    p.add_argument("--png")
    a = p.parse_args(argv)
    runs = {}
    for spec in a.runs:
        label, sep, path = spec.partition("=")
        if not sep or not label or not path:
            p.error(f"expected LABEL=RUN_DIR, got {spec!r}")
        try:
            s = load_scalars(path, wall_time=True)
        except NoEventsError as e:
            sys.exit(f"error: {e}")
        tags = a.tags.split(",")
        missing = [t for t in tags if t not in s]
        if missing:
            sys.exit(f"error: {path} has no scalar {missing[0]!r}")
        t0 = min(pt[2] for t in tags for pt in s[t])
        runs[label] = {t: [(it, v, (w - t0) / 60.0) for it, v, w in s[t]] for t in tags}
    tags = a.tags.split(",")
    last_common = min(max(pt[0] for pt in r[tags[0]]) for r in runs.values())
    shortest = min(max(pt[2] for pt in r[tags[0]]) for r in runs.values())
    out = {"window": a.window, "common_iterations": last_common + 1, "shortest_minutes": round(shortest, 2),
           "runs": {}}
    for label, r in runs.items():
        s0 = r[tags[0]]
        reached = max(pt[0] for pt in s0 if pt[2] <= shortest)     # the iteration logged by then
        out["runs"][label] = {
            "iterations": max(pt[0] for pt in s0) + 1, "minutes": round(max(pt[2] for pt in s0), 2),
            "at_common_iteration": {t: mean_ending(r[t], 0, last_common, a.window) for t in tags},
            "at_shortest_time": {t: mean_ending(r[t], 0, reached, a.window) for t in tags},
            "iteration_reached_at_shortest_time": reached + 1}
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(len(tags), 2, figsize=(11, 3.6 * len(tags)), squeeze=False)
        for row, t in enumerate(tags):
            for label, r in runs.items():
                it, v, m = zip(*r[t])
                ax[row, 0].plot(it, v, label=label)
                ax[row, 1].plot(m, v, label=label)
            ax[row, 0].set_xlabel("iteration"); ax[row, 1].set_xlabel("wall-clock minutes")
            for c in (0, 1):
                ax[row, c].set_title(t); ax[row, c].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        out["png"] = a.png
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
