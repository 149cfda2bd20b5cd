"""The pushing start (env.pushing_start, a training aid of issue 11): an episode whose phi_0 lies in the
window starts in Table III's PUSHING reference pose with the board at rest; the others start in rho_0."""
import math

import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.skate_env import SkateEnv
from papl.eval.tracking import Protocol, protocol_config

LEFT, RIGHT = [1, 3], [0, 2]          # FR, FL, RR, RL


def _env(phase, enabled=True, n=4, speed=(1.0, 1.0)):
    cfg = load_config("papl", {"env": {"seed": 5, "init_phase": list(phase), "board_start_speed": list(speed),
                                       "pushing_start": {"enabled": enabled}}})
    return SkateEnv(cfg, num_envs=n)


def _hold(env, posture):
    """Actions that make the PD targets ``posture`` (a = (q - q0) / action_scale)."""
    a = (posture - env.q0) / env.cfg.robot.action_scale
    return torch.as_tensor(np.tile(a, (env.num_envs, 1)), dtype=torch.float32)


def test_a_pushing_start_stands_in_the_reference_pose_with_the_board_at_rest():
    env = _env((4.7, 4.7))
    f = env._frames()
    assert env.started_pushing.all()
    assert np.all(np.abs(f["body_pos_S"][:, :2] - env.refs.body_pushing[:2]) < 0.03)
    assert np.all(np.abs(f["body_pos_S"][:, 2] - env.refs.body_pushing[2]) < 0.01)
    assert np.all(np.abs(f["foot_pos_S"][:, :, :2] - env.refs.feet_pushing) < 0.05)
    assert np.all(np.abs(f["board_vel_S"][:, 0]) < 1e-6)               # board_start_speed 1.0 is overridden
    hold = _hold(env, env.refs.q_pushing)
    on_ground, on_deck = [], []
    for _ in range(100):                                               # 2 s holding q^pushing
        _, _, dones, _ = env.step(hold)
        assert not dones.any()
        g = env._frames()
        on_ground.append(g["foot_on_ground"][:, LEFT].all(1)); on_deck.append(g["foot_on_deck"][:, RIGHT].all(1))
    # r6's PUSHING pattern: both right feet on the deck, and the left ones on the ground (Table III);
    # rho_0's joint noise (+-0.05 rad) can leave a foot just off for a few steps
    assert np.mean(on_deck) > 0.9 and np.mean(on_ground) > 0.9


def test_outside_the_window_and_when_disabled_the_start_is_rho_0():
    for env in (_env((1.0, 1.0)), _env((4.7, 4.7), enabled=False)):
        f = env._frames()
        assert not env.started_pushing.any()
        assert np.all(np.abs(f["body_pos_S"][:, :2]) < 0.03)
        np.testing.assert_allclose(f["board_vel_S"][:, 0], 1.0, atol=1e-6)
        assert np.all(np.abs(f["foot_pos_S"][:, :, 2] - 0.122) < 0.01)   # all four feet on the deck


def test_the_window_splits_random_phases_and_resets_follow_it():
    env = _env((0.0, 2 * math.pi), n=64, speed=(0.5, 1.5))
    inside = (env.phase >= 3.1416) & (env.phase <= 5.6549)
    assert 0 < inside.sum() < 64
    np.testing.assert_array_equal(env.started_pushing, inside)
    v = env._frames()["board_vel_S"][:, 0]
    assert np.all(np.abs(v[inside]) < 1e-6) and np.all(v[~inside] >= 0.5 - 1e-6)
    env.reset_idx(np.arange(64))
    np.testing.assert_array_equal(env.started_pushing, (env.phase >= 3.1416) & (env.phase <= 5.6549))


def test_probability_sends_that_share_of_the_window_to_the_pose():
    cfg = load_config("papl", {"env": {"seed": 1, "init_phase": [4.0, 4.0],
                                       "pushing_start": {"enabled": True, "probability": 0.5}}})
    env = SkateEnv(cfg, num_envs=64)
    share = env.started_pushing.mean()
    assert 0.3 < share < 0.7                                           # binomial(64, 0.5): 0.5 +- 0.06
    f = env._frames()
    crouch = ~env.started_pushing
    assert np.all(np.abs(f["body_pos_S"][crouch, 1]) < 0.03) and np.all(np.abs(f["body_pos_S"][~crouch, 1] - 0.06) < 0.03)
    with pytest.raises(ValueError, match="probability"):
        SkateEnv(load_config("papl", {"env": {"pushing_start": {"enabled": True, "probability": 1.5}}}), num_envs=1)


