#!/usr/bin/env python
"""Ship a checkpoint as a policy folder of the repository: resources/policies/<name>/.

  python scripts/ship_policy.py --checkpoint logs/papl/<run>/model_1200.pt --name papl_wip \\
      --command "python scripts/train.py --task papl ..." --command "python scripts/train.py --resume ..."

Writes model.pt (the full checkpoint: loadable by play.py --policy, evaluate.py --checkpoint and
train.py --resume_from; --no_optimizer drops the optimizer state), policy.pt (TorchScript, checked
against the checkpoint by play.py's export), config.yaml (the config it trained with, with its
task) and training.json (the commands, iterations, environment steps and wall-clock read from the
run folders' tensorboard events, the machine, the git commit).  --runs names every run folder of
the policy's history (oldest first) when it was resumed across runs; default: the checkpoint's.
A folder that exists is replaced.
"""
import argparse
import json
import os
import platform
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def run_budget(run_dir: str, last: int | None = None) -> dict:
    """Iterations, environment steps and wall-clock of one run folder up to iteration ``last`` (the
    shipped one, or where the next run of the history resumed), from its events and config."""
    import yaml
    from papl.utils.tb_events import load_scalars
    s = load_scalars(run_dir, wall_time=True)
    cfg = yaml.safe_load(open(os.path.join(run_dir, "config.yaml")))
    steps_per_it = int(cfg["env"]["num_envs"]) * int(cfg["runner"]["num_steps_per_env"]) * int(cfg.get("world_size", 1))
    ev = [e for e in s.get(iteration_tag(s), []) if last is None or e[0] <= last]
    its = [e[0] for e in ev]
    walls = [e[2] for e in ev]
    n = (max(its) - min(its) + 1) if its else 0
    git = open(os.path.join(run_dir, "git.txt")).read().strip() if os.path.isfile(os.path.join(run_dir, "git.txt")) else ""
    return {"run": os.path.relpath(run_dir, ROOT), "iterations": [min(its), max(its)] if its else None,
            "num_iterations": n, "env_steps": n * steps_per_it,
            "wall_clock_s": round(max(walls) - min(walls), 1) if walls else None,
            "num_envs": int(cfg["env"]["num_envs"]), "git": git.splitlines()[0] if git else None}


def iteration_tag(scalars: dict) -> str:
    """The tag logged once per iteration: PPO's value loss, or a merge's (merge_experts.py) BC loss."""
    return "Loss/value" if "Loss/value" in scalars or "Loss/bc" not in scalars else "Loss/bc"


def first_iteration(run_dir: str) -> int:
    from papl.utils.tb_events import load_scalars
    s = load_scalars(run_dir)
    return min(e[0] for e in s[iteration_tag(s)])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a model_N.pt (its folder's config.yaml is shipped)")
    p.add_argument("--name", required=True, help="folder name under resources/policies/")
    p.add_argument("--runs", nargs="*", help="every run folder of the policy's history, oldest first")
    p.add_argument("--history", help="the training.json of the policy this one continues (an earlier shipped "
                                     "folder): its runs and commands come first")
    p.add_argument("--command", action="append", default=[], help="a command that trained it (repeat, in order)")
    p.add_argument("--notes", default="", help="what the policy does, in a sentence")
    p.add_argument("--no_optimizer", action="store_true", help="drop the optimizer state (a smaller file)")
    p.add_argument("--dest", default=os.path.join(ROOT, "resources", "policies"))
    a = p.parse_args(argv)
    import torch
    import yaml
    if not os.path.isfile(a.checkpoint):
        sys.exit(f"error: checkpoint not found: {a.checkpoint}")
    run_dir = os.path.dirname(os.path.abspath(a.checkpoint))
    cfg_path = os.path.join(run_dir, "config.yaml")
    if not os.path.isfile(cfg_path):
        sys.exit(f"error: {cfg_path} not found: a shipped policy needs the config it trained with")
    cfg = yaml.safe_load(open(cfg_path))
    out = os.path.join(a.dest, a.name)
    tmp = out + ".tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    ck = torch.load(a.checkpoint, weights_only=False, map_location="cpu")
    if a.no_optimizer:
        ck.pop("optimizer_state_dict", None)
    torch.save(ck, os.path.join(tmp, "model.pt"))
    with open(os.path.join(tmp, "config.yaml"), "w") as fh:
        yaml.safe_dump(cfg, fh, sort_keys=False)
    # the TorchScript export, checked against the checkpoint, by play.py itself
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "play.py"), "--policy", tmp, "--steps", "0",
                        "--num_envs", "1"] + (["--student"] if ck.get("kind") == "papl_student" else []),
                       capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        sys.exit(f"error: export failed:\n{r.stderr[-2000:]}")
    exported = json.loads(r.stdout.strip().splitlines()[-1])
    shutil.move(exported["exported"], os.path.join(tmp, os.path.basename(exported["exported"])))
    shutil.rmtree(os.path.join(tmp, "exported"), ignore_errors=True)
    earlier = json.load(open(a.history)) if a.history else {"runs": [], "commands": []}
    runs = [os.path.abspath(x) for x in (a.runs or [run_dir])]
    caps = [first_iteration(nxt) - 1 for nxt in runs[1:]] + [int(ck.get("iter", 10**9))]
    budgets = earlier["runs"] + [run_budget(x, cap) for x, cap in zip(runs, caps)]
    a.command = earlier["commands"] + a.command
    from papl.utils.gitinfo import git_commit
    commit = git_commit()
    info = {"name": a.name, "task": cfg.get("task"), "iteration": int(ck.get("iter", -1)),
            "source_checkpoint": os.path.relpath(os.path.abspath(a.checkpoint), ROOT), "commands": a.command,
            "runs": budgets, "env_steps_total": int(sum(b["env_steps"] for b in budgets)),
            "wall_clock_s_total": round(sum(b["wall_clock_s"] or 0 for b in budgets), 1),
            "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                        "cpus": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__},
            "git_commit_shipped_from": commit, "optimizer_state": "optimizer_state_dict" in ck,
            "export_max_abs_diff": exported["export_max_abs_diff"], "notes": a.notes}
    with open(os.path.join(tmp, "training.json"), "w") as fh:
        json.dump(info, fh, indent=1)
    shutil.rmtree(out, ignore_errors=True)
    os.replace(tmp, out)
    print(json.dumps({"shipped": os.path.relpath(out, ROOT), "files": sorted(os.listdir(out)),
                      "env_steps_total": info["env_steps_total"], "iteration": info["iteration"]}))


if __name__ == "__main__":
    main()
