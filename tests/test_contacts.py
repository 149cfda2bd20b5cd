"""How PyBullet reports contact forces, and that SkateWorld reads them the way that holds."""
import numpy as np
import torch
import pybullet as pb
import pytest

from papl.envs.world import contact_rows


@pytest.fixture
def ramp_world():
    c = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -9.81, physicsClientId=c)
    tilt = pb.getQuaternionFromEuler([0.2, 0, 0])
    ramp = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[1, 1, 0.05], physicsClientId=c),
                              basePosition=[0, 0, 0], baseOrientation=tilt, physicsClientId=c)
    box = pb.createMultiBody(2.0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.05] * 3, physicsClientId=c),
                             basePosition=[0, 0, 0.2], baseOrientation=tilt, physicsClientId=c)
    for _ in range(500):
        pb.stepSimulation(physicsClientId=c)
    yield c, ramp, box
    pb.disconnect(c)


def test_filtered_query_flips_the_normal_but_not_the_friction(ramp_world):
    c, ramp, box = ramp_world
    def parts(a, b):
        pts = pb.getContactPoints(a, b, physicsClientId=c)
        n = sum(np.array(p[7]) * p[9] for p in pts)
        f = sum(np.array(p[11]) * p[10] + np.array(p[13]) * p[12] for p in pts)
        return n, f
    n1, f1 = parts(box, ramp)
    n2, f2 = parts(ramp, box)
    assert n1 == pytest.approx(-n2)          # the normal follows the query's order
    assert f1 == pytest.approx(f2)           # the friction does not: the naive sum is wrong for one order
    assert np.linalg.norm(f1) > 1.0


def test_unfiltered_rows_give_the_weight_on_a_resting_box(ramp_world):
    c, ramp, box = ramp_world
    bA, bB, _, _, _, F = contact_rows(c)
    on_box = sum(F[i] if bA[i] == box else -F[i] for i in range(len(bA)))
    assert on_box == pytest.approx([0.0, 0.0, 2.0 * 9.81], abs=0.05)   # static: the ramp carries the weight


# ----------------------------------------------------------------- Table I's restitution in the world
def _rebound(threshold: float, e: float, v_in: float) -> float:
    """A 0.25 kg sphere (a foot's size) sent down at v_in onto the world's ground, given restitution 1
    (sim.ground_restitution; the default 0 bounces nothing), with the sphere's coefficient e: its largest upward speed after."""
    from papl.config import load_config
    from papl.envs.world import SkateWorld
    cfg = load_config("base", {"sim": {"restitution_velocity_threshold": threshold, "ground_restitution": 1.0}})
    w = SkateWorld(cfg, 1, with_robot=False)
    c = w.client
    s = pb.createMultiBody(0.25, pb.createCollisionShape(pb.GEOM_SPHERE, radius=0.02, physicsClientId=c),
                           basePosition=[5.0, 5.0, 0.021], physicsClientId=c)
    pb.changeDynamics(s, -1, restitution=e, physicsClientId=c)
    pb.resetBaseVelocity(s, [0, 0, -v_in], [0, 0, 0], physicsClientId=c)
    up = 0.0
    for _ in range(20):
        pb.stepSimulation(physicsClientId=c)
        up = max(up, pb.getBaseVelocity(s, physicsClientId=c)[0][2])
    return up


def test_restitution_bounces_above_the_threshold_only():
    """sim.restitution_velocity_threshold reaches Bullet: a 0.35 m/s impact at e = 0.15 bounces above
    the 0.2 m/s default and not above 0.5; the bounce is of the order of e (Bullet: ~0.2 v_in at 0.15,
    its position correction adding a little, as the e = 0 row shows)."""
    v = 0.35
    bounce, none, dead = _rebound(0.2, 0.15, v), _rebound(0.5, 0.15, v), _rebound(0.2, 0.0, v)
    assert 0.1 * v < bounce < 0.3 * v
    assert none < 0.06 * v and dead < 0.06 * v
    assert bounce > 3 * none


