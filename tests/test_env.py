"""SkateEnv: interface, observations, resets, randomisation, blow-ups, reproducibility."""
import math

import numpy as np
import pybullet as pb
import pytest
import torch

from papl.config import load_config
from papl.envs.domain_rand import X_INT_DIM
from papl.envs.skate_env import CARVING, PUSHING, TRANSITION, SkateEnv, motion_mode


def make(n=2, **over):
    return SkateEnv(load_config("papl", over or None), num_envs=n)


@pytest.fixture(scope="module")
def env():
    e = make(3)
    yield e
    e.close()


def test_observation_groups_and_dims(env):
    obs = env.get_observations()
    assert set(obs.keys()) == {"o", "x_scan", "x_ext", "x_int", "x_full"}
    assert obs["o"].shape == (3, 45) and obs["x_ext"].shape == (3, 14) and obs["x_int"].shape == (3, X_INT_DIM)
    assert obs["x_scan"].shape == (3, 2 * env.num_scan_points)
    for v in obs.values():
        assert v.dtype == torch.float32 and torch.isfinite(v).all()


def test_last_action_columns_of_o_are_the_clipped_previous_action(env):
    from papl.envs.skate_env import O_LAST_ACTION
    a = torch.linspace(-200.0, 200.0, 36).reshape(3, 12)                # beyond clip_actions at both ends
    obs, _, _, _ = env.step(a)
    live = ~env.terminated
    want = torch.as_tensor(env.actions, dtype=torch.float32)
    assert torch.equal(obs["o"][live][:, O_LAST_ACTION], want[live])
    assert want.abs().max() < 200.0 and (want[live] != 0).all()


def test_step_returns_rsl_rl_tuple(env):
    obs, rew, done, extras = env.step(torch.zeros(3, 12))
    assert rew.shape == (3,) and done.shape == (3,) and done.dtype == torch.bool
    assert extras["time_outs"].shape == (3,) and isinstance(extras["log"], dict)
    assert "Episode_Termination/blowup" in extras["log"]


def test_bad_actions_are_clear_errors(env):
    with pytest.raises(ValueError, match=r"actions must have shape \(3, 12\)"):
        env.step(torch.zeros(3, 11))
    bad = torch.zeros(3, 12)
    bad[1, 4] = float("nan")
    with pytest.raises(ValueError, match=r"NaN or inf for environments \[1\]"):
        env.step(bad)


def test_start_posture_all_feet_on_deck_and_crouched():
    e = make(2, domain_rand={"mode": "nominal"})
    for _ in range(15):
        e.step(torch.zeros(2, 12))
    f = e.frames
    assert f["foot_on_deck"].all(), "rho_0: the robot starts crouched with four feet on the deck"
    assert np.all(np.abs(f["foot_pos_D"][..., 1]) < 0.12)        # inside the deck's 0.135 m half-width
    assert np.all(np.abs(f["foot_pos_D"][..., 0]) < 0.3)         # and its 0.345 m half-length
    body_above_deck = e.state["body_pos"][:, 2] - 0.13
    assert np.all(body_above_deck < 0.26)                          # lower than the standing ~0.3 m
    e.close()


def test_scan_sees_the_deck_under_the_body(env):
    env.reset()
    h, deck = env._height_scan()
    grid = env._scan_grid
    centre = np.argmin(np.linalg.norm(grid, axis=1))
    far = np.argmax(np.abs(grid[:, 0]))
    assert deck[:, centre].all() and h[:, centre] == pytest.approx(0.13, abs=0.01)
    assert not deck[:, far].any() and np.all(h[:, far] == 0.0)     # 0.6 m ahead: past the 0.345 m deck end


def test_reset_of_one_env_leaves_others_untouched():
    e = make(3, domain_rand={"mode": "nominal"})
    for _ in range(5):
        e.step(torch.zeros(3, 12))
    before = e.world.read_full_state()
    q_before = e.world.q.copy()
    e.reset_idx(np.array([1]))
    after = e.world.read_full_state()
    for k in (0, 2):
        assert after["body_pos"][k] == pytest.approx(before["body_pos"][k])
        assert e.world.q[k] == pytest.approx(q_before[k])
    assert after["body_pos"][1] != pytest.approx(before["body_pos"][1])
    e.close()