def test_the_evaluation_protocol_switches_it_off_and_a_bad_window_is_an_error():
    _, cfg = protocol_config({"task": "papl", "env": {"pushing_start": {"enabled": True}}}, None, Protocol())
    assert cfg.env.pushing_start.enabled is False
    with pytest.raises(ValueError, match="pushing_start.phase"):
        _env((4.7, 4.7)).__class__(load_config("papl", {"env": {"pushing_start": {"enabled": True, "phase": [5.0, 4.0]}}}),
                                   num_envs=1)


def test_skill_figures_of_an_episode_held_in_the_pushing_pose():
    env = _env((4.7, 4.7))
    env.phase_period[:] = 12.0                 # 1 s from 4.7 rad stays in PUSHING (ends at 1.8 pi = 5.65)
    env.commands[:] = [0.8, 0.0]
    hold = _hold(env, env.refs.q_pushing)
    ground, err, excess = [], [], []
    for _ in range(50):
        env.step(hold)
        f = env.frames
        ground.append(f["foot_on_ground"][:, LEFT].sum(1)); err.append(np.abs(0.8 - f["deck_vel_S"][:, 0]))
        excess.append(f["deck_vel_S"][:, 0] - 0.8)
        env.commands[:] = [0.8, 0.0]           # the command of the step (no resample within 1 s anyway)
    assert np.all(env._skill["n_push"] == 50) and np.all(env._skill["n_carve"] == 0)
    log = env._skill_log(np.arange(env.num_envs))
    np.testing.assert_allclose(log["Episode_Skill/left_feet_ground_pushing"], np.mean(ground), rtol=1e-12)
    np.testing.assert_allclose(log["Episode_Skill/speed_error_pushing"], np.mean(err), rtol=1e-12)
    np.testing.assert_allclose(log["Episode_Skill/speed_excess_pushing"], np.mean(excess), rtol=1e-12)
    assert log["Episode_Skill/speed_excess_pushing"] < 0.0                    # a held pose does not push to 0.8
    assert log["Episode_Skill/left_feet_ground_pushing"] > 1.8                # the pose keeps them down
    assert "Episode_Skill/feet_on_deck_carving" not in log                    # no CARVING step was seen


def test_feet_on_deck_after_mount_is_read_where_the_mount_window_ends():
    """Episode_Skill/feet_on_deck_after_mount: the feet on the deck at the first CARVING step after the
    mount window; an episode that never left the window for CARVING has none."""
    env = _env((0.15 * math.pi, 0.15 * math.pi), enabled=False, n=2, speed=(0.5, 0.5))   # rho_0, mid-mount
    env.phase_period[:] = 4.0                  # 0.05 pi of phase: 0.1 s, five steps
    from papl.envs.skate_env import CARVING
    hold = _hold(env, env.q0)
    first = None
    for _ in range(10):
        env.step(hold)
        if first is None and np.all(env.mode == CARVING):
            first = env.frames["foot_on_deck"].sum(1).astype(float)
    assert first is not None
    assert np.all(env._skill["n_mount"] == 1)
    log = env._skill_log(np.arange(2))
    np.testing.assert_allclose(log["Episode_Skill/feet_on_deck_after_mount"], first.mean())
    assert first.mean() > 3.5                  # the crouch on the deck: on it
    env.reset_idx(np.arange(2))
    assert "Episode_Skill/feet_on_deck_after_mount" not in env._skill_log(np.arange(2))
    env.close()


def test_left_feet_pushing_back_on_the_ground_propel_the_board_forward():
    """PUSHING is physically possible: from the pushing pose, the left feet planted and drawn back
    0.12 m relative to their hips (right feet on the deck) roll the board forward, the feet staying put."""
    from papl.assets.build_urdf import LEGS
    from papl.envs.references import FOOT_ON_DECK_Z, FOOT_ON_GROUND_Z
    from papl.envs.robot import posture
    env = _env((4.0, 4.0), n=2)
    env.phase_rate[:] = 0.0
    rp = env.cfg.rewards.pushing
    deck0, foot0 = env.state["deck_pos"][:, 0].copy(), env.state["foot_pos"][:, LEFT, 0].copy()
    for t in range(50):                                                   # 1 s
        x = -0.12 * min(1.0, t / 40)
        feet = {leg: ((0.0, 0.0, rp.body_height - FOOT_ON_DECK_Z) if leg[1] == "R"
                      else (x, rp.left_foot_out, rp.body_height - FOOT_ON_GROUND_Z)) for leg in LEGS}
        a = (posture(feet) - env.q0) / env.cfg.robot.action_scale
        env.step(torch.as_tensor(np.tile(a, (2, 1)), dtype=torch.float32))
    assert np.all(env.state["deck_pos"][:, 0] - deck0 > 0.1)              # the board rolled forward
    assert np.all(np.abs(env.state["foot_pos"][:, LEFT, 0] - foot0) < 0.03)   # the planted feet did not slide
    assert np.all(env.frames["foot_on_deck"][:, RIGHT].all(1))


