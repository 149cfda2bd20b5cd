"""The paper's command-tracking protocol (Sec. V-B, Fig. 6), as a library.

For every command c = (c_v, c_omega), ``trials`` environments ride it side by side in one
``SkateEnv``: intrinsic parameters from Table I's testing column, T_phi fixed (10 s), the clock
starting at phi_0 = pi with the board at rest (so each trial pushes off first, then carves), a
random body perturbation every 4 s, the command held for the whole trial (40 s).

Per trial (``TrialAccumulator``):

  error    |c_v - v^S_D,x| over its PUSHING steps and |c_omega - omega^S_D,z| over its CARVING
           steps, averaged over those steps (the paper's error term, time-averaged);
  violation  the robot overturned, strayed more than 0.5 m from the board, the board flipped or the
           simulation blew up (the env's terminations; the trunk-contact termination is off here,
           so a trial continues whatever touches the deck); the trial's metrics stop there.

Per command (``command_records``): the error is the mean over its trials *without* violation
(the paper's rule); the behaviour statistics (speed, yaw rate, feet, distance, cycles) are means
over all its trials, each up to its violation.  ``area(records, 0.3)`` is the share of commands
with error < 0.3 and no violation in any trial (Fig. 6, right).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from papl.config import Config, apply_overrides, set_by_path
from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window  # noqa: F401
from papl.envs.robot import LEFT_FEET, RIGHT_FEET
from papl.envs.skate_env import CARVING, PUSHING
from papl.tasks import get_task_config, split_run_config

VIOLATION_CAUSES = ("overturn", "off_board", "board_flip", "blowup")
# the phase windows a violation is counted in: papl/envs/phase_windows.py (re-exported here)


@dataclass
class Protocol:
    """The evaluation settings; the defaults are the paper's Sec. V-B."""
    trials: int = 10                    # environments per command, each its own x_int draw
    duration_s: float = 40.0            # s of riding per trial
    phase_period: float = 10.0          # T_phi, s
    perturb_every_s: float = 4.0        # s between random body perturbations (0: none)
    domain: str = "test"                # Table I column of x_int: test | train | nominal
    seed: int = 0
    phase0: float = math.pi             # phi at t = 0 (pi: TRANSITION just before PUSHING)
    hold_phase: float | None = None     # hold the clock at this phase for the whole trial
    board_speed: float = 0.0            # m/s, board and robot roll forward at t = 0
    stochastic: bool = False            # act with the policy's exploration noise (its mean plus std * N(0, 1)),
                                        # as in training; a diagnostic, the paper's protocol uses the mean
    overrides: list = field(default_factory=list)    # KEY=VALUE config overrides, applied last

    def __post_init__(self):
        if self.trials < 1:
            raise ValueError(f"trials must be >= 1, got {self.trials}")
        if not self.duration_s > 0 or not self.phase_period > 0:
            raise ValueError("duration_s and phase_period must be > 0")
        if self.perturb_every_s < 0:
            raise ValueError("perturb_every_s must be >= 0")
        if self.domain not in ("test", "train", "nominal"):
            raise ValueError(f"domain must be test, train or nominal, got {self.domain!r}")