def test_state_after_a_reset_step_equals_a_full_read():
    """After a step that reset some environments, only those are read again: the result must be
    what a read of every environment gives."""
    e = make(4)
    g = torch.Generator().manual_seed(1)
    resets = 0
    for _ in range(150):
        _, _, done, _ = e.step(torch.empty(4, 12).uniform_(-1.0, 1.0, generator=g))
        if 0 < int(done.sum()) < 4:
            resets += 1
            full = e.world.read_full_state()
            assert set(full) == set(e.state)
            for k, v in full.items():
                np.testing.assert_array_equal(e.state[k], v, err_msg=k)
    e.close()
    assert resets > 0, "no step reset only some of the environments"


def test_same_seed_same_first_100_steps():
    def roll(seed):
        e = make(2, env={"seed": seed})
        g = torch.Generator().manual_seed(0)
        out = []
        for _ in range(100):
            obs, rew, done, _ = e.step(0.3 * torch.randn(2, 12, generator=g))
            out.append(torch.cat([obs["o"].flatten(), rew, done.float()]))
        e.close()
        return torch.stack(out)
    a, b, c = roll(3), roll(3), roll(4)
    assert torch.equal(a, b)
    assert not torch.equal(a, c)


def test_domain_randomisation_draws_table_one_and_applies_it():
    e = make(4)
    d = e.domain
    assert np.all(e.x_int >= d.train_low - 1e-12) and np.all(e.x_int <= d.train_high + 1e-12)
    assert np.all(np.abs(e.get_observations()["x_int"].numpy()) <= 1.0 + 1e-6)
    k = 2
    assert e.world.joint_kp[k] == pytest.approx(d.get(e.x_int, "joint_kp")[k])
    deck_mass = pb.getDynamicsInfo(e.world.boards[k], e.world.deck_link, physicsClientId=e.world.client)[0]
    assert deck_mass == pytest.approx(d.get(e.x_int, "deck_mass")[k])
    trunk = pb.getDynamicsInfo(e.world.robots[k], -1, physicsClientId=e.world.client)[0]
    assert trunk == pytest.approx(4.8 + d.get(e.x_int, "payload_mass")[k])
    assert e.world.board_params.bushing_kp[k] == pytest.approx(d.get(e.x_int, "bushing_kp")[k])
    e.close()
    t = make(64, domain_rand={"mode": "test"})
    assert np.all(t.x_int >= t.domain.test_low) and np.all(t.x_int <= t.domain.test_high)
    assert np.any(t.x_int > t.domain.train_high)           # the test range reaches beyond training
    t.close()


def test_clip_x_int_clips_the_input_not_the_dynamics():
    t = make(16, domain_rand={"mode": "test"}, normalization={"clip_x_int": 1.0})
    seen = t.get_observations()
    raw = t.domain.normalise(t.x_int)
    assert np.abs(raw).max() > 1.5                         # test draws lie beyond the training range
    for grp, cols in (("x_int", slice(None)), ("x_full", slice(14, 14 + X_INT_DIM))):   # x_full: x_ext, then x_int
        np.testing.assert_allclose(seen[grp].numpy()[:, cols], np.clip(raw, -1, 1), atol=1e-6)
    k = int(np.argmax(t.domain.get(t.x_int, "bushing_kp")))
    assert t.world.board_params.bushing_kp[k] == pytest.approx(t.domain.get(t.x_int, "bushing_kp")[k])
    t.close()
    with pytest.raises(ValueError, match="clip_x_int"):
        make(1, normalization={"clip_x_int": 0.0})


