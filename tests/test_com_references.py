"""rewards.com_references (a training aid of issue 11, session 19): r2's body and r4's joint references moved
against Table I's shifted trunk CoM.  The references, the rewards that read them, and, in the simulator, that
the moved posture puts the whole-body CoM back over the feet and keeps a stiff deck level where the
nominal posture tips it."""
import numpy as np
import pybullet as pb
import pytest
import torch

from papl.config import load_config
from papl.envs.references import com_shifted_postures
from papl.envs.skate_env import CARVING, SkateEnv


DENSE_PUSHING = {"body_y": 0.0, "left_foot_out": 0.09, "right_foot_in": 0.06}   # scripts/dense_recipe.sh


def _env(enabled=True, gain=0.5, n=2, pushing=None, **over):
    cfg = load_config("papl", {"rewards": {"com_references": {"enabled": enabled, "gain": gain},
                                           **({"pushing": pushing} if pushing else {})},
                               "domain_rand": {"mode": "nominal", **over.pop("domain_rand", {})},
                               "env": {"seed": 0, "num_envs": n, "init_phase": [0.5 * np.pi, 0.5 * np.pi],
                                       "phase_rate": 0.0, "board_start_speed": [0.0, 0.0]}, **over})
    return SkateEnv(cfg, num_envs=n)


def _set_com_shift(env, k, c):
    """Environment k's Table I draw with the trunk CoM shifted by c (body frame), written into the simulator."""
    env.x_int[k, env.domain.slices["com_shift"]] = c
    env._apply_domain(np.array([k]))


def test_a_zero_offset_gives_table_iii_references_and_the_offset_follows_the_shift():
    env = _env()
    try:
        qc, qp, used = com_shifted_postures(env.refs, np.zeros((3, 3)))
        np.testing.assert_array_equal(used, 0.0)
        np.testing.assert_allclose(qc, np.tile(env.refs.q_carving, (3, 1)), atol=1e-12)
        np.testing.assert_allclose(qp, np.tile(env.refs.q_pushing, (3, 1)), atol=1e-12)
        np.testing.assert_allclose(env.com_offset, 0.0)                     # nominal draws: no shift
        _set_com_shift(env, 1, [0.04, -0.08, 0.05])
        np.testing.assert_allclose(env.com_offset[1], [-0.02, 0.04, 0.0])   # -gain x (c_x, c_y); z not moved
        np.testing.assert_allclose(env.com_offset[0], 0.0)
        hips = env.q_ref_carving[1, 0::3] - env.refs.q_carving[0::3]
        assert np.all(np.abs(hips) > 0.1)                                  # 4 cm sideways: every hip turns
        np.testing.assert_allclose(env.q_ref_carving[0], env.refs.q_carving)
    finally:
        env.close()
    off = _env(enabled=False)
    try:
        _set_com_shift(off, 1, [0.04, -0.08, 0.05])
        np.testing.assert_allclose(off.com_offset, 0.0)                     # the aid off: Table III's references
        np.testing.assert_allclose(off.q_ref_carving[1], off.refs.q_carving)
    finally:
        off.close()
    with pytest.raises(ValueError, match="com_references.gain"):
        _env(gain=1.5)


def test_r2_and_r4_pay_most_for_the_moved_posture():
    """The same robot state: r4 (and r2) computed with the moved references is higher when the joints stand
    at the moved posture than at Table III's, and the other way round for an environment without a shift."""
    env = _env()
    try:
        _set_com_shift(env, 0, [0.0, -0.1, 0.0])
        env.phase[:] = 0.5 * np.pi
        env._mode_now = np.full(2, CARVING)
        env.world.q[0] = env.q_ref_carving[0]                               # env 0: the moved posture
        env.world.q[1] = env.q_ref_carving[0]                               # env 1 (no shift): the same joints
        r4 = env._reward_riding_posture()
        assert r4[0] == pytest.approx(1.0) and r4[1] < 0.2
        env.world.q[:] = env.refs.q_carving                                 # both at Table III's posture
        r4 = env._reward_riding_posture()
        assert r4[1] == pytest.approx(1.0) and r4[0] < 0.2
        body = env.refs.body_carving
        env.frames["body_pos_S"] = np.stack([body + env.com_offset[0], body + env.com_offset[0]])
        r2 = env._reward_body_position()
        assert r2[0] == pytest.approx(1.0) and r2[1] < r2[0]
    finally:
        env.close()


def _whole_body_com_over_feet(env, k, q, body_offset=np.zeros(3)):
    """Place robot k's trunk level in the air (feet free) at the joints q and return the horizontal offset of
    its whole-body CoM, the trunk's shifted CoM included (world.com_shift, its trunk mass), from the centre of
    its four feet: PyBullet's forward kinematics and the model's link masses."""
    w = env.world
    w.reset_robot(k, np.array([0.0, 0.0, 1.0]) + body_offset, [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0], q)
    r, c = w.robots[k], w.client
    base, _ = pb.getBasePositionAndOrientation(r, physicsClientId=c)
    masses = [pb.getDynamicsInfo(r, -1, physicsClientId=c)[0]]
    points = [np.array(base) + w.com_shift[k]]                             # the trunk's CoM, shifted (level)
    for j in range(pb.getNumJoints(r, physicsClientId=c)):
        masses.append(pb.getDynamicsInfo(r, j, physicsClientId=c)[0])
        points.append(np.array(pb.getLinkState(r, j, computeForwardKinematics=1, physicsClientId=c)[0]))
    com = (np.array(masses)[:, None] * np.array(points)).sum(0) / sum(masses)
    feet = np.array([pb.getLinkState(r, j, computeForwardKinematics=1, physicsClientId=c)[4] for j in w.foot_links])
    return com[:2] - feet[:, :2].mean(0)