def test_bullet_bounces_resting_deck_contacts_so_the_deck_carries_no_restitution():
    """Session 22: with the deck's restitution 1 (Bullet multiplies the two), a robot coefficient of 0.15 changes
    a Go1 standing still on the deck although no robot-deck contact closes faster than Bullet's 0.2 m/s
    threshold (its solver bounces resting multibody contacts); with the default sim.deck_restitution 0 the
    coefficient changes nothing on the deck, bit for bit."""
    from conftest import script_module
    stand = script_module("probe_restitution").stand               # a zero-action Go1 on a stiff deck, 2 draws
    base, bouncy, fixed = (stand(e, 0.2, deck, num_envs=2, steps=60, seed=3) for e, deck in ((0.0, 1.0), (0.15, 1.0), (0.15, 0.0)))
    q99, top = base["closing_quantiles_50_90_99_999_max"][2], base["closing_quantiles_50_90_99_999_max"][4]
    assert base["contact_points"] > 100 and q99 < 0.1 and top < 0.5   # real closing speeds: no impact
    assert np.nanmax(np.abs(bouncy["path"] - base["path"])) > 1e-3      # the artifact
    np.testing.assert_array_equal(fixed["path"], base["path"])          # no restitution on the deck
    from papl.config import load_config
    from papl.envs.world import SkateWorld
    w = SkateWorld(load_config("papl"), 1)                          # the default world's deck and ground: 0
    assert pb.getDynamicsInfo(w.boards[0], w.deck_link, physicsClientId=w.client)[5] == 0.0
    assert pb.getDynamicsInfo(w.ground, -1, physicsClientId=w.client)[5] == 0.0


def _ground_stand(e: float, ground: float):
    """A zero-action Go1 standing at q0 on the ground (go1_walk; every testing-column draw but the robot's
    restitution e, set through Table I's column so that the resets keep it): the trunk's path."""
    from papl.envs.walk_env import WalkEnv
    from papl.tasks import get_task_config
    cfg = get_task_config("go1_walk", {"env": {"seed": 1, "num_envs": 2}, "sim": {"ground_restitution": ground},
                                       "domain_rand": {"mode": "test", "push_interval_s": 1e9,
                                                       "params": {"restitution": {"train": [0.0, 0.1], "test": [e, e]}}}})
    env = WalkEnv(cfg)
    env.reset()
    assert pb.getDynamicsInfo(env.world.robots[0], 3, physicsClientId=env.world.client)[5] == pytest.approx(e)
    path = []
    for _ in range(100):
        env.step(torch.zeros(env.num_envs, 12))
        path.append(env.state["body_pos"].copy())
    return np.array(path)


def test_bullet_bounces_a_go1_resting_on_the_ground_so_the_ground_carries_no_restitution():
    """The same on the ground: with its restitution 1 a robot coefficient of 0.15 moves a Go1 standing still
    (millimetres in 2 s, where it stands); with the default sim.ground_restitution 0 the path is e = 0's bit for bit."""
    base = _ground_stand(0.0, 1.0)
    assert np.abs(base[-1, :, 2] - 0.3).max() < 0.05                   # standing
    assert np.abs(_ground_stand(0.15, 1.0) - base).max() > 1e-3        # the artifact
    np.testing.assert_array_equal(_ground_stand(0.15, 0.0), base)


# ----------------------------------------------------------------- calf contacts (session 25)
def test_world_reads_calf_contacts_apart_from_the_feet_and_thighs():
    """SkateWorld.calf_collision (a calf touches anything) and calf_board (... the board): a Go1 kneeling on its
    calves (thighs near vertical, knees bent to 2 rad: the calves the lowest links) on the deck sets both for all
    four legs, on the ground beside its board only calf_collision; neither thighs nor feet touch there.  Standing
    at q0 on the deck, no calf touches."""
    from papl.config import load_config
    from papl.envs.robot import posture
    from papl.envs.world import SkateWorld
    w = SkateWorld(load_config("base", {}), 2, with_robot=True)
    o = w.origins

    def settle(pose, heights):
        w.reset_robot(0, o[0] + [0, 0, heights[0]], [0, 0, 0, 1], [0, 0, 0], pose)
        w.reset_robot(1, o[1] + [0, 1.0, heights[1]], [0, 0, 0, 1], [0, 0, 0], pose)
        w.reset_board(0, o[0] + [0, 0, 0.028], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])
        for _ in range(300):
            w.substep(np.stack([pose, pose]))

    settle(np.array([0.0, 0.2, -2.0] * 4), (0.35, 0.22))
    assert w.calf_collision.all() and w.calf_board[0].all() and not w.calf_board[1].any()
    assert not w.thigh_collision.any()
    assert np.linalg.norm(w.foot_deck_force_W, axis=-1).max() < 1e-6 and np.linalg.norm(w.foot_ground_force_W, axis=-1).max() < 1e-6
    q0 = posture({leg: (0.0, 0.0, 0.28) for leg in ("FR", "FL", "RR", "RL")})
    settle(q0, (0.13 + 0.3, 0.32))
    assert np.linalg.norm(w.foot_deck_force_W[0], axis=-1).min() > 1.0          # all four feet on the deck
    assert not w.calf_collision.any() and not w.calf_board.any()
