"""One evaluation, from the command line's arguments to its files: shared by evaluate.py and ablate.py."""
from __future__ import annotations

import csv
import json
import os
import sys
import time

import numpy as np

from papl.eval import plots
from papl.utils.gitinfo import git_commit
from papl.eval.tracking import (Protocol, check_commands, command_records, evaluate, grid_commands, jsonable,
                                parse_commands, protocol_config, protocol_dict, summarize)

CSV_FIELDS = ("c_v", "c_omega", "trials", "violations", "error", "error_v", "error_w", "distance_m",
              "mean_speed_pushing", "mean_yaw_rate_carving", "mean_speed_carving", "speed_mount_start",
              "speed_mount_end", "mounted_share", "feet_on_deck_carving", "right_feet_on_deck_pushing",
              "left_feet_ground_pushing", "cycles", "cycles_ridden", "pushing_s", "carving_s", "mean_violation_time_s",
              "calf_board_pushing", "calf_board_carving")


def add_protocol_args(p) -> None:
    """The protocol's flags (defaults: the paper's Sec. V-B)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--commands", help='"c_v,c_omega;c_v,c_omega;..."')
    g.add_argument("--grid", help="full (0.05 steps, 651 commands), coarse (0.25 x 0.1, 77; the default) or a step")
    p.add_argument("--trials", type=int, default=10, help="trials per command, each its own x_int draw")
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--phase_period", type=float, default=10.0, help="T_phi, s")
    p.add_argument("--perturb_every_s", type=float, default=4.0, help="s between body perturbations (0: none)")
    p.add_argument("--domain", choices=("test", "train", "nominal"), default="test", help="Table I column")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--num_workers", type=int, default=0, help="processes riding batches of commands (0: this one)")
    p.add_argument("--phase0", type=float, default=3.14159265, help="phase at t = 0, rad")
    p.add_argument("--hold_phase", type=float, help="hold the clock at this phase for the whole trial")
    p.add_argument("--board_speed", type=float, default=0.0, help="m/s, board speed at t = 0")
    p.add_argument("--stochastic", action="store_true",
                   help="act with the policy's exploration noise, as in training (a diagnostic: the paper's "
                        "protocol uses the mean action)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override, applied last")


ISSUE_COMMANDS = "0.5,-0.3;0.5,0.0;0.5,0.3;1.0,-0.3;1.0,0.0;1.0,0.3"      # issue 11's six: c_v x c_omega


def add_trial_args(p, trials: int = 10, domain: str = "test", checkpoint_required: bool = True) -> None:
    """The flags of the diagnostics that ride the protocol's trials in one process (trace_falls.py,
    reward_by_stance.py, probe_restitution.py): a checkpoint, the commands, the trials, the Table I column,
    the seed, overrides."""
    p.add_argument("--checkpoint", required=checkpoint_required, help="a model_N.pt, a run folder or a shipped policy folder")
    p.add_argument("--commands", default=ISSUE_COMMANDS, help='"c_v,c_omega;c_v,c_omega;..."')
    p.add_argument("--trials", type=int, default=trials, help="trials per command")
    p.add_argument("--duration_s", type=float, default=40.0)
    p.add_argument("--domain", default=domain, choices=("test", "train", "nominal"))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="config overrides applied after the protocol's (evaluate.py --set)")


def trial_evaluation(a) -> tuple[str, "Evaluation"]:
    """The checkpoint file and its Evaluation from ``add_trial_args``' flags (raises ValueError, ConfigError,
    CheckpointError or FileNotFoundError on bad input)."""
    from papl.runners.papl_runner import resolve_policy
    ckpt, saved = resolve_policy(a.checkpoint)
    protocol = Protocol(trials=a.trials, duration_s=a.duration_s, domain=a.domain, seed=a.seed,
                        overrides=list(a.overrides))
    return ckpt, Evaluation(ckpt, saved, None, protocol, a.commands, None)


def protocol_from_args(a) -> Protocol:
    if a.num_workers < 0:
        raise ValueError("--num_workers must be >= 0")
    return Protocol(trials=a.trials, duration_s=a.duration_s, phase_period=a.phase_period,
                    perturb_every_s=a.perturb_every_s, domain=a.domain, seed=a.seed, phase0=a.phase0,
                    hold_phase=a.hold_phase, board_speed=a.board_speed,
                    stochastic=bool(a.stochastic), overrides=list(a.set))


class Evaluation:
    """A checkpoint set to a protocol, checked (config, commands, networks) before any trial runs."""

    def __init__(self, ckpt: str, saved: dict, task: str | None, protocol: Protocol, commands: str | None,
                 grid: str | None, experts: dict | None = None, edges=None, handoff: str | None = None):
        """``experts``: {phase window: checkpoint file} rides the composition of experts by phase window
        (papl/runners/merge_runner.py) in ``ckpt``'s config instead of ``ckpt``'s own policy; ``edges``:
        its windows' ends (units of pi; default the paper's windows); ``handoff``: the a_{t-1} an expert
        sees when it takes over (``PhaseExperts``; default "shared")."""
        from papl.runners.merge_runner import DEFAULT_EDGES, HANDOFFS, all_members, parse_edges
        self.ckpt, self.protocol, self.experts = ckpt, protocol, experts
        for flag, v in (("--windows", edges), ("--handoff", handoff)):
            if v is not None and not experts:
                raise ValueError(f"{flag} sets how a composition of experts rides: it needs --expert")
        if handoff is not None and handoff not in HANDOFFS:
            raise ValueError(f"unknown hand-off {handoff!r}; one of {list(HANDOFFS)}")
        self.composition = {"edges": DEFAULT_EDGES if edges is None else parse_edges(edges),
                            "handoff": handoff or "shared"} if experts else None
        if experts and protocol.stochastic:
            raise ValueError("--stochastic needs one policy: a composition of experts acts with their mean actions")
        self.task, self.cfg = protocol_config(saved, task, protocol)
        self.v_values = self.w_values = None
        if commands:
            c = parse_commands(commands)
            self.grid = None
        else:
            self.grid = grid or "coarse"
            c, self.v_values, self.w_values = grid_commands(self.grid, self.cfg)
        self.commands = check_commands(c, self.cfg)
        for path in all_members((experts or {}).values()) or [ckpt]:
            check_loadable(self.cfg, path)

    def run(self, out: str, num_workers: int = 0, device: str = "cpu", label: str | None = None,
            save_trials: bool = False) -> tuple[dict, list]:
        """``save_trials``: also write ``trials.npz``, every trial's arrays (``TrialAccumulator.trial_records``,
        its command and its raw Table I draw ``x_int``; scripts/x_int_violations.py reads it)."""
        from tqdm import tqdm
        os.makedirs(out, exist_ok=True)
        p = self.protocol
        steps_per_trial = int(round(p.duration_s / (self.cfg.sim.dt * self.cfg.sim.substeps)))
        bar = tqdm(total=len(self.commands), unit="cmd", desc=label or "evaluate", file=sys.stderr)
        t0 = time.monotonic()
        trials = evaluate(self.cfg, self.experts or self.ckpt, self.commands, p, num_workers=num_workers, device=device,
                          progress=bar.update, composition=self.composition)
        bar.close()
        wall = time.monotonic() - t0
        records = command_records(self.commands, trials, p.trials)
        total_steps = len(self.commands) * p.trials * steps_per_trial
        simulated = int(trials["steps_simulated"].sum())       # batches stop once all their trials violated
        summary = {**summarize(records), "checkpoint": os.path.abspath(self.ckpt), "task": self.task,
                   "git_commit": git_commit(), "protocol": protocol_dict(p), "grid": self.grid,
                   "num_workers": num_workers, "wall_time_s": round(wall, 1), "env_steps": total_steps,
                   "env_steps_simulated": simulated, "env_steps_per_s": round(simulated / max(wall, 1e-9), 1),
                   "out": os.path.abspath(out)}
        if self.experts:
            from papl.runners.merge_runner import ENSEMBLE_SEPARATOR, expert_members
            summary["experts"] = {w: ENSEMBLE_SEPARATOR.join(os.path.abspath(m) for m in expert_members(c))
                                  for w, c in self.experts.items()}
            summary["window_edges"] = list(self.composition["edges"])
            summary["handoff"] = self.composition["handoff"]
        write_outputs(out, summary, records, self.v_values, self.w_values, label or self.task)
        if save_trials:
            write_trials(os.path.join(out, "trials.npz"), trials, self.commands, p.trials, self.cfg)
        return summary, records


def write_trials(path: str, trials: dict, commands, num_trials: int, cfg) -> None:
    """Every trial's arrays, its command (``command``, (N, 2)), its raw x_int draw (``x_int``, (N, 35)), the
    Table I layout (``x_int_names``: one name per column) and the column's ranges (``train_low`` ..)."""
    from papl.envs.domain_rand import X_INT_NAMES, DomainRandomizer
    d = DomainRandomizer(cfg.domain_rand.params.to_dict(), "test")
    names = list(X_INT_NAMES)
    arrays = {k: (v.astype(str) if v.dtype == object else v) for k, v in trials.items()}
    np.savez(path, command=np.repeat(np.asarray(commands, float), num_trials, axis=0), x_int_names=np.array(names),
             train_low=d.train_low, train_high=d.train_high, test_low=d.test_low, test_high=d.test_high, **arrays)


