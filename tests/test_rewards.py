"""Table III term by term on hand-built states, the r11 events, and the curriculum."""
import math

import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.curriculum import GridCurriculum
from papl.envs.skate_env import CARVING, PUSHING, TRANSITION, SkateEnv

MODE_PHASE = {CARVING: 0.5 * math.pi, PUSHING: 1.5 * math.pi, TRANSITION: 1.0 * math.pi}


@pytest.fixture(scope="module")
def env():
    e = SkateEnv(load_config("papl", {"domain_rand": {"mode": "nominal"}}), num_envs=1)
    e.step(torch.zeros(1, 12))
    yield e
    e.close()


def perfect(env, mode):
    """A state that meets every reference of ``mode`` exactly."""
    r = env.refs
    env.phase[:] = MODE_PHASE[mode]
    env._mode_now = env.mode
    env._safety_cache = None
    env.commands[:] = [0.8, 0.3]
    f = env._frames()
    f["deck_vel_S"] = np.array([[0.8, 0.0, 0.0]]) if mode == PUSHING else np.array([[0.5, 0.0, 0.0]])
    f["deck_angvel_S"] = np.array([[0.0, 0.0, 0.3]]) if mode == CARVING else np.zeros((1, 3))
    body, feet, q = (r.body_carving, r.feet_carving, r.q_carving) if mode != PUSHING else \
        (r.body_pushing, r.feet_pushing, r.q_pushing)
    f["body_pos_S"] = body[None].copy()
    f["foot_pos_S"] = np.concatenate([feet, np.zeros((4, 1))], 1)[None].copy()
    env.world.q = q[None].copy()
    f["foot_vel_rel_D"] = np.zeros((1, 4, 3)); f["foot_vel_W"] = np.zeros((1, 4, 3))
    on = np.ones((1, 4), bool) if mode != PUSHING else np.array([[True, False, True, False]])
    f["foot_on_deck"] = on.copy(); f["foot_contact"] = on.copy()
    env.state["foot_pos"] = env.state["foot_pos"].copy()
    env.state["foot_pos"][0, :, 2] = 0.3                         # swing feet high
    env.frames = f
    return f


@pytest.mark.parametrize("mode", [CARVING, PUSHING])
def test_perfect_state_gives_each_term_its_maximum(env, mode):
    perfect(env, mode)
    for name in ("command", "body_position", "foot_position", "riding_posture", "foot_slip"):
        assert getattr(env, f"_reward_{name}")()[0] == pytest.approx(1.0), name
    assert env._reward_contact_pattern()[0] == 0.0
    assert env._reward_foot_clearance()[0] == 0.0


