"""A scripted carver (no learning) turns the board the commanded way: frames and signs are right."""
import math

import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.scripted import ScriptedCarver, roll_for_yaw_rate
from papl.envs.skate_env import SkateEnv

COMMANDS = np.array([[1.0, 0.4], [1.0, -0.4]])          # left turn, right turn


def ride(scripted: bool, seed: int = 1, steps: int = 150):
    cfg = load_config("papl", {"env": {"board_start_speed": [1.0, 1.0], "seed": seed},
                               "commands": {"resampling_time_s": 100.0},
                               "domain_rand": {"push_interval_s": 100.0}})
    e = SkateEnv(cfg, num_envs=2)
    ctl = ScriptedCarver(e)
    alive = np.ones(2, bool)
    r1, yaw = [], []
    for _ in range(steps):
        e.set_phase_rate([0, 1], 0.0)                      # the clock halted mid-CARVING
        e.set_phase([0, 1], 0.5 * math.pi)
        e.commands[:] = COMMANDS
        _, _, done, _ = e.step(ctl.act() if scripted else torch.zeros(2, 12))
        r1.append(e.command_tracking[0] * alive)           # r1's CARVING value; nothing once fallen
        yaw.append(e.frames["deck_angvel_S"][:, 2].copy())
        alive &= ~done.numpy()
    e.close()
    return np.mean(r1, 0), np.mean(yaw[-50:], 0), alive


def test_roll_for_yaw_rate_inverts_the_steering_law():
    psi = roll_for_yaw_rate(np.array([0.4, -0.4, 0.0]), np.ones(3), [1.0, 0.7], [1.12, 0.9])
    assert psi[0] < -0.05 and psi[1] > 0.05 and abs(psi[2]) < 1e-3   # left turn: deck rolled left


def test_scripted_carver_turns_the_commanded_way_and_beats_zero_action():
    """Judged over 4 fixed seeds x 2 commands (8 rides): the controller is a crude, saturating
    lean (papl/envs/scripted.py), so single rides vary with the drawn Table I parameters."""
    seeds = (1, 2, 3, 4)
    s = [ride(True, seed) for seed in seeds]
    z = [ride(False, seed) for seed in seeds]
    r1_s, r1_z = np.concatenate([r[0] for r in s]), np.concatenate([r[0] for r in z])
    yaw = np.stack([r[1] for r in s])                               # (seeds, [left, right])
    alive_s, alive_z = np.concatenate([r[2] for r in s]), np.concatenate([r[2] for r in z])
    right_sign = np.sign(yaw) == np.sign(COMMANDS[:, 1])
    assert right_sign.sum() >= 6, f"turned the commanded way in {right_sign.sum()}/8 rides: {yaw}"
    assert (yaw[:, 0] - yaw[:, 1]).mean() > 0.4                     # left commands turn left of right ones
    assert alive_s.sum() >= 6 and alive_z.sum() <= 4                # it rides; zero action tips over
    assert r1_s.mean() > 1.5 * r1_z.mean()


def test_scripted_mounter_follows_the_transition_references_from_q_pushing_to_q0():
    """ScriptedMounter (scripts/probe_mount.py): PUSHING's joints are q^pushing, CARVING's the crouch
    q0, and mid-mount the stepping left foot is lifted above the deck with the others in place."""
    from papl.assets.build_urdf import LEGS
    from papl.envs.references import FOOT_ON_DECK_Z, FOOT_ON_GROUND_Z
    from papl.envs.robot import postures
    from papl.envs.scripted import ScriptedMounter
    cfg = load_config("papl", {"domain_rand": {"mode": "nominal"},
                               "rewards": {"pushing": {"body_y": 0.0, "left_foot_out": 0.09, "right_foot_in": 0.06}}})
    e = SkateEnv(cfg, num_envs=1)
    try:
        m = ScriptedMounter(e, press=0.0)
        q = lambda phase: postures(m.targets(np.array([phase])))[0]  # noqa: E731
        np.testing.assert_allclose(q(1.5 * math.pi), e.refs.q_pushing, atol=1e-9)
        np.testing.assert_allclose(q(0.5 * math.pi), e.q0, atol=1e-9)
        t = m.targets(np.array([1.9 * math.pi, 0.1 * math.pi]))         # FL's step, then RL's
        body_z = e.refs.body_pushing[2] + 0.25 * (e.refs.body_carving[2] - e.refs.body_pushing[2])
        fl, rl = LEGS.index("FL"), LEGS.index("RL")
        assert body_z - t[0, fl, 2] > FOOT_ON_DECK_Z + 0.01                 # mid-step FL above a foot on the deck
        assert t[0, rl, 2] == pytest.approx(body_z - FOOT_ON_GROUND_Z, abs=1e-6)   # RL still on the ground
        assert t[1, fl, 1] == pytest.approx(-cfg.robot.crouch.foot_inset, abs=1e-6)  # FL already at its CARVING y
        pressed = ScriptedMounter(e, press=0.01).targets(np.array([1.9 * math.pi]))
        np.testing.assert_allclose(pressed[0, rl, 2] - t[0, rl, 2], 0.01)          # a standing foot is pressed
        np.testing.assert_allclose(pressed[0, fl, 2], t[0, fl, 2])                 # a lifted one is not
    finally:
        e.close()