def protocol_config(saved: dict, task: str | None, protocol: Protocol) -> tuple[str, Config]:
    """The task config a checkpoint was trained with (``saved``: its config.yaml), set to the protocol.

    ``task`` overrides the stored task; then the stored config is not used (it belongs to another
    task) and the task's own defaults are.  Training aids are switched back to the paper's task:
    the bushing stiffness scale is 1 whatever training used, and x_int is drawn from the protocol's column."""
    stored, saved = split_run_config(saved)
    task = task or stored or "papl"
    cfg = get_task_config(task, saved if task == stored else None)
    from papl.envs.registry import env_class
    if not env_class(cfg).with_board:
        raise ValueError(f"task {task} has no skateboard: the riding protocol does not apply "
                         f"(for go1_walk: scripts/play.py --command v_x,v_y,omega_z)")
    p = protocol
    phi0 = p.hold_phase if p.hold_phase is not None else p.phase0
    for key, value in [
        ("env.num_workers", 0),
        ("env.seed", int(p.seed)),
        ("env.episode_length_s", float(p.duration_s) + 1.0),           # no time-out inside a trial
        ("env.init_phase", [float(phi0), float(phi0)]),
        ("env.phase_rate", 1.0),                                        # the running clock (hold_phase: held)
        ("env.board_start_speed", [float(p.board_speed), float(p.board_speed)]),
        ("env.pushing_start.enabled", False),                           # rho_0 of the paper, whatever
        ("env.transition_start.enabled", False),                        # start training used
        ("env.snapshot_start.enabled", False),
        ("phase.period_range", [float(p.phase_period), float(p.phase_period)]),
        ("commands.curriculum.enabled", False),
        ("commands.resampling_time_s", float(p.duration_s) + 10.0),     # commands held fixed
        ("domain_rand.mode", p.domain),
        ("domain_rand.bushing_kp_scale", 1.0),                          # the paper's bushing
        ("domain_rand.bushing_curriculum.enabled", False),
        ("domain_rand.test_share", 0.0),                                # the column asked for
        ("domain_rand.test_curriculum.enabled", False),
        ("domain_rand.failure_replay.enabled", False),
        ("domain_rand.draw_ranges", {}),                                # Table I's columns, every parameter
        ("domain_rand.draw_ranges_share", 1.0),                         # an override's draw_ranges: every trial
        ("domain_rand.push_interval_s", float(p.perturb_every_s) if p.perturb_every_s > 0 else 1e9),
        ("domain_rand.push_deck_speed", 0.0),                           # body perturbations only
        ("termination.trunk_contact", False),
    ]:
        set_by_path(cfg, key, value)
    apply_overrides(cfg, list(p.overrides))
    return task, cfg


def check_commands(commands: np.ndarray, cfg: Config) -> np.ndarray:
    """(M, 2) commands inside the task's ranges, or a ValueError naming the first outside."""
    c = np.asarray(commands, float)
    if c.ndim != 2 or c.shape[1] != 2 or len(c) == 0:
        raise ValueError(f"commands must be a non-empty list of (c_v, c_omega) pairs, got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError("commands must be finite numbers")
    (v0, v1), (w0, w1) = cfg.commands.lin_vel_x, cfg.commands.ang_vel_yaw
    tol = 1e-9
    bad = (c[:, 0] < v0 - tol) | (c[:, 0] > v1 + tol) | (c[:, 1] < w0 - tol) | (c[:, 1] > w1 + tol)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"command ({c[i, 0]}, {c[i, 1]}) is outside the task's ranges "
                         f"c_v in [{v0}, {v1}], c_omega in [{w0}, {w1}]")
    return c


def parse_commands(text: str) -> np.ndarray:
    """``"0.5,0.3;1.0,-0.3"`` -> [[0.5, 0.3], [1.0, -0.3]]; a malformed string is a ValueError."""
    out = []
    for part in text.split(";"):
        part = part.strip()
        if not part:
            continue
        items = part.split(",")
        if len(items) != 2:
            raise ValueError(f"--commands: {part!r} is not 'c_v,c_omega'")
        try:
            out.append([float(items[0]), float(items[1])])
        except ValueError:
            raise ValueError(f"--commands: {part!r} is not two numbers") from None
    if not out:
        raise ValueError("--commands is empty")
    return np.array(out)


def grid_commands(spec: str, cfg: Config) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``full`` (step 0.05 x 0.05), ``coarse`` (0.25 x 0.1) or a number (the step of both) over the
    task's command ranges.  Returns (commands (M, 2), c_v values, c_omega values); c_v is the slow axis."""
    if spec == "full":
        sv, sw = 0.05, 0.05
    elif spec == "coarse":
        sv, sw = 0.25, 0.1
    else:
        try:
            sv = sw = float(spec)
        except ValueError:
            raise ValueError(f"--grid must be full, coarse or a step size, got {spec!r}") from None
        if not sv > 0:
            raise ValueError(f"--grid step must be > 0, got {spec!r}")
    (v0, v1), (w0, w1) = cfg.commands.lin_vel_x, cfg.commands.ang_vel_yaw
    vs = np.round(np.arange(v0, v1 + 1e-9, sv), 6)
    ws = np.round(np.arange(w0, w1 + 1e-9, sw), 6)
    cv, cw = np.meshgrid(vs, ws, indexing="ij")
    return np.stack([cv.ravel(), cw.ravel()], 1), vs, ws


