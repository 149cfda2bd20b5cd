#!/usr/bin/env python
"""Cost of e_per on this CPU: one Adam step (forward + backward) per sample, with and without the
fixed average pool in front of its CNN (``distill.estimators.image_pool``).

  python scripts/benchmark_estimators.py --batch 64 --repeats 5 --threads 1

Prints one JSON object: the median seconds per step and per sample for each pool size, and the
ratio, measured alternately in the same run.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--pools", default="1,4")
    a = p.parse_args(argv)
    import numpy as np
    import torch
    from papl.modules.estimators import PerceptionEstimator
    torch.set_num_threads(a.threads)
    pools = [int(x) for x in a.pools.split(",")]
    nets = {k: PerceptionEstimator(pool=k) for k in pools}
    opts = {k: torch.optim.Adam(n.parameters(), lr=1e-3) for k, n in nets.items()}
    x = (torch.rand(a.batch, 5, 128, 256, generator=torch.Generator().manual_seed(0)) < 0.5).to(torch.uint8)
    times = {k: [] for k in pools}
    for _ in range(a.repeats):
        for k in pools:                       # alternate: the same machine state for both
            t = time.perf_counter()
            loss = nets[k](x).pow(2).sum()
            opts[k].zero_grad(); loss.backward(); opts[k].step()
            times[k].append(time.perf_counter() - t)
    out = {"batch": a.batch, "threads": a.threads, "repeats": a.repeats}
    for k in pools:
        m = float(np.median(times[k]))
        out[f"pool_{k}"] = {"s_per_step": round(m, 4), "ms_per_sample": round(1e3 * m / a.batch, 3)}
    if len(pools) == 2:
        out["ratio"] = round(out[f"pool_{pools[0]}"]["s_per_step"] / out[f"pool_{pools[1]}"]["s_per_step"], 1)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