OVER_THE_DECK = {"body_y": 0.0, "left_foot_out": 0.09, "right_foot_in": 0.06}   # session 8's PUSHING trunk


def test_right_foot_in_moves_the_trunk_over_the_deck_and_keeps_the_feet():
    from papl.envs.references import build_references
    old = build_references(0.22, 0.035, 0.06, 0.322, 0.03)
    new = build_references(0.22, 0.035, OVER_THE_DECK["body_y"], 0.322, OVER_THE_DECK["left_foot_out"],
                           OVER_THE_DECK["right_foot_in"])
    assert np.allclose(new.feet_pushing, old.feet_pushing) and new.body_pushing[1] == 0.0
    assert not np.allclose(new.q_pushing, old.q_pushing)                     # the legs reach differently
    with pytest.raises(ValueError, match="left foot would touch the deck"):
        build_references(0.22, 0.035, 0.0, 0.322, 0.0, 0.06)
    # the trunk's distance inside the triangle of the three feet left when a left foot lifts (the
    # trunk's xy as the centre of mass): 1.2 cm for the trunk at 0.06 m, 6.0 cm over the deck
    def margin(refs):
        worst = np.inf
        for lifted in (1, 3):                                              # FL, RL
            tri = refs.feet_pushing[[i for i in range(4) if i != lifted]]
            c = refs.body_pushing[:2]
            for k in range(3):
                a, b, other = tri[k], tri[(k + 1) % 3], tri[(k + 2) % 3]
                n = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
                d = np.dot(c - a, n) * np.sign(np.dot(other - a, n))     # > 0: on the triangle's side
                worst = min(worst, d)
        return worst
    assert 0.0 < margin(old) < 0.015 and margin(new) > 0.05


@pytest.mark.parametrize("lifted", ["FL", "RL"])
def test_over_the_deck_the_pushing_pose_stands_on_three_feet(lifted):
    """With the trunk over the deck a left foot can lift (the stroke's swing) without the rider tipping
    toward it: 2 s holding q^pushing with one left foot 6 cm up, no impulses, no end, the trunk within
    5 cm of its reference's y and rolled less than 0.3 rad (`probe_push.py --hold_lifted`, 8 environments:
    0.20-0.23; the default pose's trunk, 1.2 cm inside the triangle, rolls 0.47 rad with RL lifted)."""
    from papl.envs.references import pushing_feet
    from papl.envs.robot import posture
    cfg = load_config("papl", {"env": {"seed": 5, "init_phase": [4.7, 4.7], "phase_rate": 0.0,
                                       "pushing_start": {"enabled": True}},
                               "domain_rand": {"mode": "nominal", "push_interval_s": 1e9},
                               "rewards": {"pushing": OVER_THE_DECK}})
    env = SkateEnv(cfg, num_envs=2)
    rp = cfg.rewards.pushing
    hold = _hold(env, posture(pushing_feet(rp.body_height, rp.left_foot_out, rp.right_foot_in, lifted, 0.06)))
    roll = []
    for _ in range(100):
        _, _, dones, _ = env.step(hold)
        assert not dones.any()
        roll.append(env.frames["body_rpy_W"][:, 0].copy())
    assert np.abs(roll).max() < 0.3
    assert np.all(np.abs(env.frames["body_pos_S"][:, 1] - env.refs.body_pushing[1]) < 0.05)
    env.close()


def _transition_env(phase, board_start_speed=0.0, enabled=True, **ts):
    """Three environments at phi_0 = ``phase`` with env.transition_start (and its keys ``ts``), the
    PUSHING trunk over the deck, rho_0's board at ``board_start_speed``."""
    cfg = load_config("papl", {"env": {"seed": 5, "init_phase": [phase, phase],
                                       "board_start_speed": [board_start_speed, board_start_speed],
                                       "transition_start": {"enabled": enabled, **ts}},
                               "rewards": {"pushing": OVER_THE_DECK}})
    return SkateEnv(cfg, num_envs=3)