def test_known_errors_give_known_values(env):
    f = perfect(env, CARVING)
    f["deck_angvel_S"][0, 2] = 0.3 - 0.3                        # eps1 = |c_w - w_z| = 0.3
    assert env._reward_command()[0] == pytest.approx(math.exp(-0.3 / 0.3))
    f["body_pos_S"][0] += [0.1, 0.2, -0.05]                     # eps2 = 0.1 + 0.2*0.2 + 0.05
    assert env._reward_body_position()[0] == pytest.approx(math.exp(-0.19 / 0.2))
    env.world.q = env.refs.q_carving[None] + 0.1                 # eps4 = 12 * 0.1 (L1)
    assert env._reward_riding_posture()[0] == pytest.approx(math.exp(-1.2 / 0.4))
    f["foot_on_deck"][0, :2] = False                             # two feet off the deck
    assert env._reward_contact_pattern()[0] == 2.0

    f = perfect(env, PUSHING)
    f["deck_vel_S"][0] = [0.5, 0.1, 0.0]; f["deck_angvel_S"][0, 2] = 0.05
    eps = 0.6 * 0.3 + 0.2 * 0.1 + 0.2 * 0.05                     # the PUSHING column of r1
    assert env._reward_command()[0] == pytest.approx(math.exp(-eps / 0.3))
    env.world.q = env.refs.q_pushing[None].copy()
    env.world.q[0, env.refs.q_pushing.shape[0] // 2:] += 0.1      # the last two legs off by 0.1 rad a joint
    from papl.envs.robot import LEFT_JOINTS
    left = LEFT_JOINTS[env.refs.q_pushing.shape[0] // 2:].sum()   # how many of those six joints are left legs
    eps4 = 0.1 * (0.7 * (6 - left) + 0.3 * left)                  # r4 PUSHING: right 0.7, left 0.3
    assert env._reward_riding_posture()[0] == pytest.approx(math.exp(-eps4 / 0.4))
    env.cfg.rewards.riding_posture_pushing = [0.7, 0.0]          # the left legs free
    try:
        assert env._reward_riding_posture()[0] == pytest.approx(math.exp(-0.1 * 0.7 * (6 - left) / 0.4))
    finally:
        env.cfg.rewards.riding_posture_pushing = [0.7, 0.3]        # the module's env is shared
    f["foot_pos_S"][0, 1, :2] += [0.1, 0.05]                     # left foot FL: 0.2*0.1 + 0.8*0.05
    assert env._reward_foot_position()[0] == pytest.approx(math.exp(-(0.02 + 0.04) / 0.3))
    f["foot_vel_W"][0, 3, :2] = [0.3, 0.4]                       # left foot RL slides 0.5 m/s on the ground
    f["foot_contact"][0, 3] = True
    assert env._reward_foot_slip()[0] == pytest.approx(math.exp(-0.5 / 0.4))
    env.state["foot_pos"][0, 1, 2] = 0.04                       # FL in the air, 4 cm up: 0.06 short
    assert env._reward_foot_clearance()[0] == pytest.approx(0.06)


def test_each_mode_uses_its_own_column(env):
    f = perfect(env, PUSHING)
    # the carving error (all four feet on the deck) would punish these two lifted left feet
    assert env._reward_contact_pattern()[0] == 0.0
    f = perfect(env, CARVING)
    f["foot_on_deck"][0] = [True, False, True, False]
    assert env._reward_contact_pattern()[0] == 2.0
    # the carving command column ignores c_v: a wrong forward speed costs nothing
    f["deck_vel_S"][0, 0] = 0.0
    assert env._reward_command()[0] == pytest.approx(1.0)


def test_transition_adds_no_mode_dependent_reward(env):
    f = perfect(env, TRANSITION)
    f["deck_angvel_S"][0, 2] = 5.0; f["body_pos_S"][0] += 1.0; f["foot_on_deck"][0] = False
    for name in ("command", "body_position", "foot_position", "riding_posture", "foot_slip",
                 "contact_pattern", "foot_clearance"):
        assert getattr(env, f"_reward_{name}")()[0] == 0.0, name


def test_safety_events(env):
    f = perfect(env, CARVING)
    f["foot_pos_D"] = np.zeros((1, 4, 3))
    f["foot_pos_D"][0, 0, 1] = 0.125                             # 1 cm from the 0.135 m rim: on edge
    f["foot_pos_D"][0, 1, 0] = 0.30                              # well inside
    f["foot_force_W"] = np.zeros((1, 4, 3)); f["foot_force_W"][0, 2, 2] = 100.0
    env.world.body_collision[:] = True
    env.world.q = env.q0[None].copy(); env.world.q[0, 2] = env.world.joint_lower[2] + 0.01
    env.terminated[:] = True; env.time_outs[:] = False
    env._safety_cache = None
    ev = env.safety_events()
    assert ev["foot_on_edge"][0].tolist() == [True, False, False, False]
    assert ev["foot_force_excess"][0, 2] == pytest.approx(20.0)  # N above 80
    assert ev["collision"][0] and ev["termination"][0] and ev["joint_limit"][0]
    assert env._reward_safety_foot_edge()[0] == 1.0 and env._reward_safety_foot_force()[0] == pytest.approx(20.0)
    env._safety_cache = None
    env.world.body_collision[:] = False; env.world.q = env.q0[None].copy()
    env.terminated[:] = False; f["foot_force_W"][:] = 0.0; f["foot_pos_D"][:] = 0.0
    ev = env.safety_events()
    assert not (ev["collision"][0] or ev["termination"][0] or ev["joint_limit"][0] or ev["foot_on_edge"].any())
    env._safety_cache = None


def test_collision_counts_a_calf_only_with_collision_calves(env):
    """r11's collision: the trunk or a thigh (the default); with rewards.collision_calves a calf touching anything too."""
    perfect(env, CARVING)
    w = env.world
    w.body_collision[:] = False; w.thigh_collision[:] = False; w.calf_collision[:] = False
    w.calf_collision[0, 1] = True                                 # the FL calf touches
    env._safety_cache = None
    assert not env.safety_events()["collision"][0]
    env.cfg.rewards.collision_calves = True
    try:
        env._safety_cache = None
        assert env.safety_events()["collision"][0] and env._reward_safety_collision()[0] == 1.0
        w.calf_collision[:] = False
        env._safety_cache = None
        assert not env.safety_events()["collision"][0]
    finally:
        env.cfg.rewards.collision_calves = False
        env._safety_cache = None


def test_zero_scale_terms_are_not_computed_and_sums_are_logged():
    scales = {"command": 5.0, "body_position": 0.0, "termination": -6.0}
    e = SkateEnv(load_config("base", {"rewards": {"scales": scales}}), num_envs=2)
    assert set(e.reward_functions) == {"command", "termination"}
    logs = {}
    for _ in range(60):
        _, _, done, extras = e.step(torch.zeros(2, 12))
        logs.update(extras["log"])
    assert "Episode_Reward/command" in logs and "Episode_Reward/body_position" not in logs
    assert 0.0 < logs["Curriculum/coverage"] < 1.0
    e.close()


def test_full_table_runs_in_the_environment():
    e = SkateEnv(load_config("papl"), num_envs=2)
    assert len(e.reward_functions) == 27
    for _ in range(5):
        _, rew, _, _ = e.step(torch.zeros(2, 12))
        assert torch.isfinite(rew).all()
    e.close()


# ------------------------------------------------------------------ curriculum
def make_grid():
    return GridCurriculum([0.0, 1.5], [-0.5, 0.5], 15, 10, [0.0, 0.3], [-0.1, 0.1], 0.7, 0.7, 25)


def test_curriculum_starts_small_and_samples_only_active_cells():
    g = make_grid()
    assert g.active.sum() == 3 * 2 and g.coverage == pytest.approx(6 / 150)
    c = g.sample([np.random.default_rng(i) for i in range(500)])
    assert c[:, 0].min() >= 0.0 and c[:, 0].max() <= 0.3 and np.abs(c[:, 1]).max() <= 0.1


def test_curriculum_grows_only_when_thresholds_are_met():
    g = make_grid()
    cmd = np.array([[0.25, 0.05], [0.05, -0.05]])
    n = np.array([50.0, 50.0])
    # tracked well in both modes: grows; second env poor in PUSHING: not judged a success
    ok = g.passed(sum_v=np.array([40.0, 20.0]), n_v=n, sum_w=np.array([45.0, 45.0]), n_w=n,
                  fell=np.array([False, False]))
    assert ok.tolist() == [True, False]
    assert g.update(cmd, ok) > 0 and g.active[3, 6]              # neighbour of cell (2, 5)
    # a fall or too few samples never grows it
    g2 = make_grid()
    ok = g2.passed(np.array([50.0]), np.array([50.0]), np.array([50.0]), np.array([50.0]), np.array([True]))
    assert not ok[0]
    ok = g2.passed(np.array([5.0]), np.array([5.0]), np.array([5.0]), np.array([5.0]), np.array([False]))
    assert not ok[0]
    assert g2.update(cmd[:1], ok) == 0 and g2.coverage == pytest.approx(6 / 150)


def test_only_positive_rewards_clips_all_but_termination():
    scales = {"stabilization_body_vz": -100.0, "termination": -6.0}
    for clip in (True, False):
        e = SkateEnv(load_config("base", {"rewards": {"scales": scales, "only_positive_rewards": clip}}),
                     num_envs=2)
        rews = []
        for _ in range(60):
            _, rew, done, _ = e.step(torch.zeros(2, 12))
            rews.append((rew.numpy(), done.numpy(), e.terminated & ~e.time_outs))
        e.close()
        for r, d, term in rews:
            if clip:
                assert np.all(r[~term] >= 0.0)                        # the penalty alone is clipped to 0
                assert np.allclose(r[term], -6.0 * 0.02)              # the termination penalty is kept
            else:
                assert np.all(r <= 0.0)
        if not clip:
            assert min(r.min() for r, _, _ in rews) < -1e-3


def test_exp_negative_multiplies_the_positive_part_by_the_exponential_of_the_penalties():
    """walk-these-ways' combination: r = r_pos exp(r_neg / sigma), termination added after; each
    step's per-term contributions are read from the episode sums' increments."""
    scales = {"alignment_body_tilt": 2.0, "stabilization_body_vz": -100.0, "smoothness_action_rate": -1.0,
              "termination": -6.0}
    sigma = 0.02
    e = SkateEnv(load_config("base", {"rewards": {"scales": scales, "only_positive_rewards": False,
                                                  "exp_negative": {"enabled": True, "sigma": sigma}}}),
                 num_envs=3)
    gen = torch.Generator().manual_seed(0)
    shrunk = False
    for _ in range(40):
        before = {k: v.copy() for k, v in e.episode_sums.items()}
        _, rew, done, _ = e.step(0.5 * torch.randn(3, 12, generator=gen))
        if done.any():                     # the sums of the reset environments start again: skip the step
            continue
        d = {k: e.episode_sums[k] - before[k] for k in scales}
        pos = d["alignment_body_tilt"]
        neg = d["stabilization_body_vz"] + d["smoothness_action_rate"]
        assert np.all(pos >= 0) and np.all(neg <= 0)
        np.testing.assert_allclose(rew.numpy(), pos * np.exp(neg / sigma) + d["termination"], rtol=1e-5, atol=1e-7)
        assert np.all(rew.numpy() <= pos + 1e-7)
        shrunk |= bool(np.any(np.exp(neg / sigma) < 0.9))
    e.close()
    assert shrunk                          # the penalties were large enough to matter


def test_exp_negative_and_clipping_cannot_both_be_on():
    cfg = load_config("base", {"rewards": {"exp_negative": {"enabled": True}}})
    with pytest.raises(ValueError, match="only_positive_rewards=false"):
        SkateEnv(cfg, num_envs=1)


def test_total_scale_scales_the_per_step_total_and_not_the_terms():
    """rewards.total_scale (session 43): the same steps give total_scale times the reward, termination
    included, while Episode_Reward's sums (the terms) stay what they were; a scale <= 0 is refused."""
    scales = {"alignment_body_tilt": 2.0, "smoothness_action_rate": -1.0, "termination": -6.0}
    runs = []
    for total in (1.0, 0.5):
        e = SkateEnv(load_config("base", {"rewards": {"scales": scales, "only_positive_rewards": False,
                                                      "total_scale": total}}), num_envs=3)
        gen = torch.Generator().manual_seed(0)
        rews = [e.step(0.8 * torch.randn(3, 12, generator=gen))[1].numpy().copy() for _ in range(30)]
        runs.append((np.array(rews), {k: v.copy() for k, v in e.episode_sums.items()}))
        e.close()
    (r1, sums1), (r05, sums05) = runs
    assert np.abs(r1).max() > 1e-3
    np.testing.assert_allclose(r05, 0.5 * r1, rtol=1e-6, atol=1e-9)
    for k in scales:
        np.testing.assert_allclose(sums05[k], sums1[k], rtol=1e-6, atol=1e-9)
    with pytest.raises(ValueError, match="total_scale must be > 0"):
        SkateEnv(load_config("base", {"rewards": {"total_scale": 0.0}}), num_envs=1)


def test_stroke_targets_sweep_back_in_stance_and_lift_in_swing():
    from papl.envs.references import stroke_phase, stroke_targets
    s = np.array([0.0, 0.499999, 0.75, 0.999999, 1.25])
    fwd, up, stance = stroke_targets(s, amplitude=0.05, duty=0.5, lift=0.08, center=-0.05)
    assert stance.tolist() == [True, True, False, False, True]
    np.testing.assert_allclose(fwd, [0.0, -0.1, -0.05, 0.0, -0.05], atol=1e-5)   # back in stance, forward in swing
    np.testing.assert_allclose(up, [0.0, 0.0, 0.08, 0.0, 0.0], atol=1e-5)
    # the stroke clock: `strokes` strokes over PUSHING's window [1.2 pi, 1.8 pi]
    np.testing.assert_allclose(stroke_phase(np.array([1.2, 1.5, 1.8]) * math.pi, 2.0), [0.0, 1.0, 2.0])


def test_pushing_stroke_moves_the_left_feet_reference():
    """rewards.pushing_stroke: r3's PUSHING error of the left feet follows the stroke (base.yaml)."""
    from papl.envs.references import FOOT_ON_GROUND_Z
    cfg = load_config("papl", {"domain_rand": {"mode": "nominal"}, "rewards": {"pushing_stroke": {"enabled": True}}})
    c = cfg.rewards.pushing_stroke
    e = SkateEnv(cfg, num_envs=1)
    e.step(torch.zeros(1, 12))
    try:
        f = perfect(e, PUSHING)
        e.phase[:] = 1.2 * math.pi + 0.6 * math.pi * 0.25 / c.strokes   # FL mid-stance (duty 0.5), RL mid-swing
        e._mode_now = e.mode
        fl, rl = 1, 3
        ref = e.refs.feet_pushing
        f["foot_pos_S"][0, fl] = [ref[fl, 0] + c.center, ref[fl, 1], FOOT_ON_GROUND_Z]            # mid-stance
        f["foot_pos_S"][0, rl] = [ref[rl, 0] + c.center, ref[rl, 1], FOOT_ON_GROUND_Z + c.lift]           # swing top
        assert e._reward_foot_position()[0] == pytest.approx(1.0)
        f["foot_pos_S"][0, fl, 0] -= 0.04                    # the stance foot further back: one-sided, no cost
        assert e._reward_foot_position()[0] == pytest.approx(1.0)
        f["foot_pos_S"][0, fl, 0] += 0.07                    # 0.03 ahead of the sweeping point
        wx, wy, wz = c.weights
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-wx * 0.03 / 0.3))
        f["foot_pos_S"][0, fl, 0] -= 0.07                    # 0.04 behind again: two-sided, a cost
        e.cfg.rewards.pushing_stroke.two_sided = True
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-wx * 0.04 / 0.3))
        e.cfg.rewards.pushing_stroke.two_sided = False
        f["foot_pos_S"][0, fl, 0] += 0.04
        f["foot_pos_S"][0, rl, 2] -= 0.05                    # the swing foot 5 cm low; behind its point by 0.02
        f["foot_pos_S"][0, rl, 0] -= 0.02
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-(wz * 0.05 + wx * 0.02) / 0.3))
        # off (Table III): the same state is judged against the fixed places, the height ignored
        e.cfg.rewards.pushing_stroke.enabled = False
        d = f["foot_pos_S"][0, [fl, rl], :2] - ref[[fl, rl]]
        want = (0.2 * np.abs(d[:, 0]) + 0.8 * np.abs(d[:, 1])).sum()
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-want / 0.3))
    finally:
        e.close()


