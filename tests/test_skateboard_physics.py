"""Every law of the paper's Sec. III, checked in the simulator (and the formulas on known values)."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pybullet as pb
import pytest

from papl.assets.build_urdf import BOARD
from papl.config import load_config
from papl.envs import skateboard as sk
from papl.envs.world import SkateWorld, contact_rows

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def check(*args):
    """Run scripts/check_skateboard.py as a user would and parse its JSON."""
    out = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "check_skateboard.py"), *map(str, args)],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


# ----------------------------------------------------------------- Eq. (1): steering
def test_steering_law_values():
    psi = np.array([math.radians(10.0)])
    d = np.degrees(sk.axle_yaw_targets(psi, np.array([1.0, 0.7]), np.array([1.12, 0.9])))[0]
    assert d[0] == pytest.approx(-11.0, abs=0.05) and d[1] == pytest.approx(6.2, abs=0.1)   # paper Sec. IV-D


@pytest.mark.parametrize("roll", [10.0, -10.0])
def test_held_roll_settles_axles_at_paper_angles(roll):
    r = check("--roll-deg", roll, "--seconds", 1.0)
    sign = math.copysign(1.0, roll)
    assert r["front_yaw_deg"] == pytest.approx(-sign * 11.0, abs=0.5)
    assert r["rear_yaw_deg"] == pytest.approx(sign * 6.2, abs=0.5)
    assert abs(r["speed"]) < 0.01                     # a board at rest stays at rest while steering


def test_deck_rolled_left_turns_rolling_board_left():
    left = check("--roll-deg", -10, "--coast-speed", 1.0, "--seconds", 2.0)
    right = check("--roll-deg", 10, "--coast-speed", 1.0, "--seconds", 2.0)
    assert left["yaw_rate"] > 0.3 and right["yaw_rate"] < -0.3          # z up: positive = left turn
    assert left["lateral_drift"] > 0.3                                   # it curves to the left (+y of S0)
    # the turn rate is the two-axle kinematic rate v (tan dF - tan dR) / L
    assert left["yaw_rate"] == pytest.approx(left["yaw_rate_kinematic"], rel=0.15)


def test_implicit_pd_has_pd_statics_and_is_stable_with_paper_gains():
    # statics: at rest it gives kp (target - q)
    assert sk.implicit_pd_torque(0.0, 0.0, 0.1, 47.5, 2.75, 0.0037, 0.005) == pytest.approx(
        47.5 * 0.1 / (1 + 0.005 * (2.75 + 47.5 * 0.005) / 0.0037), rel=1e-9)
    # stability: integrate a single joint with the truck inertia; the explicit PD diverges, this does not
    def run(implicit):
        q, qd = 0.0, 0.0
        for _ in range(400):
            tau = sk.implicit_pd_torque(q, qd, 0.2, 47.5, 2.75, 0.0037, 0.005) if implicit \
                else 47.5 * (0.2 - q) - 2.75 * qd
            qd += 0.005 * tau / 0.0037
            q += 0.005 * qd
        return q
    assert run(True) == pytest.approx(0.2, abs=1e-3)
    assert not abs(run(False) - 0.2) < 1.0


# ----------------------------------------------------------------- Eqs. (2)-(3): deck roll
def _one_board(**over):
    cfg = load_config("base", over or None)
    w = SkateWorld(cfg, 1, with_robot=False)
    w.reset_board(0, [0, 0, BOARD["wheel_radius"]], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0])
    for _ in range(40):
        w.substep(None)
    return w


def test_bushing_free_roll_follows_spring_damper_law():
    """Released from psi0, the deck obeys I psi'' = -kP psi - kD psi' + m g h sin(psi) (its own weight)."""
    w = _one_board()
    psi0 = 0.15
    pb.resetJointState(w.boards[0], w.board_joints[0], psi0, 0.0, physicsClientId=w.client)
    w.board_q[0, 0] = psi0
    kp, kd = w.board_params.bushing_kp[0], w.board_params.bushing_kd[0]
    deck_com = pb.getDynamicsInfo(w.boards[0], w.deck_link, physicsClientId=w.client)[3]
    h, m, I = deck_com[2], w.nominal_deck_mass, w.deck_roll_inertia
    sim, ref = [], []
    psi, psid = psi0, 0.0
    for _ in range(120):
        w.substep(None)
        sim.append(w.board_q[0, 0])
        for _ in range(50):                               # reference: the same law at dt / 50
            acc = (-kp * psi - kd * psid + m * 9.81 * h * math.sin(psi)) / I
            psid += acc * w.dt / 50
            psi += psid * w.dt / 50
        ref.append(psi)
    sim, ref = np.array(sim), np.array(ref)
    assert np.abs(sim - ref).max() < 0.05 * psi0             # same trajectory within 5 % of the amplitude
    # the nominal bushing is near critical damping (zeta ~ 0.9): it returns without ringing
    assert abs(sim[-20:]).max() < 0.05 * psi0 and sim.min() > -0.1 * psi0


