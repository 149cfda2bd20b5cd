"""A scripted carving controller (no learning): ride in the crouch q0 and shift the body's
weight sideways so that the deck rolls toward the roll that the commanded yaw rate needs.

It checks that the environment's frames and signs make carving learnable: a rider that leans
the right way turns the board the commanded way (tests/test_scripted.py).  It reads privileged
state (deck roll and its rate, board speed): a test fixture, not a deployable policy.

Physics (docs/physics.md): a rider rigid on the deck rolls with it, and its gravity moment
about the roll axis (m g h ~ 33 N m/rad) about cancels the bushing (k_b ~ 32 N m/rad): left
alone the deck tips over within about a second.  The rider stands u to the left of its feet
(hip abduction by leg IK, leg lengths kept); that moves its weight left and rolls the deck
left.  u = k_p (psi - psi*) + k_d psi_dot, clipped at ``max_shift``.
Measured: with these gains the loop is a limit cycle that saturates the shift (the joint PD
and the 50 Hz policy delay the lean), so the deck over-rolls and the board turns about twice
the commanded rate, in the commanded direction.  A rider that kept its trunk level over the
roll axis (legs taking up the tilt) was worse: extending the downhill legs pushes that side
further down.
"""
from __future__ import annotations

import numpy as np
import torch

from papl.assets.build_urdf import LEGS
from papl.envs.references import FOOT_ON_DECK_Z, FOOT_ON_GROUND_Z, hip_targets, mode_references, stroke_targets
from papl.envs.robot import posture, postures
from papl.envs.skateboard import roll_for_yaw_rate   # noqa: F401  (re-exported: tests, the carver)


class ScriptedCarver:
    def __init__(self, env, k_p: float = 0.3, k_d: float = 0.03, max_shift: float = 0.05):
        self.env, self.k_p, self.k_d, self.max_shift = env, k_p, k_d, max_shift
        c = env.cfg.robot.crouch
        self.h, self.inset = c.hip_to_foot, c.foot_inset

    def act(self) -> torch.Tensor:
        e, w = self.env, self.env.world
        psi, psid = w.board_q[:, 0], w.board_qd[:, 0]
        target = roll_for_yaw_rate(e.commands[:, 1], e.frames["board_vel_S"][:, 0], w.gamma1, w.gamma2)
        u = np.clip(self.k_p * (psi - target) + self.k_d * psid, -self.max_shift, self.max_shift)
        actions = np.zeros((e.num_envs, 12))
        for k in range(e.num_envs):
            # body u to the left of its feet: left feet come u closer, right feet go u further out
            feet = {leg: (0.0, -self.inset + (-u[k] if leg[1] == "L" else u[k]), self.h) for leg in LEGS}
            actions[k] = (posture(feet) - e.q0) / e.cfg.robot.action_scale
        return torch.as_tensor(actions, dtype=torch.float32)


def held_clock_env(phase: float, num_envs: int, seed: int, domain: str, env: dict | None = None,
                   domain_rand: dict | None = None, rewards: dict | None = None, period: float | None = None):
    """A ``papl`` SkateEnv for the probes (scripts/probe_*.py): every episode starts at ``phase`` with
    the clock held there, no random impulses, no command curriculum; ``env``, ``domain_rand`` and
    ``rewards`` add keys to those sections; ``period``: T_phi fixed (default: the task's U(4, 12) s).
    Call ``hold_phase`` after every step: a reset restarts the clock."""
    from papl.envs.skate_env import SkateEnv
    from papl.tasks import get_task_config
    cfg = get_task_config("papl", {
        "env": {"seed": seed, "num_envs": num_envs, "init_phase": [phase, phase], **(env or {})},
        "domain_rand": {"mode": domain, "push_interval_s": 1e9, **(domain_rand or {})},
        "commands": {"curriculum": {"enabled": False}}, **({"rewards": rewards} if rewards else {}),
        **({"phase": {"period_range": [period, period]}} if period is not None else {})})
    e = SkateEnv(cfg)
    e.hold_phase(np.arange(num_envs), phase)
    return e