@pytest.mark.parametrize("bad, name", [({"pushing_stroke": {"duty": 1.0}}, "pushing_stroke"),
                                       ({"transition_refs": {"lift": -0.1}}, "transition_refs"),
                                       ({"carving_roll": {"max_roll": 0.0}}, "carving_roll")])
def test_reward_aids_reject_bad_settings(bad, name):
    with pytest.raises(ValueError, match=name):
        SkateEnv(load_config("papl", {"rewards": bad}), num_envs=1)


def test_carving_deck_roll_pays_for_the_roll_whose_turn_is_the_command(env):
    """The carving deck-roll aid (rewards.carving_roll): psi* from Eq. 1 inverted, only in CARVING."""
    from papl.envs.skateboard import roll_for_yaw_rate
    f = perfect(env, CARVING)                                    # c = (0.8, 0.3): a left turn
    f["board_vel_S"] = np.array([[1.0, 0.0, 0.0]])
    w = env.world
    target = roll_for_yaw_rate(np.array([0.3]), np.array([1.0]), w.gamma1, w.gamma2, max_roll=0.15)[0]
    assert -0.15 < target < -0.02                                # a left turn: the deck leans left (psi < 0)
    q = w.board_q.copy()
    try:
        w.board_q[:, 0] = target
        assert env._reward_carving_deck_roll()[0] == pytest.approx(1.0)
        w.board_q[:, 0] = target + 0.05
        assert env._reward_carving_deck_roll()[0] == pytest.approx(math.exp(-0.05 / 0.05))
        f["board_vel_S"][0, 0] = 0.0                             # a still board: psi* at min_speed, clipped
        slow = roll_for_yaw_rate(np.array([0.3]), np.array([0.3]), w.gamma1, w.gamma2, max_roll=0.15)[0]
        w.board_q[:, 0] = slow
        assert slow == pytest.approx(-0.15) and env._reward_carving_deck_roll()[0] == pytest.approx(1.0)
        perfect(env, PUSHING)
        assert env._reward_carving_deck_roll()[0] == 0.0
    finally:
        w.board_q[:] = q