def test_rider_roll_torque_comes_through_contacts_once():
    """A weight on one side of the deck: at rest the bushing balances sum p x f of the contacts (Eq. 2)."""
    w = _one_board()
    c = w.client
    box = pb.createMultiBody(2.0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.05, 0.03, 0.02], physicsClientId=c),
                             basePosition=[0.0, 0.08, 0.13 + 0.021], physicsClientId=c)
    pb.setCollisionFilterGroupMask(box, -1, 1 << int(w.env_bits[0]), 1 | (1 << int(w.env_bits[0])), physicsClientId=c)
    for _ in range(600):
        w.substep(None)
    psi = w.board_q[0, 0]
    bA, bB, lA, lB, pos, F = contact_rows(c)
    pivot = np.array(pb.getLinkState(w.boards[0], w.deck_link, physicsClientId=c)[4])   # joint frame = roll axis
    tau = np.zeros(3)
    n_pts = 0
    for i in range(len(bA)):                             # the force on the deck, sum p^D x f^D (Eq. 2)
        if {bA[i], bB[i]} == {box, w.boards[0]}:
            f_deck = F[i] if bA[i] == w.boards[0] else -F[i]
            tau += np.cross(pos[i] - pivot, f_deck)
            n_pts += 1
    assert n_pts, "the weight must rest on the deck"
    R_S = w.board_R[0]
    tau_x = (R_S.T @ tau)[0]
    deck_com = pb.getDynamicsInfo(w.boards[0], w.deck_link, physicsClientId=c)[3]
    gravity_tau = w.nominal_deck_mass * 9.81 * deck_com[2] * math.sin(psi)
    bushing = -w.board_params.bushing_kp[0] * psi
    assert psi < -0.02                                     # the weight on the left rolls the deck left
    assert bushing + tau_x + gravity_tau == pytest.approx(0.0, abs=0.03 * abs(bushing))


# ----------------------------------------------------------------- Sec. III-B: propulsion
def test_propulsion_formula_static_and_dynamic_branches():
    p = sk.PropulsionParams(wheel_radius=0.028, tau_static=0.01, mu_r=0.002, c_omega=2e-5, epsilon=0.5,
                            axle_load_share=0.5)
    f = np.array([[10.0, 0.0, -100.0], [0.4, 0.0, 0.0], [10.0, 0.0, 0.0]])
    yaw = np.zeros((3, 2)); yaw[2] = [0.3, -0.3]
    omega = np.array([[40.0] * 4, [0.0] * 4, [0.0] * 4])
    net, ext, fric, drive = sk.propulsion(f, yaw, omega, np.ones((3, 4), bool), np.full(3, 5.0), p)
    assert drive[0] == pytest.approx([5.0, 5.0])                    # half of f_x on each axle
    assert ext[0] == pytest.approx([0.014 * 5.0] * 4)               # r/2 f_drive per wheel
    assert fric[0] == pytest.approx([2e-5 * 40 + 0.028 * 0.002 * 5.0 * 9.81] * 4)
    assert net[1] == pytest.approx([0.0] * 4)                      # below tau_static: held
    assert ext[2] == pytest.approx([0.014 * 5 * math.cos(0.3)] * 4)  # projected on d_i = (cos, sin)
    off = sk.propulsion(f, yaw, omega, np.zeros((3, 4), bool), np.full(3, 5.0), p)[1]
    assert np.all(off == 0)                                          # no ground contact, no drive


