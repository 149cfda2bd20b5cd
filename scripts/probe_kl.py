"""How far one Adam-like step moves the policy: the KL divergence (to the policy that collected a
rollout) after a sign step of size ``--lr`` on each parameter tensor alone and on all of them.

Adam's first step is lr * sign(gradient); rsl-rl's adaptive schedule divides the rate whenever the
KL exceeds 2 x desired_kl.  This shows which layers spend the KL budget (docs/RESULTS.md, session 5):

  python scripts/probe_kl.py --task go1_walk --num_envs 32
  python scripts/probe_kl.py --task go1_walk --num_envs 512

Prints one JSON line: the per-tensor and total KL, and the rollout's observation spread.
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="go1_walk")
    p.add_argument("--num_envs", type=int, default=32)
    p.add_argument("--steps", type=int, default=24, help="rollout length per environment")
    p.add_argument("--lr", type=float, default=1e-3, help="size of the sign step")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    import torch
    from papl.config import apply_overrides, set_by_path
    from papl.envs.workers import make_env
    from papl.runners.collector import RolloutCollector
    from papl.runners.papl_runner import quiet_runner
    from papl.tasks import get_task_config, train_cfg
    cfg = get_task_config(a.task)
    set_by_path(cfg, "env.num_envs", a.num_envs)
    set_by_path(cfg, "env.seed", a.seed)
    set_by_path(cfg, "runner.num_steps_per_env", a.steps)
    apply_overrides(cfg, a.set)
    torch.manual_seed(a.seed)
    env = make_env(cfg, 0)
    runner = quiet_runner(env, train_cfg(cfg))
    alg, actor = runner.alg, runner.alg.actor
    runner.logger.init_logging_writer()
    col = RolloutCollector(alg, env, a.steps, runner.logger, True, threaded=False)
    col.sync(alg)
    col.collect(env.get_observations())
    col.swap_storage(alg)
    batch = next(alg.storage.mini_batch_generator(1, 1))          # the whole rollout
    start = copy.deepcopy(actor.state_dict())

    def kl_after(selected: str) -> float:
        actor.load_state_dict(start)
        actor.zero_grad()
        actor(batch.observations, stochastic_output=True)
        ratio = torch.exp(actor.get_output_log_prob(batch.actions) - batch.old_actions_log_prob.squeeze())
        (-(batch.advantages.squeeze() * ratio).mean()).backward()   # PPO's surrogate at ratio 1
        with torch.no_grad():
            for name, prm in actor.named_parameters():
                if selected in ("all", name) and prm.grad is not None:
                    prm -= a.lr * torch.sign(prm.grad)
            actor(batch.observations, stochastic_output=True)
            kl = actor.get_kl_divergence(batch.old_distribution_params, actor.output_distribution_params)
        return float(kl.mean())

    names = [n for n, _ in actor.named_parameters()]
    out = {"task": a.task, "num_envs": a.num_envs, "samples": int(batch.actions.shape[0]), "lr": a.lr,
           "kl": {n: kl_after(n) for n in names + ["all"]},
           "obs_std": {g: [round(float(v), 3) for v in batch.observations[g].std(0)]
                       for g in batch.observations.keys()}}
    actor.load_state_dict(start)
    env.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