def write_outputs(out: str, summary: dict, records: list, v_values, w_values, label: str) -> None:
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(jsonable({**summary, "commands": records}), fh, indent=1)
    with open(os.path.join(out, "commands.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_FIELDS + ("violation_causes", "violation_windows"))
        for r in records:
            w.writerow([("" if (isinstance(r[k], float) and not np.isfinite(r[k])) else r[k]) for k in CSV_FIELDS]
                       + [";".join(f"{c}:{n}" for c, n in r["violation_causes"].items()),
                          ";".join(f"{c}:{n}" for c, n in r.get("violation_windows", {}).items() if n)])
    plots.heatmap(records, os.path.join(out, "heatmap.png"), f"{label}: tracking error, red = violation",
                  v_values, w_values)
    plots.command_area_plot({label: records}, os.path.join(out, "command_area.png"), label)


def check_loadable(cfg, ckpt: str) -> None:
    """Build a one-environment SkateEnv and load the checkpoint into the task's networks
    (a ``CheckpointError`` naming the mismatch, before hundreds of trials start)."""
    import copy
    from papl.config import _wrap, set_by_path
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import loaded_runner
    c = _wrap(copy.deepcopy(cfg.to_dict()))
    set_by_path(c, "env.num_envs", 1)
    env = SkateEnv(c)
    try:
        loaded_runner(env, c, ckpt)
    finally:
        env.close()
