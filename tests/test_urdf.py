"""The URDFs read back through PyBullet match shared/go1_facts.md; the board rests level on its wheels."""
import os

import numpy as np
import pybullet as pb
import pytest

from papl.assets import build_urdf as bu
from papl.envs.robot import JOINT_NAMES

URDF = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "resources", "urdf")


@pytest.fixture
def client():
    c = pb.connect(pb.DIRECT)
    yield c
    pb.disconnect(c)


def test_committed_urdfs_equal_generator():
    for name, text in (("go1.urdf", bu.go1_urdf()), ("skateboard.urdf", bu.skateboard_urdf())):
        with open(os.path.join(URDF, name)) as fh:
            assert fh.read() == text, f"{name} is stale: run python -m papl.assets.build_urdf"


def _joints(body, c):
    return [pb.getJointInfo(body, j, physicsClientId=c) for j in range(pb.getNumJoints(body, physicsClientId=c))]


def test_go1_masses_joints_limits(client):
    r = pb.loadURDF(os.path.join(URDF, "go1.urdf"), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    info = _joints(r, client)
    revolute = [i for i in info if i[2] == pb.JOINT_REVOLUTE]
    assert [i[1].decode() for i in revolute] == list(JOINT_NAMES)          # FR, FL, RR, RL x hip, thigh, calf
    g = bu.GO1
    for i in revolute:
        kind = i[1].decode().split("_")[1]
        lo, hi = g[f"{kind}_range"]
        assert i[8] == pytest.approx(lo) and i[9] == pytest.approx(hi)
        assert i[10] == pytest.approx(33.5)                                 # effort limit
    masses = [pb.getDynamicsInfo(r, l, physicsClientId=client)[0] for l in range(-1, len(info))]
    assert masses[0] == pytest.approx(4.8)
    total = sum(masses)
    assert total == pytest.approx(4.8 + 4 * (0.510299 + 0.898919 + 0.158015 + 0.06), rel=1e-6)
    assert 11.0 < total < 11.6                                              # "about 11.3" (go1_facts)
    # inertia read back (principal diagonal of the trunk)
    diag = pb.getDynamicsInfo(r, -1, physicsClientId=client)[2]
    assert sorted(diag) == pytest.approx(sorted([0.0161307, 0.0365078, 0.0446939]), rel=0.05)
    # hip joint origins in the trunk frame (the robot is loaded with its trunk frame at the origin)
    for i, leg in zip(revolute[0::3], bu.LEGS):
        sx = 1 if leg[0] == "F" else -1
        sy = 1 if leg[1] == "L" else -1
        hip = pb.getLinkState(r, i[0], physicsClientId=client)[4]
        assert hip == pytest.approx((sx * 0.1881, sy * 0.04675, 0.0), abs=1e-6)


def test_skateboard_tree_and_dimensions(client):
    b = pb.loadURDF(os.path.join(URDF, "skateboard.urdf"), flags=pb.URDF_USE_INERTIA_FROM_FILE,
                    physicsClientId=client)
    info = {i[1].decode(): i for i in _joints(b, client)}
    assert info["deck_roll"][2] == pb.JOINT_REVOLUTE and info["deck_roll"][13] == (1.0, 0.0, 0.0)
    assert info["deck_roll"][16] == -1                                   # deck rolls about S's x
    for axle in ("front", "rear"):
        j = info[f"{axle}_axle_yaw"]
        assert j[2] == pb.JOINT_REVOLUTE and j[13] == (0.0, 0.0, 1.0) and j[16] == -1   # yaw about S's z
        for side in ("left", "right"):
            w = info[f"{axle}_{side}_wheel_joint"]
            assert w[2] == pb.JOINT_REVOLUTE and w[8] >= w[9]            # continuous: no limits
            assert w[16] == j[0]                                          # the wheel hangs on its axle
    assert info["front_axle_yaw"][14][0] - info["rear_axle_yaw"][14][0] == pytest.approx(0.43)   # wheelbase
    deck = info["deck_roll"][0]
    assert pb.getDynamicsInfo(b, deck, physicsClientId=client)[0] == pytest.approx(4.0)
    shape = pb.getCollisionShapeData(b, deck, physicsClientId=client)[0]
    assert shape[3][:2] == pytest.approx((0.69, 0.27))


def test_board_rests_level_on_four_wheels(client):
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    ground = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client),
                                physicsClientId=client)
    b = pb.loadURDF(os.path.join(URDF, "skateboard.urdf"), [0, 0, 0.04], flags=pb.URDF_USE_INERTIA_FROM_FILE,
                    physicsClientId=client)
    n = pb.getNumJoints(b, physicsClientId=client)
    info = {i[1].decode(): i[0] for i in _joints(b, client)}
    hold = [info["deck_roll"], info["front_axle_yaw"], info["rear_axle_yaw"]]
    pb.setJointMotorControlArray(b, list(range(n)), pb.VELOCITY_CONTROL, forces=[0] * n, physicsClientId=client)
    for _ in range(400):
        js = pb.getJointStates(b, hold, physicsClientId=client)
        pb.setJointMotorControlArray(b, hold, pb.TORQUE_CONTROL, forces=[-30 * s[0] - 0.5 * s[1] for s in js],
                                     physicsClientId=client)
        pb.stepSimulation(physicsClientId=client)
    contacts = pb.getContactPoints(b, ground, physicsClientId=client)
    wheels = {c[3] for c in contacts}
    assert len(wheels) == 4 and all(pb.getJointInfo(b, l, physicsClientId=client)[12].decode().endswith("wheel")
                                    for l in wheels)
    _, orn = pb.getBasePositionAndOrientation(b, physicsClientId=client)
    assert np.abs(pb.getEulerFromQuaternion(orn)[:2]).max() < 1e-3
    deck_top = pb.getAABB(b, info["deck_roll"], physicsClientId=client)[1][2]
    assert deck_top == pytest.approx(0.13, abs=2e-3)                      # ground to deck top


def test_deck_colour_unique(client):
    b = pb.loadURDF(os.path.join(URDF, "skateboard.urdf"), physicsClientId=client)
    r = pb.loadURDF(os.path.join(URDF, "go1.urdf"), [2, 0, 0], physicsClientId=client)
    deck = [i[0] for i in _joints(b, client) if i[1] == b"deck_roll"][0]
    colours = {}
    for body in (b, r):
        for v in pb.getVisualShapeData(body, physicsClientId=client):
            colours.setdefault(tuple(np.round(v[7], 3)), []).append((body, v[1]))
    deck_colour = [c for c, owners in colours.items() if (b, deck) in owners][0]
    assert colours[deck_colour] == [(b, deck)]
    # and it stands apart in hue from everything else (the camera filters by HSV)
    import colorsys
    hue = colorsys.rgb_to_hsv(*deck_colour[:3])[0]
    for c in colours:
        if c != deck_colour and colorsys.rgb_to_hsv(*c[:3])[1] > 0.2:
            assert abs(colorsys.rgb_to_hsv(*c[:3])[0] - hue) > 0.1
