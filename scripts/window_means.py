#!/usr/bin/env python
"""Means of tensorboard scalars over windows of iterations, across the run folders of one history.

  python scripts/window_means.py logs/papl/<run a> logs/papl/<run b> --tags Train/mean_episode_length,Episode_Skill/feet_on_deck_carving --window 300

Prints one line per tag: "<window start>:<mean>" for every window that has events (NaN-free
means of the logged values whose iteration falls in [start, start + window)).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="run folders (their events are pooled by iteration)")
    p.add_argument("--tags", required=True, help="comma-separated scalar tags")
    p.add_argument("--window", type=int, default=100, help="iterations per window")
    a = p.parse_args(argv)
    if a.window < 1:
        p.error("--window must be >= 1")
    import numpy as np
    from papl.utils.tb_events import NoEventsError, load_scalars
    pooled = {}
    for run in a.runs:
        try:
            for k, v in load_scalars(run).items():
                pooled.setdefault(k, []).extend(v)
        except NoEventsError as e:
            sys.exit(f"error: {e}")
    for tag in a.tags.split(","):
        events = sorted(pooled.get(tag, []))
        if not events:
            print(f"{tag} (no events)")
            continue
        it = np.array([i for i, _ in events]); val = np.array([v for _, v in events], float)
        out = []
        for lo in range(int(it.min()) // a.window * a.window, int(it.max()) + 1, a.window):
            m = (it >= lo) & (it < lo + a.window) & np.isfinite(val)
            if m.any():
                out.append(f"{lo}:{val[m].mean():.3g}")
        print(tag.split("/")[-1], " ".join(out))


if __name__ == "__main__":
    main()
