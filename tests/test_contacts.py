"""How PyBullet reports contact forces, and that SkateWorld reads them the way that holds."""
import numpy as np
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