def test_com_shift_moment_tips_the_body():
    e = make(1, domain_rand={"mode": "nominal"})
    e.world.com_shift[0] = [0.0, 0.1, 0.0]                    # shift to the left: gravity rolls it left
    R = e.state["body_R"]
    e.world.update_com_torque(R)
    expected = np.cross(R[0] @ [0.0, 0.1, 0.0], [0.0, 0.0, -e.world.trunk_mass[0] * 9.81])
    assert e.world.com_torque_W[0] == pytest.approx(expected, rel=1e-9)
    assert expected[0] < -5.0                                      # a left shift rolls the body left (-x moment)
    # in the simulator: the shifted body leans further left than the unshifted twin
    twin = make(2, domain_rand={"mode": "nominal"}, robot={"init_noise": {"body_xy": 0.0, "body_yaw": 0.0,
                                                                           "joint_pos": 0.0}})
    twin.world.com_shift[1] = [0.0, 0.05, 0.0]
    for _ in range(10):
        twin.step(torch.zeros(2, 12))
    roll = twin.frames["body_rpy_W"][:, 0]
    assert roll[1] < roll[0] - 0.005
    twin.close()
    e.close()


def test_phase_clock_modes_and_external_drive(env):
    env.reset()
    T = env.phase_period.copy()
    env.step(torch.zeros(3, 12))
    assert env.phase == pytest.approx(2 * math.pi * env.dt / T)
    env.set_phase_rate([0], 0.0)
    env.set_phase([0], 0.5 * math.pi)
    env.step(torch.zeros(3, 12))
    assert env.phase[0] == pytest.approx(0.5 * math.pi) and env.mode[0] == CARVING
    env.set_phase_rate([0], 1.0)
    assert list(motion_mode(np.array([0.1, 0.5, 1.0, 1.5, 1.9]) * math.pi)) == \
        [TRANSITION, CARVING, TRANSITION, PUSHING, TRANSITION]
    o = env.get_observations()["o"].numpy()
    assert o[:, 7] == pytest.approx(np.cos(env.phase), abs=1e-6) and o[:, 8] == pytest.approx(np.sin(env.phase), abs=1e-6)


def test_phase_rate_zero_holds_the_clock_through_resets():
    """env.phase_rate 0 (issue 11's stepping stones trained as evaluate.py --hold_phase tests them):
    phi stays at phi_0 in every step and after a reset; a negative rate is refused by name."""
    e = make(2, env={"init_phase": [4.712, 4.712], "phase_rate": 0.0, "episode_length_s": 0.1},
             domain_rand={"mode": "nominal"})
    e.reset()
    for _ in range(8):                                   # 0.1 s episodes: a time-out and reset at step 5
        e.step(torch.zeros(2, 12))
        assert e.phase == pytest.approx(4.712) and (e.mode == PUSHING).all()
    assert e.episode_length_buf.max() < 5                 # the resets happened
    e.close()
    with pytest.raises(ValueError, match="env.phase_rate"):
        make(1, env={"phase_rate": -1.0})


def test_blown_up_env_is_reset_counted_and_never_nan():
    e = make(2, domain_rand={"mode": "nominal"})
    e.step(torch.zeros(2, 12))
    pb.resetBaseVelocity(e.world.robots[1], [500.0, 0, 0], [0, 0, 0], physicsClientId=e.world.client)
    obs, rew, done, extras = e.step(torch.zeros(2, 12))
    assert done[1] and not done[0]
    assert extras["log"]["Episode_Termination/blowup"] == 1.0 and extras["log"]["Sim/blowups_total"] == 1.0
    assert sum(v for k, v in extras["log"].items() if k.startswith("Episode_Falls/")) == 0.0   # not a fall
    assert torch.isfinite(rew).all() and all(torch.isfinite(v).all() for v in obs.values())
    assert e.episode_length_buf[1] == 0 and e.episode_length_buf[0] == 2
    e.close()