def test_pushing_deck_level_pays_for_a_level_deck_in_pushing_only(env):
    """The pushing deck-level aid (session 37): exp(-|psi_D| / 0.1) in PUSHING, either sign of the roll; nothing
    in CARVING or TRANSITION, the mount window only with rewards.pushing_deck_level_mount."""
    rc, w = env.cfg.rewards, env.world
    q, old = w.board_q.copy(), rc.pushing_deck_level_mount
    try:
        perfect(env, PUSHING)
        for roll in (0.0, 0.15, -0.05):
            w.board_q[:, 0] = roll
            assert env._reward_pushing_deck_level()[0] == pytest.approx(math.exp(-abs(roll) / 0.1))
        perfect(env, CARVING)
        w.board_q[:, 0] = 0.0
        assert env._reward_pushing_deck_level()[0] == 0.0
        for flag in (False, True):
            rc.pushing_deck_level_mount = flag
            for phase, mount in ((1.9 * math.pi, True), (1.0 * math.pi, False)):    # the mount, the dismount
                env.phase[:] = phase
                env._mode_now = env.mode
                assert env._mode_now[0] == TRANSITION
                w.board_q[:, 0] = 0.05
                assert env._reward_pushing_deck_level()[0] == pytest.approx(
                    math.exp(-0.5) if flag and mount else 0.0)
    finally:
        w.board_q[:] = q
        rc.pushing_deck_level_mount = old


