#!/usr/bin/env python
"""How much a policy's action follows each Table I parameter it is told (issue 11: the testing column).

The teacher's actor reads x_int (Table I's draw, normalised on the training column: docs/observations.md),
so it can adapt to a draw instead of being robust to all of them.  This rides the protocol with the first
``--checkpoint`` (evaluate.py's settings and Table I draws), keeps its observations every ``--every``
policy steps, and then, for every network given, on those same observations:

- per parameter (a per-joint parameter, joint_kp or joint_kd, as its 12 columns together): the mean
  |mu(x_int with the parameter at the testing column's high end) - mu(... at its low end)|, times
  ``env.action_scale`` (mrad of joint target), over all joints (``all``) and over the hip (ab/adduction)
  joints alone (``hip``), the ones that move the trunk sideways over the feet;
- ``shuffled``: the same with every row's whole x_int replaced by another row's (all parameters at once),
  a yardstick;
- ``clip +-1``: mu(x_int) against mu(x_int clipped to the training column, [-1, 1]) over the samples with a
  column outside it: what the network does with draws beyond those its experts were trained on
  (``normalization.clip_x_int``, the kickstart's teachers).

Below the table, what the rider does rather than what it is told: over the kept steps of trials not yet
violated, in each of two stances (``four_feet``: all four feet on the deck, CARVING's; ``right_feet``: the right
feet alone on the deck, PUSHING's, and the transitions' while the left feet are off it), the least-squares
slope of the trunk's lateral offset from the centre of the feet on the deck (in S) against the draw's lateral
CoM shift c_y.  ``rewards.com_references`` asks for -gain (the trunk moved back by that share of the shift); 0
is a posture that ignores the shift.

The column ``ref`` is what ``rewards.com_references`` asks for (session 19): the change of r4's CARVING joint
reference, moved against the CoM shift at the config's ``gain``, from the shift's testing low to its high
(com_shift[0] and [1] only; on the same scale).

  python scripts/probe_x_int.py --checkpoint resources/policies/papl_merged_wip \\
      --checkpoint resources/policies/papl_wip --commands "1.0,0.0;0.5,0.3" --trials 5

The last line of stdout is the JSON of every figure.
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.envs.domain_rand import X_INT_NAMES, parameter_groups  # noqa: E402
from papl.eval.report import Evaluation, check_loadable  # noqa: E402
from papl.envs.robot import LEFT_FEET  # noqa: E402
from papl.eval.tracking import Protocol, run_trials  # noqa: E402
from papl.runners.papl_runner import CheckpointError, resolve_policy  # noqa: E402

HIP = np.arange(12) % 3 == 0          # joint order FR, FL, RR, RL x (hip, thigh, calf): robot.JOINT_NAMES


def sensitivities(actor, obs, domain, action_scale: float, seed: int = 0) -> dict:
    """The figures of the docstring for one actor on the stacked observations ``obs`` (a TensorDict)."""
    import torch
    lo = torch.as_tensor(domain.normalise(domain.test_low[None])[0], dtype=torch.float32)
    hi = torch.as_tensor(domain.normalise(domain.test_high[None])[0], dtype=torch.float32)

    def act(x_int):
        o = obs.clone()
        o["x_int"] = x_int
        with torch.inference_mode():
            return actor(o).cpu().numpy()

    def summary(a, b, rows=None):
        d = np.abs(a - b) * action_scale * 1000.0           # mrad of joint target
        if rows is not None:
            d = d[rows]
        if len(d) == 0:
            return {"all": None, "hip": None, "samples": 0}
        return {"all": float(d.mean()), "hip": float(d[:, HIP].mean()), "samples": int(len(d))}

    x = obs["x_int"]
    base = act(x)
    out = {}
    for name, cols in parameter_groups(X_INT_NAMES).items():
        x_lo, x_hi = x.clone(), x.clone()
        x_lo[:, cols], x_hi[:, cols] = lo[cols], hi[cols]
        out[name] = summary(act(x_hi), act(x_lo))
    perm = torch.randperm(len(x), generator=torch.Generator().manual_seed(seed))
    out["shuffled"] = summary(act(x[perm]), base)
    outside = (x.abs() > 1.0).any(1).numpy()
    out["clip +-1"] = summary(act(x.clamp(-1.0, 1.0)), base, outside)
    return out


def moved_reference_span(env, gain: float) -> dict:
    """{com_shift[i]: {"all", "hip"}}: mean |change| (mrad) of r4's CARVING joint reference moved against the
    trunk's CoM shift (``references.com_shifted_postures``, offset -gain c), the shift along axis i going from
    the testing column's low to its high."""
    from papl.envs.references import com_shifted_postures
    d = env.domain
    lo, hi = d.test_low[d.slices["com_shift"]], d.test_high[d.slices["com_shift"]]
    out = {}
    for i in (0, 1):
        ends = np.zeros((2, 3))
        ends[0, i], ends[1, i] = -gain * lo[i], -gain * hi[i]
        q, _, _ = com_shifted_postures(env.refs, ends)
        dq = np.abs(q[1] - q[0]) * 1000.0
        out[f"com_shift[{i}]"] = {"all": float(dq.mean()), "hip": float(dq[HIP].mean())}
    return out