def test_a_transition_start_stands_on_the_mount_references_with_the_board_at_rest():
    """env.transition_start: phi_0 mid-mount (RL's step) puts the feet and the body on the transition
    references there (FL already on the deck, RL in the air), the board at rest; outside the windows
    and with the aid off, rho_0 as before."""
    from papl.envs.references import mode_references

    def env_at(phase, enabled=True):
        return _transition_env(phase, board_start_speed=1.0, enabled=enabled)

    phase = 0.05 * math.pi                                             # mount, RL a quarter through its step
    env = env_at(phase)
    f = env._frames()
    body, feet = mode_references(np.full(3, phase), env.refs, env.cfg.rewards.transition_refs.lift)
    assert env.started_transition.all() and not env.started_pushing.any()
    assert np.all(np.abs(f["body_pos_S"][:, 2] - body[:, 2]) < 0.01)
    assert np.all(np.abs(f["foot_pos_S"] - feet) < 0.05)               # joint noise and the trunk's xy noise
    assert np.all(np.abs(f["board_vel_S"][:, 0]) < 1e-6)               # board_start_speed 1.0 is overridden
    from papl.envs.references import FOOT_ON_DECK_Z, FOOT_ON_GROUND_Z
    assert np.all(np.abs(f["foot_pos_S"][:, 1, 2] - FOOT_ON_DECK_Z) < 0.02)          # FL on the deck
    assert np.all(np.abs(f["foot_pos_S"][:, 1, 1]) < 0.135)                          # inside its edge
    assert np.all(f["foot_pos_S"][:, 3, 2] > FOOT_ON_GROUND_Z + 0.04)                # RL in the air
    env.close()
    for env in (env_at(0.5 * math.pi), env_at(phase, enabled=False)):  # CARVING; the aid off: rho_0
        assert not env.started_transition.any()
        assert np.all(np.abs(env._frames()["board_vel_S"][:, 0] - 1.0) < 0.05)
        env.close()
    with pytest.raises(ValueError, match="env.transition_start.probability"):
        SkateEnv(load_config("papl", {"env": {"transition_start": {"probability": 1.5}}}), num_envs=1)


def test_transition_start_windows_and_board_speed():
    """env.transition_start.windows picks the windows that take the pose (a dismount phi_0 with only
    the mount named starts in rho_0); board_speed sets the board and the robot rolling at the start;
    a window that does not exist and a negative speed are errors that name the key."""

    env = _transition_env(0.05 * math.pi, windows=["mount"], board_speed=[0.6, 0.8])
    f = env._frames()
    assert env.started_transition.all()
    v = f["board_vel_S"][:, 0]
    assert np.all((v > 0.55) & (v < 0.85)) and np.ptp(v) > 1e-3     # drawn per environment
    assert np.all(np.abs(f["body_vel_S"][:, 0] - v) < 0.1)           # the robot rolls with it
    env.close()
    env = _transition_env(1.0 * math.pi, windows=["mount"])                    # mid-dismount, the dismount not named
    assert not env.started_transition.any()
    env.close()
    env = _transition_env(1.85 * math.pi, windows=["mount"], progress=[0.8, 0.8])  # phi_0 drawn again at u = 0.8
    assert env.started_transition.all()
    np.testing.assert_allclose(env.phase, 0.12 * math.pi, atol=1e-9)
    from papl.envs.references import FOOT_ON_DECK_Z
    f = env._frames()
    assert np.all(np.abs(f["foot_pos_S"][:, 1, 2] - FOOT_ON_DECK_Z) < 0.02)          # FL on the deck
    assert np.all(f["foot_pos_S"][:, 3, 2] > FOOT_ON_DECK_Z)                          # RL above it, stepping
    env.close()
    for bad, match in (({"windows": ["landing"]}, "windows"), ({"windows": []}, "windows"),
                       ({"board_speed": [-0.5, 1.0]}, "board_speed"), ({"progress": [0.5, 1.2]}, "progress")):
        with pytest.raises(ValueError, match=f"env.transition_start.{match}"):
            _transition_env(0.05 * math.pi, **bad)
    # pushing_start.board_speed: the PUSHING pose on a rolling board (default: at rest)
    cfg = load_config("papl", {"env": {"seed": 5, "init_phase": [4.5, 4.5],
                                       "pushing_start": {"enabled": True, "board_speed": [0.7, 0.7]}}})
    env = SkateEnv(cfg, num_envs=2)
    assert env.started_pushing.all()
    assert np.all(np.abs(env._frames()["board_vel_S"][:, 0] - 0.7) < 0.05)
    env.close()
    with pytest.raises(ValueError, match="env.pushing_start.board_speed"):
        SkateEnv(load_config("papl", {"env": {"pushing_start": {"board_speed": [1.0, 0.5]}}}), num_envs=1)