def test_coast_speed_pays_for_the_push_speed_kept_through_the_mount_and_carving(env):
    """The coast-speed aid: exp(-max(c_v - v, 0) / 0.3) in the mount window and CARVING (c_v 0.8), nothing in
    PUSHING (r1's) or in the dismount; one-sided."""
    f = perfect(env, CARVING)
    f["deck_vel_S"][0, 0] = 0.5
    assert env._reward_coast_speed()[0] == pytest.approx(math.exp(-0.3 / 0.3))
    f["deck_vel_S"][0, 0] = 1.2                                  # faster than c_v: full
    assert env._reward_coast_speed()[0] == pytest.approx(1.0)
    for phase, paid in ((1.9 * math.pi, True), (0.1 * math.pi, True), (1.0 * math.pi, False)):   # mount, dismount
        env.phase[:] = phase
        env._mode_now = env.mode
        assert env._mode_now[0] == TRANSITION
        f["deck_vel_S"][0, 0] = 0.0
        assert env._reward_coast_speed()[0] == pytest.approx(math.exp(-0.8 / 0.3) if paid else 0.0)
    perfect(env, PUSHING)
    assert env._reward_coast_speed()[0] == 0.0


def test_coast_speed_overspeed_makes_a_board_faster_than_the_command_cost(env):
    """rewards.coast_speed_overspeed w: the error max(c_v - v, 0) + w max(v - c_v, 0); 0 keeps it one-sided, 1 is
    symmetric about c_v (c_v 0.8), 0.5 charges half of the overshoot; below c_v w changes nothing."""
    rc = env.cfg.rewards
    old = rc.coast_speed_overspeed
    try:
        f = perfect(env, CARVING)
        for w, fast in ((0.0, 1.0), (1.0, math.exp(-0.4 / 0.3)), (0.5, math.exp(-0.2 / 0.3))):
            rc.coast_speed_overspeed = w
            f["deck_vel_S"][0, 0] = 1.2
            assert env._reward_coast_speed()[0] == pytest.approx(fast)
            f["deck_vel_S"][0, 0] = 0.4
            assert env._reward_coast_speed()[0] == pytest.approx(math.exp(-0.4 / 0.3))
            f["deck_vel_S"][0, 0] = 0.8
            assert env._reward_coast_speed()[0] == pytest.approx(1.0)
    finally:
        rc.coast_speed_overspeed = old