def test_push_matches_newton_with_friction_model():
    r = check("--push-force", 20, "--seconds", 1.0)
    assert r["speed"] == pytest.approx(r["predicted_speed"], rel=0.15)
    # and the prediction is Newton's: about F t / m_eff less the small friction
    assert r["predicted_speed"] == pytest.approx(20 * 1.0 / (r["board_mass"] + 4 * 3.92e-5 / 0.028 ** 2), rel=0.05)


def test_push_is_counted_once():
    with_model = check("--push-force", 20, "--seconds", 1.0)
    free = check("--push-force", 20, "--seconds", 1.0, "--no-propulsion")
    # free wheels (engine alone) give Newton without friction; the model must not add a second push
    assert with_model["speed"] < free["speed"] * 1.02
    assert with_model["speed"] > free["speed"] * 0.9


def test_static_friction_holds_a_small_push():
    r = check("--push-force", 1.0, "--seconds", 1.0)      # 1 N < 4 tau_static / r = 1.43 N
    assert abs(r["speed"]) < 0.005


def test_coasting_decelerates_at_rolling_resistance_rate():
    r = check("--coast-speed", 2.0, "--seconds", 2.0)
    assert r["deceleration"] > 0.02                       # it does slow down
    assert r["deceleration"] == pytest.approx(r["predicted_deceleration"], rel=0.15)


def test_sideways_push_does_not_slide():
    r = check("--side-force", 20, "--seconds", 1.0)
    assert abs(r["lateral_drift"]) < 0.005


def _momentum_x(w, k=0):
    c, total = w.client, 0.0
    for body in (w.robots[k], w.boards[k]):
        v, _ = pb.getBaseVelocity(body, physicsClientId=c)
        total += pb.getDynamicsInfo(body, -1, physicsClientId=c)[0] * v[0]
        n = pb.getNumJoints(body, physicsClientId=c)
        for l, st in enumerate(pb.getLinkStates(body, list(range(n)), computeLinkVelocity=1, physicsClientId=c)):
            total += pb.getDynamicsInfo(body, l, physicsClientId=c)[0] * st[6][0]
    return total


def test_rider_forces_on_deck_conserve_momentum():
    """The rider's forces on the deck are internal: robot + board keep their horizontal momentum
    (up to the small rolling resistance).  A propulsion model that counted the push twice would
    create momentum from nothing."""
    from papl.envs.skate_env import SkateEnv
    import torch
    cfg = load_config("base", {"domain_rand": {"mode": "nominal"}})
    env = SkateEnv(cfg, num_envs=1)
    w = env.world
    p0 = _momentum_x(w)
    peak_board = 0.0
    impulse_bound = 0.0
    for _ in range(25):                                   # 0.5 s: the robot lands and rocks
        env.step(torch.zeros(1, 12))
        peak_board = max(peak_board, abs(env.frames["board_vel_S"][0, 0]))
        impulse_bound += env.dt * 4 * (w.prop.tau_static + np.abs(w.tau_fric[0]).max()) / w.prop.wheel_radius
    p1 = _momentum_x(w)
    assert peak_board > 0.02                              # the board does move under the rocking rider
    assert abs(p1 - p0) < impulse_bound + 0.05 * peak_board * w.nominal_board_mass
    env.close()
