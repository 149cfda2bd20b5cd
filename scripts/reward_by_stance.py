#!/usr/bin/env python
"""What the reward table pays a rider on the deck and one beside it, window by window (issue 11).

Every continued PPO run since session 17 has mounted less than the network it started from (docs/RESULTS.md,
sessions 17-21).  This asks whether the reward PPO maximises prefers the mount at all.  It rides a policy's
mean actions under the protocol's settings (evaluate.py's ``--domain``/``--set``; the checkpoint's own reward
table, whatever its aids, since the protocol does not touch ``rewards``) and records at every step, as
``SkateEnv._compute_rewards`` computes them:

- each reward term's scaled value (the ``scale x _reward_<term>()`` that enters the sum) and the step's reward;
- the feet on the deck (``foot_on_deck``) and the phase window (``VIOLATION_WINDOWS``) of that step;
- whether the step ended the trial's first life (a termination, which the protocol counts as a violation).

Then per window and stance (the feet on the deck: ``0-1``, ``2``, ``3-4``) it prints the steps' share, the mean
reward per step and per term, the falls per second and the discounted return G_t = sum_k gamma^k r_{t+k}
(gamma from ``runner.algorithm.gamma``) of the steps before each trial's first termination, cut there (a fall
ends G) and taken only where at least ``--horizon_s`` of the trial is left (so the cut at the trial's end does
not bias it).  G is what PPO's critic learns; if the deck's G in CARVING is not above the ground's, the reward
does not ask for the mount.

  python scripts/reward_by_stance.py --checkpoint resources/policies/papl_merged_wip --domain train \
      --set domain_rand.test_share=0.8 --trials 5 [--stochastic]

--stochastic rides the policy as PPO's rollouts do (its mean plus its std times noise): the stance shares and
returns PPO itself sees.

The last line of stdout is a JSON summary.
"""
import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from papl.config import ConfigError  # noqa: E402
from papl.eval.report import add_trial_args, trial_evaluation  # noqa: E402
from papl.eval.tracking import VIOLATION_WINDOWS, run_trials, violation_window  # noqa: E402
from papl.runners.papl_runner import CheckpointError  # noqa: E402

STANCES = (("0-1", 0, 1), ("2", 2, 2), ("3-4", 3, 4))                     # feet on the deck


class RewardRecorder:
    """Wraps one SkateEnv's reward terms and ``_compute_rewards`` to keep each step's scaled terms, reward,
    feet on the deck and phase, read at the moment the reward is computed (before a reset replaces them)."""

    def __init__(self, env):
        self.env, self.names = env, list(env.reward_functions)
        self.rows = {k: [] for k in ("reward", "feet_on_deck", "phase", *(f"term/{n}" for n in self.names))}
        self._now: dict = {}
        for name, fn in list(env.reward_functions.items()):
            env.reward_functions[name] = self._recording(name, fn)
        original = env._compute_rewards

        def compute():
            self._now = {}
            rew = original()
            blow = env.term_causes["blowup"]
            for name in self.names:                              # as _compute_rewards sums them (blow-ups at 0)
                self.rows[f"term/{name}"].append(np.where(blow, 0.0, self._now[name]))
            self.rows["reward"].append(np.asarray(rew, float).copy())
            self.rows["feet_on_deck"].append(env.frames["foot_on_deck"].sum(1).copy())
            self.rows["phase"].append(np.asarray(env.phase, float).copy())
            return rew

        env._compute_rewards = compute

    def _recording(self, name, fn):
        scale = self.env.reward_scales[name]

        def term():
            v = fn()
            self._now[name] = scale * np.asarray(v, float)
            return v
        return term

    def arrays(self) -> dict:
        return {k: np.stack(v) for k, v in self.rows.items()}


