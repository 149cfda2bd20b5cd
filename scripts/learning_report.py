#!/usr/bin/env python
"""Summarise a training run from its tensorboard events: first and last iterations' mean episode
length, mean return, per-term rewards, termination causes, curriculum coverage, iteration time
split, steps per second; and a PNG of the curves.  Prints JSON.

  python scripts/learning_report.py logs/papl/<run> --png docs/learning_curves.png
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from papl.utils.tb_events import NoEventsError, load_scalars as _load  # noqa: E402


def load_scalars(run_dir: str) -> dict:
    try:
        return _load(run_dir)
    except NoEventsError as e:
        sys.exit(f"error: {e}")


def window(series, first: bool, n: int):
    vals = [v for _, v in (series[:n] if first else series[-n:])]
    return statistics.mean(vals) if vals else None


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir")
    p.add_argument("--png", help="write the curves here")
    p.add_argument("--window", type=int, default=10, help="iterations averaged at each end")
    a = p.parse_args(argv)
    s = load_scalars(a.run_dir)
    keys = ["Train/mean_reward", "Train/mean_episode_length", "Curriculum/coverage", "Perf/total_fps",
            "Perf/collection_time", "Perf/learning_time", "Policy/mean_std"]
    keys += sorted(k for k in s if k.startswith(("Episode_Reward/", "Episode_Termination/")))
    out = {"run": a.run_dir, "iterations": max((st for st, _ in s.get("Perf/total_fps", [(0, 0)])), default=0) + 1,
           "window": a.window, "first": {}, "last": {}}
    for k in keys:
        if k in s and s[k]:
            out["first"][k] = window(s[k], True, a.window)
            out["last"][k] = window(s[k], False, a.window)
    if "Perf/collection_time" in s:
        c = statistics.mean(v for _, v in s["Perf/collection_time"])
        l = statistics.mean(v for _, v in s["Perf/learning_time"])
        out["iteration_time_s"] = {"collection": c, "learning": l, "collection_share": c / (c + l)}
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        panels = [("Train/mean_reward", "mean return"), ("Train/mean_episode_length", "mean episode length (steps)"),
                  ("Curriculum/coverage", "curriculum coverage"), ("Perf/total_fps", "env steps / s")]
        terms = [k for k in s if k.startswith("Episode_Reward/")]
        fig, ax = plt.subplots(3, 2, figsize=(12, 11))
        for axis, (k, title) in zip(ax.flat[:4], panels):
            if k in s:
                axis.plot(*zip(*s[k]))
            axis.set_title(title); axis.set_xlabel("iteration")
        for k in sorted(terms):
            (ax.flat[4] if not k.split("/")[1].startswith(("smooth", "stabil", "safety", "termination"))
             else ax.flat[5]).plot(*zip(*s[k]), label=k.split("/")[1])
        ax.flat[4].set_title("per-term episode reward (task terms)"); ax.flat[5].set_title("per-term episode reward (penalties)")
        for axis in ax.flat[4:]:
            axis.legend(fontsize=6); axis.set_xlabel("iteration")
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        out["png"] = a.png
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
