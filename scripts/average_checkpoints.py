#!/usr/bin/env python
"""Average the weights of several checkpoints of one network (stochastic weight averaging, Izmailov et
al. 2018; issue 11, session 23): the checkpoints of a run that keeps riding in training while its
protocol count swings by +-5 between them.

  python scripts/average_checkpoints.py --checkpoints logs/papl/<run>/model_3850.pt logs/papl/<run>/model_3900.pt ... \\
      --out logs/papl/<date>_avg_3850_4100

Writes ``--out``/model_N.pt (N: the last checkpoint's iteration) and ``--out``/config.yaml (the last
checkpoint's config), so that evaluate.py --checkpoint, play.py and train.py --resume_from read the
folder as a run, and ``--out``/averaged.json (the inputs and their weights).  Every floating tensor of
the actor and the critic is the weighted mean of the inputs' (``--weights``, default equal); the
iteration, the curricula's states and the rest are the last checkpoint's.  The optimizer state is
dropped: Adam's moments belong to one point of the run, not to the mean (a resume starts Adam afresh).
Checkpoints of different networks (shapes, or the network sections of their configs) are refused.
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

NETWORK_KEYS = ("actor", "critic", "obs_groups")   # runner sections that define the networks


def average_state_dicts(dicts: list[dict], weights: list[float]) -> dict:
    """The weighted mean of each floating tensor of ``dicts`` (same keys and shapes); other tensors
    (integer counters) are the last dict's."""
    import torch
    total = float(sum(weights))
    out = {}
    for key, last in dicts[-1].items():
        if torch.is_floating_point(last):
            acc = torch.zeros_like(last, dtype=torch.float64)
            for d, w in zip(dicts, weights):
                acc += d[key].to(torch.float64) * (w / total)
            out[key] = acc.to(last.dtype)
        else:
            out[key] = last.clone()
    return out


def network_config(saved: dict) -> dict:
    """The network sections of a run's config.yaml as its task resolves them (base.yaml's defaults filled in),
    so that a key added to base.yaml after the run was saved (session 52: runner.actor.phase_std_scales, absent
    from papl_lean_wip's config and [] by default) does not read as a different network."""
    from papl.tasks import run_task_config
    runner = run_task_config(saved)[1].runner.to_dict()
    return {k: runner.get(k) for k in NETWORK_KEYS}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoints", nargs="+", required=True,
                   help="model_N.pt files, run folders or shipped policy folders (the last one's config is kept)")
    p.add_argument("--weights", type=float, nargs="+", help="one non-negative weight per checkpoint (default: equal)")
    p.add_argument("--out", required=True, help="folder to write (refused if it holds checkpoints already)")
    a = p.parse_args(argv)
    import glob

    import torch
    import yaml
    from papl.config import ConfigError
    from papl.runners.papl_runner import CheckpointError, check_state_dict, read_checkpoint, resolve_policy
    if len(a.checkpoints) < 2:
        sys.exit("error: --checkpoints needs at least two checkpoints to average")
    weights = a.weights or [1.0] * len(a.checkpoints)
    if len(weights) != len(a.checkpoints):
        sys.exit(f"error: {len(weights)} --weights for {len(a.checkpoints)} --checkpoints")
    if any(w < 0 for w in weights) or sum(weights) <= 0:
        sys.exit(f"error: --weights must be non-negative with a positive sum, got {weights}")
    if glob.glob(os.path.join(a.out, "model_*.pt")):
        sys.exit(f"error: {a.out} already holds checkpoints: name a new folder")
    try:
        resolved = [resolve_policy(c) for c in a.checkpoints]
        loaded = [read_checkpoint(path) for path, _ in resolved]
        last_path, last_saved = resolved[-1]
        last_net = network_config(last_saved)
        for (path, saved), d in zip(resolved[:-1], loaded[:-1]):
            net = network_config(saved)
            if net != last_net:
                diff = [k for k in NETWORK_KEYS if net[k] != last_net[k]]
                sys.exit(f"error: {path} and {last_path} have different networks (config runner.{', runner.'.join(diff)})")
            for key in ("actor_state_dict", "critic_state_dict"):
                check_state_dict(loaded[-1][key], d[key], f"{path} ({key[:-11]})")
    except (CheckpointError, ConfigError) as e:
        sys.exit(f"error: {e}")
    out = {k: v for k, v in loaded[-1].items() if k != "optimizer_state_dict"}
    for key in ("actor_state_dict", "critic_state_dict"):
        out[key] = average_state_dicts([d[key] for d in loaded], weights)
    it = int(out.get("iter", 0))
    os.makedirs(a.out, exist_ok=True)
    target = os.path.join(a.out, f"model_{it}.pt")
    torch.save(out, target + ".tmp")
    os.replace(target + ".tmp", target)
    with open(os.path.join(a.out, "config.yaml"), "w") as fh:
        yaml.safe_dump(last_saved, fh)
    info = {"checkpoints": [os.path.relpath(pth, ROOT) for pth, _ in resolved], "weights": weights,
            "iterations": [int(d.get("iter", -1)) for d in loaded], "written": os.path.relpath(target, ROOT)}
    with open(os.path.join(a.out, "averaged.json"), "w") as fh:
        json.dump(info, fh, indent=1)
    print(json.dumps(info))


if __name__ == "__main__":
    main()