def test_pushing_overspeed_charges_a_push_faster_than_the_command_in_pushing_only(env):
    """rewards.scales.pushing_overspeed's term: max(v - c_v - margin, 0) in PUSHING (c_v 0.8, margin 0.1 by
    default, then 0), nothing for a push at or below c_v + margin, nothing in CARVING or TRANSITION at any speed."""
    rc = env.cfg.rewards
    old = rc.pushing_overspeed_margin
    try:
        for margin in (0.1, 0.0):
            rc.pushing_overspeed_margin = margin
            f = perfect(env, PUSHING)
            for v, excess in ((1.3, 0.5 - margin), (0.8 + margin, 0.0), (0.3, 0.0)):
                f["deck_vel_S"][0, 0] = v
                assert env._reward_pushing_overspeed()[0] == pytest.approx(excess)
        f = perfect(env, CARVING)
        f["deck_vel_S"][0, 0] = 1.5
        assert env._reward_pushing_overspeed()[0] == 0.0
        env.phase[:] = 1.9 * math.pi                              # the mount window: TRANSITION
        env._mode_now = env.mode
        assert env._mode_now[0] == TRANSITION
        assert env._reward_pushing_overspeed()[0] == 0.0
    finally:
        rc.pushing_overspeed_margin = old


@pytest.mark.parametrize("key", ["coast_speed_overspeed", "pushing_overspeed_margin"])
def test_overspeed_settings_must_be_numbers_not_below_zero(key):
    """rewards.coast_speed_overspeed (a weight) and rewards.pushing_overspeed_margin (m/s): a negative value is
    refused by name when the environment is built, a string when the config is loaded."""
    cfg = load_config("papl", {"rewards": {key: -0.1}})
    with pytest.raises(ValueError, match=f"{key} must be >= 0"):
        SkateEnv(cfg, num_envs=1)
    with pytest.raises(ValueError, match=f"{key}' must be of type float"):
        load_config("papl", {"rewards": {key: "fast"}})