STANCES = ("four_feet", "right_feet")


def realized_posture(rows) -> dict:
    """{stance: {"slope", "samples"}}: the slope of the trunk's lateral offset over the feet on the deck against
    the lateral CoM shift, from (stance names, offsets, c_y, usable) of the kept steps."""
    win = np.concatenate([r[0] for r in rows])
    off, cy, ok = (np.concatenate([r[k] for r in rows]) for k in (1, 2, 3))
    out = {}
    for name in STANCES:
        sel = ok & (win == name)
        if sel.sum() >= 10 and np.ptp(cy[sel]) > 0:
            out[name] = {"slope": float(np.polyfit(cy[sel], off[sel], 1)[0]), "samples": int(sel.sum())}
        else:
            out[name] = {"slope": None, "samples": int(sel.sum())}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", action="append", required=True,
                   help="a model_N.pt, a run folder or a shipped policy folder; the first rides, all are probed")
    p.add_argument("--commands", default="1.0,0.0", help="'c_v,c_omega;...' as evaluate.py --commands")
    p.add_argument("--trials", type=int, default=5, help="trials per command")
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--every", type=int, default=5, help="keep the observations of every this many policy steps")
    p.add_argument("--domain", default="test", choices=("test", "train", "nominal"))
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    try:
        if a.every < 1 or a.trials < 1:
            raise ValueError("--every and --trials must be >= 1")
        ckpts = [resolve_policy(c) for c in a.checkpoint]
        protocol = Protocol(trials=a.trials, duration_s=a.duration_s, domain=a.domain, seed=a.seed)
        ev = Evaluation(ckpts[0][0], ckpts[0][1], None, protocol, a.commands, None)
        for ckpt, _ in ckpts[1:]:
            check_loadable(ev.cfg, ckpt)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"probe_x_int.py: error: {e}", file=sys.stderr)
        return 2
    import torch
    from papl.config import set_by_path
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import loaded_runner

    kept, posture = [], []
    n = len(ev.commands) * a.trials
    violated = np.zeros(n, bool)                          # a violated trial is reset with a new draw: not used

    def hook(env, t):
        violated[:] |= env.terminated
        if t % a.every == 0:
            kept.append(env.get_observations().clone())
            f = env.frames
            on = f["foot_on_deck"]
            n_on = on.sum(1)
            feet_y = (f["foot_pos_S"][:, :, 1] * on).sum(1) / np.maximum(n_on, 1)
            stance = np.where(n_on == 4, "four_feet", np.where((n_on == 2) & on[:, ~LEFT_FEET].all(1), "right_feet", ""))
            posture.append((stance, f["body_pos_S"][:, 1] - feet_y, env.world.com_shift[:, 1].copy(), ~violated))

    run_trials(ev.cfg.to_dict(), ckpts[0][0], ev.commands, 0, a.trials, None, n, a.duration_s, hook=hook)
    obs = torch.cat(kept)
    realized = realized_posture(posture)
    set_by_path(ev.cfg, "env.num_envs", 1)
    env = SkateEnv(ev.cfg, env_ids=np.arange(1))
    try:
        results = {}
        for ckpt, _ in ckpts:
            actor = loaded_runner(env, ev.cfg, ckpt).alg.get_policy()
            results[ckpt] = sensitivities(actor, obs, env.domain, float(ev.cfg.robot.action_scale), a.seed)
        reference = moved_reference_span(env, float(ev.cfg.rewards.com_references.gain))
    finally:
        env.close()
    labels = [os.path.relpath(c, ROOT) for c, _ in ckpts]
    print(f"{len(obs)} observations of {n} trials ({a.domain} column); mean |change of the mean action| in mrad of "
          f"joint target, all joints / hips, from the parameter's testing low to its high")
    for i, lab in enumerate(labels):
        print(f"  [{i}] {lab}")
    print(f"{'parameter':<16}" + "".join(f"{f'[{i}] all':>10}{'hip':>7}" for i in range(len(labels)))
          + f"{'ref all':>10}{'hip':>7}")
    for name in next(iter(results.values())):
        cells = ""
        for ckpt, _ in ckpts:
            r = results[ckpt][name]
            cells += f"{r['all']:10.1f}{r['hip']:7.1f}" if r["all"] is not None else f"{'-':>10}{'-':>7}"
        if name in reference:
            cells += f"{reference[name]['all']:10.1f}{reference[name]['hip']:7.1f}"
        print(f"{name:<16}" + cells)
    gain = float(ev.cfg.rewards.com_references.gain)
    print(f"the ride of [0]: slope of the trunk's lateral offset over the feet on the deck against c_y "
          f"(rewards.com_references asks {-gain:+.2f}):")
    for name, r in realized.items():
        print(f"  {name:<10} " + (f"{r['slope']:+.3f}" if r["slope"] is not None else "   -  ") + f"  ({r['samples']} steps)")
    print(json.dumps({"observations": int(len(obs)), "realized_posture": realized, "trials": n, "domain": a.domain, "commands": ev.commands.tolist(),
                      "networks": {lab: results[c] for lab, (c, _) in zip(labels, ckpts)},
                      "moved_reference": reference}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