class ScriptedPusher:
    """A scripted push-off (no learning): the PUSHING pose of Table III (references.py) with the
    left legs stroking on the ground, right feet holding the deck.  Each left foot sweeps back in
    stance and swings forward in the air (references.py: ``stroke_targets``; in stance its target is
    ``press`` below the ground, so that it bears load); the two left legs are ``offset`` of a
    stroke apart; FL is at stroke phase ``start`` at a reset.  ``left_out`` and ``right_in`` (default
    the task's rewards.pushing.left_foot_out, right_foot_in) set where the trunk stands between its
    feet: the right feet inside their thigh offset put it over the deck.  Open loop in the joints: it checks
    whether the simulator lets a Go1 in this pose push the board (scripts/probe_push.py)."""

    def __init__(self, env, frequency: float = 1.5, amplitude: float = 0.08, duty: float = 0.6,
                 lift: float = 0.06, press: float = 0.01, offset: float = 0.5, start: float = 0.0,
                 center: float = 0.0, right_in: float | None = None, left_out: float | None = None):
        self.env, self.frequency, self.amplitude = env, frequency, amplitude
        self.duty, self.lift, self.press, self.offset, self.start = duty, lift, press, offset, start
        self.center = center
        rp = env.cfg.rewards.pushing
        self.out = rp.left_foot_out if left_out is None else left_out   # left feet outside their thigh offset
        self.right_in = rp.right_foot_in if right_in is None else right_in   # right feet inside theirs
        self.down_right = rp.body_height - FOOT_ON_DECK_Z
        self.down_left = rp.body_height - FOOT_ON_GROUND_Z
        self.t = np.zeros(env.num_envs)

    def act(self) -> torch.Tensor:
        e = self.env
        self.t += e.dt
        self.t[e.episode_length_buf.numpy() == 0] = 0.0                     # a reset restarts the stroke
        actions = np.zeros((e.num_envs, 12))
        for k in range(e.num_envs):
            feet = {}
            for leg in LEGS:
                if leg[1] == "L":
                    s = self.start + self.frequency * self.t[k] + (self.offset if leg[0] == "R" else 0.0)
                    fwd, up, stance = stroke_targets(np.array(s), self.amplitude, self.duty, self.lift, self.center)
                    feet[leg] = (float(fwd), self.out, self.down_left + (self.press if stance else -float(up)))
                else:
                    feet[leg] = (0.0, -self.right_in, self.down_right)
            actions[k] = (posture(feet) - e.q0) / e.cfg.robot.action_scale
        return torch.as_tensor(actions, dtype=torch.float32)


class ScriptedMounter:
    """A scripted mount (no learning): the joints follow the transition aid's references
    (references.py: ``transition_references``; rewards.transition_refs) through the mount window
    [1.8 pi, 0.2 pi] of the env's own clock, the PUSHING pose before it and the crouch q0 after.
    Each foot's target relative to its hip is its reference minus the body's reference (the trunk
    assumed level at its reference: open loop in the joints).  It checks whether the references'
    path from the PUSHING pose onto the deck (left feet lifted ``lift`` over the deck's edge, FL then
    RL; standing feet pressed ``press`` into their support) is one that a Go1 can follow here (scripts/probe_mount.py)."""

    def __init__(self, env, lift: float | None = None, press: float = 0.01):
        self.env, self.press = env, press
        self.lift = env.cfg.rewards.transition_refs.lift if lift is None else lift

    def targets(self, phase: np.ndarray) -> np.ndarray:
        """(N, 4, 3) foot targets (forward, outward, down) from each hip joint at ``phase``."""
        body, feet = mode_references(phase, self.env.refs, self.lift)
        t = hip_targets(body, feet)
        # a standing foot's target ``press`` below its support, so that it bears load (as ScriptedPusher's)
        standing = (np.abs(feet[..., 2] - FOOT_ON_GROUND_Z) < 1e-6) | (np.abs(feet[..., 2] - FOOT_ON_DECK_Z) < 1e-6)
        t[..., 2] += np.where(standing, self.press, 0.0)
        return t

    def act(self) -> torch.Tensor:
        e = self.env
        actions = (postures(self.targets(e.phase)) - e.q0) / e.cfg.robot.action_scale
        return torch.as_tensor(actions, dtype=torch.float32)