def test_coast_speed_on_deck_pays_only_a_rider_on_the_deck(env):
    """rewards.coast_speed_on_deck: the aid times the share of the feet on the deck; a rider beside a rolling
    board (two feet on it) earns half, one off it nothing."""
    rc = env.cfg.rewards
    old = rc.coast_speed_on_deck
    try:
        f = perfect(env, CARVING)
        f["deck_vel_S"][0, 0] = 0.5
        full = math.exp(-0.3 / 0.3)
        rc.coast_speed_on_deck = True
        for on, share in (([True] * 4, 1.0), ([True, False, True, False], 0.5), ([False] * 4, 0.0)):
            f["foot_on_deck"] = np.array([on])
            assert env._reward_coast_speed()[0] == pytest.approx(share * full)
        rc.coast_speed_on_deck = False
        assert env._reward_coast_speed()[0] == pytest.approx(full)          # off: the feet do not matter
    finally:
        rc.coast_speed_on_deck = old


def test_coast_speed_dismount_pays_a_board_kept_rolling_under_the_right_feet(env):
    """rewards.coast_speed_dismount: the aid in the dismount window too; with coast_speed_on_deck weighed there by
    the right feet on the deck (a rider that has stepped down with its left feet earns all of it), in the mount
    window and CARVING still by all four."""
    rc = env.cfg.rewards
    old = rc.coast_speed_dismount, rc.coast_speed_on_deck
    try:
        f = perfect(env, CARVING)
        rc.coast_speed_dismount = True
        env.phase[:] = 1.0 * math.pi
        env._mode_now = env.mode
        f["deck_vel_S"][0, 0] = 0.2
        paid = math.exp(-0.6 / 0.3)
        assert env._reward_coast_speed()[0] == pytest.approx(paid)
        rc.coast_speed_on_deck = True
        for on, share in (([True] * 4, 1.0), ([True, False, True, False], 1.0), ([False, True, False, True], 0.0),
                          ([True, False, False, False], 0.5)):               # LEGS: FR, FL, RR, RL
            f["foot_on_deck"] = np.array([on])
            assert env._reward_coast_speed()[0] == pytest.approx(share * paid), on
        env.phase[:] = 1.9 * math.pi                                       # the mount: all four feet count
        env._mode_now = env.mode
        f["foot_on_deck"] = np.array([[True, False, True, False]])
        assert env._reward_coast_speed()[0] == pytest.approx(0.5 * paid)
        env.phase[:] = 1.5 * math.pi                                       # PUSHING: r1's, not the aid's
        env._mode_now = env.mode
        assert env._reward_coast_speed()[0] == 0.0
    finally:
        rc.coast_speed_dismount, rc.coast_speed_on_deck = old


def test_transition_references_run_from_one_mode_to_the_other(env):
    """rewards.transition_refs: the dismount ends in the PUSHING references, the mount in CARVING's;
    the left feet step one after the other and clear the deck's top while they step."""
    from papl.assets.build_urdf import BOARD
    from papl.envs.references import FOOT_ON_DECK_Z, FOOT_ON_GROUND_Z, transition_references
    r = env.refs
    ph = np.array([0.8, 0.9, 1.0, 1.19999, 1.8, 1.9, 0.0, 0.19999]) * math.pi
    body, feet, window = transition_references(ph, r, lift=0.08)
    assert window.all()
    fl, rl = 1, 3
    for i, (b, f_xy, z_left) in enumerate([(r.body_carving, r.feet_carving, FOOT_ON_DECK_Z),
                                           (r.body_pushing, r.feet_pushing, FOOT_ON_GROUND_Z)]):
        k = (0, 3)[i]                                   # the dismount's start and end
        np.testing.assert_allclose(body[k], b, atol=1e-3)
        np.testing.assert_allclose(feet[k, :, :2], f_xy, atol=1e-3)
        np.testing.assert_allclose(feet[k, [fl, rl], 2], z_left, atol=1e-3)
    np.testing.assert_allclose(feet[4], feet[3], atol=1e-3)            # the mount starts where the dismount ended
    np.testing.assert_allclose(feet[7, :, :2], r.feet_carving, atol=1e-3)
    deck_top_S = BOARD["deck_top"] - BOARD["wheel_radius"]
    assert feet[1, fl, 2] > deck_top_S + 0.02 and feet[1, rl, 2] == pytest.approx(FOOT_ON_DECK_Z)   # FL steps first
    assert feet[2, fl, 2] == pytest.approx(FOOT_ON_GROUND_Z) and feet[2, rl, 2] == pytest.approx(FOOT_ON_DECK_Z)
    assert feet[5, fl, 2] > deck_top_S + 0.02 and feet[5, rl, 2] == pytest.approx(FOOT_ON_GROUND_Z)  # mount: FL first