def test_in_the_simulator_the_moved_posture_puts_the_whole_body_com_back_over_the_feet():
    """Table I's corner: the trunk CoM 0.1 m right and 0.1 m forward.  In Table III's crouch the whole-body CoM
    then lies ~4 cm (m_trunk |c| / M) from the feet's centre; in the moved posture (gain 0.5) within a fifth
    of that, for CARVING's and PUSHING's references alike."""
    env = _env()
    try:
        _set_com_shift(env, 0, [0.1, -0.1, 0.0])
        _set_com_shift(env, 1, [0.0, 0.0, 0.0])
        pairs = ((env.refs.q_carving, env.q_ref_carving[0]), (env.refs.q_pushing, env.q_ref_pushing[0]))
        for q_nominal, q_moved in pairs:
            centred = _whole_body_com_over_feet(env, 1, q_nominal)          # no shift: the reference's own offset
            shifted = _whole_body_com_over_feet(env, 0, q_nominal) - centred
            moved = _whole_body_com_over_feet(env, 0, q_moved) - centred
            assert 0.03 < np.linalg.norm(shifted) < 0.07
            assert np.linalg.norm(moved) < 0.2 * np.linalg.norm(shifted)
    finally:
        env.close()


def test_in_the_simulator_the_moved_crouch_keeps_a_stiff_deck_level():
    """Both robots crouch on the deck with the trunk CoM 0.1 m to the right, on a deck three times as stiff as
    Table I's (bushing_kp_scale 3: on Table I's a held crouch topples with no shift at all, issue 11), joint
    targets held.  Holding Table III's crouch the deck rolls right under the off-centre weight (psi_D > 0:
    the right side down) and the robot overturns within 1.5 s (measured: at 0.56 s, psi_D up to 0.13 rad);
    holding the moved crouch (r4's moved reference) it stands, the deck within 0.08 rad of level."""
    env = _env(domain_rand={"mode": "nominal", "bushing_kp_scale": 3.0, "push_interval_s": 1e9})
    try:
        for k in (0, 1):
            _set_com_shift(env, k, [0.0, -0.1, 0.0])
        scale = env.cfg.robot.action_scale
        targets = np.stack([env.refs.q_carving, env.q_ref_carving[1]])
        actions = torch.as_tensor((targets - env.q0) / scale, dtype=torch.float32)
        alive, peak = np.ones(2, bool), np.zeros(2)
        for _ in range(75):                                                # 1.5 s
            _, _, done, _ = env.step(actions)
            alive &= ~done.numpy().astype(bool)
            peak = np.where(alive, np.maximum(peak, env.world.board_q[:, 0]), peak)
        assert not alive[0] and peak[0] > 0.1                              # Table III's crouch: tipped right, fell
        assert alive[1] and np.abs(env.world.board_q[1, 0]) < 0.08 and peak[1] < 0.08
    finally:
        env.close()


def test_the_moved_postures_stay_within_the_joint_limits_at_every_corner_of_the_testing_column():
    """The testing column's CoM shifts up to 0.1 m each way.  With the main line's PUSHING references (the
    dense recipe's: the left feet 0.09 m out on the ground) a trunk moved 5 cm right leaves the left legs out
    of reach; that row's offset shrinks until both postures are feasible, and the others keep theirs."""
    from papl.envs.robot import JOINT_LOWER, JOINT_UPPER
    env = _env(n=1, pushing=DENSE_PUSHING)
    try:
        corners = np.array([[x, y, 0.0] for x in (-0.1, 0.0, 0.1) for y in (-0.1, 0.0, 0.1)])
        wanted = -0.5 * corners * [1.0, 1.0, 0.0]
        qc, qp, used = com_shifted_postures(env.refs, wanted)
        for q in (qc, qp):
            assert np.all(np.isfinite(q)) and np.all(q >= JOINT_LOWER) and np.all(q <= JOINT_UPPER)
        size = np.abs(wanted).sum(1)
        scale = np.where(size > 0, np.abs(used).sum(1) / np.maximum(size, 1e-12), 1.0)
        assert np.all(np.isin(np.round(scale, 6), [1.0, 0.75, 0.5, 0.25, 0.0]))
        assert scale[corners[:, 1] == 0.1].max() < 1.0                 # CoM left: trunk right, left legs short
        assert np.all(scale[corners[:, 1] == -0.1] == 1.0)             # CoM right: the whole offset
        _set_com_shift(env, 0, [0.0, 0.1, 0.0])
        assert 0.0 > env.com_offset[0, 1] > -0.05                      # the environment keeps the feasible one
    finally:
        env.close()