class TrialAccumulator:
    """Per-trial sums over one batch of trials, fed one policy step at a time (vectorised)."""

    def __init__(self, commands: np.ndarray, dt: float, board_xy: np.ndarray | None = None):
        """``board_xy``: the boards' (N, 2) start positions, the origin of the path length."""
        n = len(commands)
        self.commands, self.dt, self.n = np.asarray(commands, float), float(dt), n
        z = lambda: np.zeros(n)  # noqa: E731
        self.n_push, self.n_carve, self.err_v, self.err_w = z(), z(), z(), z()
        self.speed_push, self.yaw_carve, self.feet_deck_carve, self.right_deck_push = z(), z(), z(), z()
        self.speed_carve = z()
        # the mount (Sec. IV-A's TRANSITION from PUSHING to CARVING): the deck's speed as a PUSHING segment
        # ends and as the next CARVING segment starts, summed over the trial's mounts
        self.mount_v_in, self.mount_v_out, self.n_mount_in, self.n_mount_out = z(), z(), z(), z()
        self.n_mounted = z()                                             # of them, all four feet on the deck
        # each mount as an event (scripts/trace_ride.py): the last push's end before a CARVING start
        self.mount_events: list = []
        self._push_end_step, self._push_end_v = np.full(n, -1), z()
        self.left_ground_push, self.distance = z(), z()
        # a calf touching the board (SkateWorld.calf_board, session 25): steps of PUSHING and CARVING with one
        self.calf_push, self.calf_carve, self._calf_seen = z(), z(), False
        self.cycles, self.cycles_ridden = np.zeros(n, int), np.zeros(n, int)
        self.alive = np.ones(n, bool)
        self.violation_step = np.full(n, -1)
        self.violation_cause = np.array([""] * n, dtype=object)
        self.violation_phase = np.full(n, np.nan)
        self.steps = 0
        # cycle state: the last step's mode, whether a PUSHING segment ended since the last cycle,
        # and the running statistics of the current segments
        self._prev_mode, self._prev_v = np.full(n, -1), z()
        self._pushed, self._push_ok = np.zeros(n, bool), np.zeros(n, bool)
        self._seg_n, self._seg_left, self._seg_feet = z(), z(), z()
        self._prev_xy = None if board_xy is None else np.array(board_xy, float)

    def update(self, mode, deck_vel_x, deck_yaw_rate, foot_on_deck, foot_on_ground, board_xy, live=None,
               calf_board=None):
        """One step.  ``live``: trials whose state this step is still part of the trial (after the
        step, not violated); the others are ignored from here on.  ``calf_board`` (N, 4): which calves touch
        the board (without it the calf shares are NaN)."""
        live = self.alive.copy() if live is None else (np.asarray(live, bool) & self.alive)
        c = self.commands
        push, carve = (mode == PUSHING) & live, (mode == CARVING) & live
        self.n_push += push; self.n_carve += carve
        self.err_v += np.abs(c[:, 0] - deck_vel_x) * push
        self.err_w += np.abs(c[:, 1] - deck_yaw_rate) * carve
        self.speed_push += deck_vel_x * push
        self.yaw_carve += deck_yaw_rate * carve
        self.speed_carve += deck_vel_x * carve                        # Eq. 1: the turn CARVING can make grows with it
        on_deck = foot_on_deck.sum(1)
        self.feet_deck_carve += on_deck * carve
        self.right_deck_push += foot_on_deck[:, RIGHT_FEET].sum(1) * push
        left_ground = foot_on_ground[:, LEFT_FEET].any(1)
        self.left_ground_push += left_ground * push
        if calf_board is not None:
            calf = np.asarray(calf_board, bool).any(1)
            self.calf_push += calf * push; self.calf_carve += calf * carve
            self._calf_seen = True
        if self._prev_xy is not None:
            self.distance += np.linalg.norm(board_xy - self._prev_xy, axis=1) * live
        self._prev_xy = np.array(board_xy, float)
        # cycles: a PUSHING segment, then a CARVING segment, both without violation
        prev = self._prev_mode
        start = live & (mode != prev) & ((mode == PUSHING) | (mode == CARVING))
        end_push = live & (prev == PUSHING) & (mode != PUSHING)
        end_carve = live & (prev == CARVING) & (mode != CARVING)
        seg_mean = lambda x: x / np.maximum(self._seg_n, 1)  # noqa: E731
        self.mount_v_in += self._prev_v * end_push; self.n_mount_in += end_push
        self._push_end_step[end_push] = self.steps - 1; self._push_end_v[end_push] = self._prev_v[end_push]
        start_carve = start & (mode == CARVING) & self._pushed          # a CARVING reached from a push
        self.mount_v_out += deck_vel_x * start_carve; self.n_mount_out += start_carve
        self.n_mounted += start_carve & (on_deck == 4)
        for i in np.nonzero(start_carve)[0]:                            # (a few a trial)
            self.mount_events.append({"trial": int(i), "push_end_step": int(self._push_end_step[i]),
                                      "carving_start_step": self.steps, "speed_push_end": float(self._push_end_v[i]),
                                      "speed_carving_start": float(deck_vel_x[i]), "feet_on_deck": int(on_deck[i])})
        self._push_ok = np.where(end_push, seg_mean(self._seg_left) >= 0.3, self._push_ok)
        self._pushed |= end_push
        done = end_carve & self._pushed
        self.cycles += done
        self.cycles_ridden += done & self._push_ok & (seg_mean(self._seg_feet) >= 3.5)
        self._pushed &= ~done
        for a in (self._seg_n, self._seg_left, self._seg_feet):
            a[start] = 0.0
        self._seg_n += live
        self._seg_left += left_ground * live
        self._seg_feet += on_deck * live
        self._prev_mode = np.where(live, mode, self._prev_mode)
        self._prev_v = np.asarray(deck_vel_x, float).copy()
        self.steps += 1

    def violate(self, mask, causes: dict | None = None, phase=None) -> None:
        """Mark trials violated at this step (only the first violation counts).  ``phase``: each
        trial's clock phase at the step (rad), recorded for the violated ones."""
        new = np.asarray(mask, bool) & self.alive
        if not new.any():
            return
        self.violation_step[new] = self.steps
        if phase is not None:
            self.violation_phase[new] = np.asarray(phase, float)[new]
        for name in VIOLATION_CAUSES:
            if causes is not None and name in causes:
                hit = new & np.asarray(causes[name], bool) & (self.violation_cause == "")
                self.violation_cause[hit] = name
        self.alive &= ~new

    def trial_records(self) -> dict:
        """Per-trial arrays (NaN where a quantity had no step)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            n_both = self.n_push + self.n_carve
            div = lambda a, b: np.where(b > 0, a / np.maximum(b, 1), np.nan)  # noqa: E731
            return {
                "error": div(self.err_v + self.err_w, n_both),
                "error_v": div(self.err_v, self.n_push),
                "error_w": div(self.err_w, self.n_carve),
                "violated": ~self.alive,
                "violation_time_s": np.where(self.alive, np.nan, self.violation_step * self.dt),
                "violation_cause": self.violation_cause.copy(),
                "violation_phase": self.violation_phase.copy(),
                "distance_m": self.distance.copy(),
                "mean_speed_pushing": div(self.speed_push, self.n_push),
                "mean_yaw_rate_carving": div(self.yaw_carve, self.n_carve),
                "mean_speed_carving": div(self.speed_carve, self.n_carve),
                "speed_mount_start": div(self.mount_v_in, self.n_mount_in),
                "speed_mount_end": div(self.mount_v_out, self.n_mount_out),
                "mounted_share": div(self.n_mounted, self.n_mount_out),
                "feet_on_deck_carving": div(self.feet_deck_carve, self.n_carve),
                "right_feet_on_deck_pushing": div(self.right_deck_push, self.n_push),
                "left_feet_ground_pushing": div(self.left_ground_push, self.n_push),
                "calf_board_pushing": div(self.calf_push, self.n_push) if self._calf_seen else np.full(self.n, np.nan),
                "calf_board_carving": div(self.calf_carve, self.n_carve) if self._calf_seen else np.full(self.n, np.nan),
                "cycles": self.cycles.astype(float),
                "cycles_ridden": self.cycles_ridden.astype(float),
                "pushing_s": self.n_push * self.dt,
                "carving_s": self.n_carve * self.dt,
            }


def _nanmean(x) -> float:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    return float(x.mean()) if len(x) else float("nan")


BEHAVIOUR_FIELDS = ("distance_m", "mean_speed_pushing", "mean_yaw_rate_carving", "mean_speed_carving",
                    "speed_mount_start", "speed_mount_end", "mounted_share",
                    "feet_on_deck_carving", "right_feet_on_deck_pushing", "left_feet_ground_pushing", "cycles", "cycles_ridden",
                    "pushing_s", "carving_s", "calf_board_pushing", "calf_board_carving")


def command_records(commands: np.ndarray, trials: dict, num_trials: int) -> list[dict]:
    """One record per command from the per-trial arrays (trial j of command i at row i * num_trials + j)."""
    out = []
    for i, (cv, cw) in enumerate(np.asarray(commands, float)):
        sl = slice(i * num_trials, (i + 1) * num_trials)
        ok = ~trials["violated"][sl]
        rec = {"c_v": float(cv), "c_omega": float(cw), "trials": int(num_trials),
               "violations": int((~ok).sum())}
        for k in ("error", "error_v", "error_w"):
            rec[k] = _nanmean(trials[k][sl][ok])
        for k in BEHAVIOUR_FIELDS:
            rec[k] = _nanmean(trials[k][sl])
        rec["mean_violation_time_s"] = _nanmean(trials["violation_time_s"][sl])
        causes = [c for c in trials["violation_cause"][sl] if c]
        rec["violation_causes"] = {c: causes.count(c) for c in sorted(set(causes))}
        if "violation_phase" in trials:               # where in the cycle the violations happened
            bad = trials["violated"][sl]
            names = violation_window(trials["violation_phase"][sl][bad])
            rec["violation_windows"] = {w: int((names == w).sum()) for w, _, _ in VIOLATION_WINDOWS}
        out.append(rec)
    return out


def area(records: list[dict], threshold: float) -> float:
    """Share of the commands with error < threshold and no violation (Fig. 6, command area)."""
    if not records:
        return float("nan")
    good = [r for r in records if r["violations"] == 0 and np.isfinite(r["error"]) and r["error"] < threshold]
    return len(good) / len(records)


# ---------------------------------------------------------------------- running trials
def run_trials(cfg_dict: dict, checkpoint: str | dict, commands: np.ndarray, first_command: int, num_trials: int,
               hold_phase: float | None, total_trials: int, duration_s: float, device: str = "cpu",
               hook=None, stochastic: bool = False, noise_seed: int = 0, composition: dict | None = None,
               mount_events: list | None = None, wrap_policy=None) -> dict:
    """Ride ``commands`` (rows ``first_command``.. of the whole set) with ``num_trials`` environments
    each, in one SkateEnv.  Trial j of command i is global environment (first_command + i) * num_trials
    + j, so its random stream does not depend on how the commands are batched.  ``stochastic``: the
    actions are the policy's mean plus its std times noise drawn from the trial's own generator
    (seeded by ``noise_seed`` and the global environment), batch-independent too.  ``hook(env, t)``
    (tests) runs after every step.  ``checkpoint`` may be a composition of experts instead, {phase window:
    checkpoint file} (``merge_runner.PhaseExperts``; mean actions only), ``composition`` its keyword
    arguments (``edges``, the windows' ends in units of pi; ``handoff``).  Returns the per-trial arrays of
    ``TrialAccumulator``; ``mount_events``, a list, receives its mount events (steps counted from 0).
    ``wrap_policy(policy, env)`` (probes) returns the policy the trials act with instead."""
    import torch
    from papl.config import _wrap
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import loaded_runner

    torch.set_num_threads(1)
    cfg = _wrap(cfg_dict)
    cmds = np.repeat(np.asarray(commands, float), num_trials, axis=0)
    n = len(cmds)
    set_by_path(cfg, "env.num_envs", int(total_trials))
    ids = first_command * num_trials + np.arange(n)
    env = SkateEnv(cfg, env_ids=ids, device=device)
    try:
        if isinstance(checkpoint, dict):              # experts by phase window (papl/runners/merge_runner.py)
            from papl.runners.merge_runner import PhaseExperts
            teacher = PhaseExperts(env, cfg, checkpoint, device, **(composition or {}))

            def policy(obs):
                window, fresh = teacher.step_inputs(env.phase)
                if fresh is None:
                    return in_blocks(teacher, obs, window)
                return in_blocks(teacher, obs, window, fresh)
        else:
            runner = loaded_runner(env, cfg, checkpoint, device)
            if stochastic:
                policy = NoisyPolicy(runner.alg.get_policy(), noise_seed, ids)
            else:
                mean_policy = runner.get_inference_policy(device)

                def policy(obs):
                    return in_blocks(mean_policy, obs)
        if wrap_policy is not None:
            policy = wrap_policy(policy, env)
        everyone = np.arange(n)
        env.commands[:] = cmds
        if hold_phase is not None:
            env.hold_phase(everyone, hold_phase)
        obs = env.refresh_observations()
        x_int = env.x_int.copy()                          # each trial's Table I draw (raw; a reset redraws it)
        acc = TrialAccumulator(cmds, env.dt, env.state["board_pos"][:, :2])
        steps = int(round(duration_s / env.dt))
        if steps >= env.max_episode_length:
            raise ValueError(f"env.episode_length_s ({cfg.env.episode_length_s} s) must exceed the trial's "
                             f"{duration_s} s")
        for t in range(steps):
            with torch.inference_mode():
                actions = policy(obs)
            phase = env.phase.copy()                      # a violated trial is reset inside step()
            obs, _, _, _ = env.step(actions)
            if hook is not None:
                hook(env, t)
            ended = env.terminated.copy()
            acc.violate(ended, env.term_causes, phase=phase)
            f = env.frames
            acc.update(env.mode, f["deck_vel_S"][:, 0], f["deck_angvel_S"][:, 2], f["foot_on_deck"],
                       f["foot_on_ground"], env.state["board_pos"][:, :2], live=~ended, calf_board=env.world.calf_board)
            env.commands[:] = cmds                        # a reset environment drew a new one
            if not acc.alive.any():                       # every trial of the batch is over
                break
        rec = acc.trial_records()
        if mount_events is not None:
            mount_events.extend(acc.mount_events)
        rec["steps_simulated"] = np.full(n, acc.steps)    # per trial: the batch's simulated steps
        rec["x_int"] = x_int
        return rec
    finally:
        env.close()


POLICY_BLOCK = 16     # rows per policy call in the evaluation (in_blocks)


def in_blocks(fn, obs, *rows, block: int = POLICY_BLOCK):
    """``fn(obs, *rows)`` evaluated on consecutive blocks of exactly ``block`` rows (the last padded by
    repeating its final row, the padding's outputs dropped), joined back in order.  A float32 matmul's
    summation order depends on its batch size, so the same observation gives an action a few ulp apart
    in a batch of 12 and in one of 4; a ride amplifies that, and an evaluation would then depend on how
    its trials are split over processes (``num_workers``).  Fixed-size blocks make every trial's
    actions depend on its own observations only.  ``rows``: numpy arrays with one row per environment
    (e.g. phase windows), split alongside.  ``fn`` returns a tensor or a tuple of tensors."""
    import torch
    n = obs.shape[0]
    pad = (-n) % block

    def padded(x):
        if not pad:
            return x
        if isinstance(x, np.ndarray):
            return np.concatenate([x, np.repeat(x[-1:], pad, axis=0)])
        return torch.cat([x, x[-1:].expand(pad, *x.shape[1:])])

    obs, rows = padded(obs), [padded(r) for r in rows]
    outs = [fn(obs[i:i + block], *(r[i:i + block] for r in rows)) for i in range(0, n + pad, block)]
    if isinstance(outs[0], tuple):
        return tuple(torch.cat(parts)[:n] for parts in zip(*outs))
    return torch.cat(outs)[:n]


class NoisyPolicy:
    """The training-time policy of an rsl-rl actor: mean + std * eps, eps from one numpy generator per
    trial (its global environment id), so that a trial's noise does not depend on its batch."""

    def __init__(self, actor, seed: int, env_ids: np.ndarray):
        self.actor = actor
        self.gens = [np.random.default_rng([int(seed), 0x5EED, int(i)]) for i in env_ids]

    def _mean_std(self, obs):
        self.actor(obs, stochastic_output=True)          # sets the distribution to this observation
        mean = self.actor.output_mean
        return mean, self.actor.output_std.expand_as(mean)  # a per-dimension std, one row per observation

    def __call__(self, obs):
        import torch
        mean, std = in_blocks(self._mean_std, obs)
        # one generator call per trial: an evaluation loop, not the training hot loop
        eps = np.stack([g.standard_normal(mean.shape[1]) for g in self.gens])
        return mean + std * torch.as_tensor(eps, dtype=mean.dtype, device=mean.device)


def _run_chunk(args):
    return args[3], run_trials(*args)      # -> (first_command, per-trial arrays)


def evaluate(cfg: Config, checkpoint: str | dict, commands: np.ndarray, protocol: Protocol, num_workers: int = 0,
             device: str = "cpu", progress=None, composition: dict | None = None) -> dict:
    """All trials of ``commands``; ``num_workers`` > 0 runs batches of commands in that many processes.
    ``composition``: a composition of experts' settings (``run_trials``).  Returns the per-trial arrays of all
    commands, in command order."""
    commands = np.asarray(commands, float)
    m, k = len(commands), max(0, int(num_workers))
    total = m * protocol.trials
    per_chunk = max(1, min(8, math.ceil(m / max(1, 2 * k)))) if k else max(1, min(8, m))
    jobs = [(cfg.to_dict(), checkpoint, commands[i:i + per_chunk], i, protocol.trials, protocol.hold_phase, total,
             protocol.duration_s, device, None, protocol.stochastic, protocol.seed, composition)
            for i in range(0, m, per_chunk)]
    results = {}
    if k == 0:
        for job in jobs:
            first, rec = _run_chunk(job)
            results[first] = rec
            if progress is not None:
                progress(len(job[2]))
    else:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed
        with ProcessPoolExecutor(max_workers=k, mp_context=mp.get_context("spawn")) as pool:
            futs = {pool.submit(_run_chunk, job): len(job[2]) for job in jobs}
            for fut in as_completed(futs):
                first, rec = fut.result()
                results[first] = rec
                if progress is not None:
                    progress(futs[fut])
    keys = next(iter(results.values())).keys()
    return {key: np.concatenate([results[f][key] for f in sorted(results)]) for key in keys}


def summarize(records: list[dict], thresholds=(0.1, 0.2, 0.3, 0.5)) -> dict:
    errs = [r["error"] for r in records]
    return {
        "num_commands": len(records),
        "trials": int(sum(r["trials"] for r in records)),
        "violations": int(sum(r["violations"] for r in records)),
        "mean_error": _nanmean(errs),
        **{f"area_{t}": area(records, t) for t in thresholds},
        "mean_cycles": _nanmean([r["cycles"] for r in records]),
        "mean_cycles_ridden": _nanmean([r["cycles_ridden"] for r in records]),
    }


def protocol_dict(p: Protocol) -> dict:
    return asdict(p)


def jsonable(x):
    """NaN and inf -> None, numpy scalars -> Python numbers, recursively."""
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x