def discounted_returns(reward: np.ndarray, ended: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """G_t of each (step, trial) of ``reward`` (T, N), cut at each trial's first ``ended`` step (its reward the
    last counted), and the mask of the steps alive (at or before that step)."""
    T, N = reward.shape
    first = np.where(ended.any(0), np.argmax(ended, 0), T)      # T: never ended
    alive = np.arange(T)[:, None] <= np.minimum(first, T - 1)[None, :]
    G = np.zeros((T, N))
    g = np.zeros(N)
    for t in range(T - 1, -1, -1):
        g = np.where(alive[t], reward[t] + gamma * g * (t < first), 0.0)
        G[t] = g
    return G, alive


def split_by_stance(rec: dict, ended: np.ndarray, dt: float, gamma: float, horizon_s: float) -> dict:
    """Per window and stance: steps, share of the window's steps, mean reward and terms per step, falls per
    second and the mean G_t where ``horizon_s`` of the trial is left (the steps of each trial's first life)."""
    T = rec["reward"].shape[0]
    G, alive = discounted_returns(rec["reward"], ended, gamma)
    left_ok = (np.arange(T)[:, None] <= T - 1 - int(round(horizon_s / dt)))
    window = violation_window(rec["phase"].ravel()).reshape(rec["phase"].shape)
    terms = [k for k in rec if k.startswith("term/")]
    out = {}
    for wname, _, _ in VIOLATION_WINDOWS:
        in_w = alive & (window == wname)
        total = int(in_w.sum())
        out[wname] = {}
        for sname, lo, hi in STANCES:
            m = in_w & (rec["feet_on_deck"] >= lo) & (rec["feet_on_deck"] <= hi)
            n = int(m.sum())
            g = m & left_ok
            row = {"steps": n, "share": n / total if total else None,
                   "reward": float(rec["reward"][m].mean()) if n else None,
                   "falls_per_s": float(ended[m].sum() / (n * dt)) if n else None,
                   "G": float(G[g].mean()) if g.any() else None, "G_steps": int(g.sum())}
            row["terms"] = {k[5:]: float(rec[k][m].mean()) for k in terms} if n else {}
            out[wname][sname] = row
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trial_args(p, trials=5, domain="train")
    p.add_argument("--horizon_s", type=float, default=3.0, help="G_t only where this much of the trial is left")
    p.add_argument("--stochastic", action="store_true",
                   help="act as in training: the policy's mean plus its std times noise (evaluate.py --stochastic)")
    p.add_argument("--terms", type=int, default=6, help="terms printed per row (largest |difference| first)")
    a = p.parse_args(argv)
    try:
        ckpt, ev = trial_evaluation(a)
        if not a.horizon_s < a.duration_s:
            raise ValueError(f"--horizon_s ({a.horizon_s}) must be below --duration_s ({a.duration_s})")
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"reward_by_stance.py: error: {e}", file=sys.stderr)
        return 2
    recorders, ended = [], []

    def wrap(policy, env):
        recorders.append(RewardRecorder(env))
        return policy

    def hook(env, t):
        ended.append(env.terminated.copy())

    n = len(ev.commands) * a.trials
    run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, n, a.duration_s, hook=hook, wrap_policy=wrap,
               stochastic=a.stochastic, noise_seed=a.seed)
    rec = recorders[0].arrays()
    ended = np.stack(ended)
    dt = ev.cfg.sim.dt * ev.cfg.sim.substeps
    gamma = float(ev.cfg.runner.algorithm.gamma)
    table = split_by_stance(rec, ended, dt, gamma, a.horizon_s)
    print(f"{'window':>8s} {'deck':>4s} {'share':>6s} {'r/step':>8s} {'falls/s':>8s} {'G':>8s}  terms (mean per step)")
    for wname, rows in table.items():
        ref = rows["0-1"]["terms"] if rows["0-1"]["steps"] else {}
        for sname, row in rows.items():
            if not row["steps"]:
                print(f"{wname:>8s} {sname:>4s} {'-':>6s}")
                continue
            order = sorted(row["terms"], key=lambda k: -abs(row["terms"][k] - ref.get(k, 0.0)))[:a.terms]
            g = f"{row['G']:8.3f}" if row["G"] is not None else f"{'-':>8s}"
            print(f"{wname:>8s} {sname:>4s} {row['share']:6.3f} {row['reward']:8.4f} {row['falls_per_s']:8.4f} {g}  "
                  + " ".join(f"{k} {row['terms'][k]:+.4f}" for k in order))
    print(json.dumps({"checkpoint": os.path.abspath(ckpt), "trials": int(n), "domain": a.domain, "seed": a.seed,
                      "overrides": list(a.overrides), "stochastic": a.stochastic, "gamma": gamma, "dt": dt, "horizon_s": a.horizon_s,
                      "first_lives_ended": int(ended.any(0).sum()), "windows": table}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