def test_transition_refs_pay_in_transition_only_when_enabled():
    from papl.envs.references import transition_references
    cfg = load_config("papl", {"domain_rand": {"mode": "nominal"}, "rewards": {"transition_refs": {"enabled": True}}})
    e = SkateEnv(cfg, num_envs=1)
    e.step(torch.zeros(1, 12))
    try:
        f = perfect(e, TRANSITION)
        e.phase[:] = 0.9 * math.pi                                    # mid-dismount: FL stepping
        e._mode_now = e.mode
        body, feet, _ = transition_references(e.phase, e.refs, cfg.rewards.transition_refs.lift)
        f["body_pos_S"] = body.copy(); f["foot_pos_S"] = feet.copy()
        assert e._reward_body_position()[0] == pytest.approx(1.0)
        assert e._reward_foot_position()[0] == pytest.approx(1.0)
        f["foot_pos_S"][0, 1, 2] -= 0.06                              # FL 6 cm low while it steps
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-0.06 / 0.3))
        e.cfg.rewards.transition_refs.enabled = False                 # Table III: nothing in TRANSITION
        assert e._reward_foot_position()[0] == 0.0 and e._reward_body_position()[0] == 0.0
    finally:
        e.close()


def test_grounded_left_feet_are_those_held_at_their_place_on_the_ground():
    """references.grounded_left_feet: the dismount's left feet once they have stepped down, the mount's before
    they step up (FL first in both), none outside TRANSITION and never a right foot."""
    from papl.envs.references import grounded_left_feet
    fl, rl = 1, 3
    ph = np.array([0.9, 1.05, 1.19, 1.85, 1.95, 0.1, 1.5, 0.5]) * math.pi
    g = grounded_left_feet(ph)
    assert not g[:, [0, 2]].any()                                  # FR, RR
    assert g[:, fl].tolist() == [False, True, True, False, False, False, False, False]   # the mount: FL steps at once
    assert g[:, rl].tolist() == [False, False, False, True, True, False, False, False]


def test_transition_ground_x_weight_lets_a_planted_foot_fall_behind_a_rolling_board():
    """rewards.transition_refs.ground_x_weight: in the mount's first half RL's reference is its PUSHING place;
    a board that rolled 0.3 m under the planted foot costs r3 its full x error at weight 1 and a fifth at 0.2,
    while the stepping FL's x error keeps its full weight."""
    from papl.envs.references import transition_references
    cfg = load_config("papl", {"domain_rand": {"mode": "nominal"}, "rewards": {"transition_refs": {"enabled": True}}})
    e = SkateEnv(cfg, num_envs=1)
    e.step(torch.zeros(1, 12))
    try:
        f = perfect(e, TRANSITION)
        e.phase[:] = 1.85 * math.pi                                   # the mount's first half: FL stepping, RL planted
        e._mode_now = e.mode
        _, feet, _ = transition_references(e.phase, e.refs, cfg.rewards.transition_refs.lift)
        f["foot_pos_S"] = feet.copy()
        f["foot_pos_S"][0, 3, 0] -= 0.3                               # RL 0.3 m behind its place in S
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-0.3 / 0.3))
        e.cfg.rewards.transition_refs.ground_x_weight = 0.2
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-0.06 / 0.3))
        f["foot_pos_S"] = feet.copy()
        f["foot_pos_S"][0, 1, 0] -= 0.3                               # the stepping FL behind: full weight
        assert e._reward_foot_position()[0] == pytest.approx(math.exp(-0.3 / 0.3))
    finally:
        e.close()


def test_transition_ground_x_weight_must_not_be_negative():
    cfg = load_config("papl", {"rewards": {"transition_refs": {"ground_x_weight": -0.1}}})
    with pytest.raises(ValueError, match="ground_x_weight"):
        SkateEnv(cfg, num_envs=1)