def test_terminations_off_board_and_time_out():
    e = make(2, domain_rand={"mode": "nominal"}, env={"episode_length_s": 0.1})
    w = e.world
    pb.resetBasePositionAndOrientation(w.boards[0], [w.origins[0][0] + 1.0, w.origins[0][1], 0.028], [0, 0, 0, 1],
                                       physicsClientId=w.client)
    obs, rew, done, extras = e.step(torch.zeros(2, 12))
    assert done[0] and extras["log"]["Episode_Termination/off_board"] == 1.0
    falls = {k: v for k, v in extras["log"].items() if k.startswith("Episode_Falls/")}
    assert set(falls) == {f"Episode_Falls/{w}" for w in ("carving", "dismount", "pushing", "mount")}
    assert sum(falls.values()) == 1.0                             # the fall, in the window of its phase
    assert not extras["time_outs"][0]
    for _ in range(4):
        obs, rew, done, extras = e.step(torch.zeros(2, 12))
    assert done[1] and extras["time_outs"][1]                     # 5 steps of 0.02 s: the 0.1 s time-out
    assert sum(v for k, v in extras["log"].items() if k.startswith("Episode_Falls/")) == 0.0   # not a fall
    e.close()


def test_commands_resampled_and_pushes_applied():
    e = make(2, commands={"resampling_time_s": 0.04}, domain_rand={"push_interval_s": 0.04})
    c0 = e.commands.copy()
    e.step(torch.zeros(2, 12))
    e.step(torch.zeros(2, 12))
    assert not np.allclose(e.commands, c0)
    assert np.all(e.commands[:, 0] >= 0) and np.all(e.commands[:, 0] <= 1.5)
    assert np.all(np.abs(e.commands[:, 1]) <= 0.5)
    assert np.any(e._pending_deck_push != 0)
    e.close()


def test_environments_in_one_world_do_not_collide():
    # all origins on one spot: without the collision filter the bodies would fly apart
    e = make(2, env={"env_spacing": 0.0}, domain_rand={"mode": "nominal"})
    for _ in range(10):
        e.step(torch.zeros(2, 12))
    assert not e.term_causes["blowup"].any()
    assert np.abs(e.state["board_pos"][:, :2]).max() < 0.05
    e.close()


def test_unknown_reward_term_is_an_error():
    with pytest.raises(ValueError, match="unknown terms \\['speed'\\]; valid terms: .*termination"):
        make(1, rewards={"scales": {"speed": 1.0}})


def test_trunk_contact_ends_the_episode():
    e = make(2, domain_rand={"mode": "nominal"})
    w = e.world
    # lay robot 1 on its belly across its deck
    w.reset_robot(1, w.origins[1] + [0.0, 0.0, 0.13 + 0.06], [0, 0, 0, 1], [0, 0, 0], e.q0)
    for _ in range(3):
        obs, rew, done, extras = e.step(torch.zeros(2, 12))
        if done[1]:
            break
    assert done[1] and extras["log"]["Episode_Termination/trunk_contact"] >= 1.0
    e.close()
    off = make(1, domain_rand={"mode": "nominal"}, termination={"trunk_contact": False})
    off.world.reset_robot(0, off.world.origins[0] + [0.0, 0.0, 0.19], [0, 0, 0, 1], [0, 0, 0], off.q0)
    off.step(torch.zeros(1, 12))
    assert not off.term_causes["trunk_contact"].any()
    off.close()


def test_command_scale_of_the_observation_defaults_to_legged_gyms_and_can_be_set():
    import pytest
    from papl.config import load_config
    from papl.envs.skate_env import SkateEnv
    for scale, expect in ((None, [2.0, 0.25]), ([2.0, 1.0], [2.0, 1.0])):
        env = SkateEnv(load_config("papl", {"env": {"seed": 1}, "normalization": {"command_scale": scale}}), num_envs=2)
        env.commands[:] = [0.8, -0.3]
        o = env.refresh_observations()["o"].numpy()
        np.testing.assert_allclose(o[:, 5:7], np.tile(np.array([0.8, -0.3]) * expect, (2, 1)), rtol=1e-6)
        env.close()
    with pytest.raises(ValueError, match="command_scale must have 2 values"):
        SkateEnv(load_config("papl", {"normalization": {"command_scale": [1.0]}}), num_envs=1)
