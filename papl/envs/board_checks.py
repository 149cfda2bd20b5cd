"""The laws of the paper's Sec. III run as experiments on an empty board in the simulator.

Used by ``scripts/check_skateboard.py`` (and through it by the tests).  Each experiment
builds a one-board ``SkateWorld`` with nominal parameters (the centre of Table I's
training ranges), runs it, and returns what it measured beside what the law predicts.
"""
from __future__ import annotations

import math

import numpy as np

from papl.assets.build_urdf import BOARD
from papl.config import Config
from papl.envs import skateboard as sk
from papl.envs.world import SkateWorld


def _world(cfg: Config, propulsion: bool, deck_roll: float | None) -> SkateWorld:
    cfg.skateboard.propulsion.enabled = bool(propulsion)
    w = SkateWorld(cfg, 1, with_robot=False)
    if deck_roll is not None:
        # Hold the deck from the first step: a step change of the held angle would put a
        # huge torque on the frame S for one step, which no rider can produce.
        w.deck_roll_hold = np.array([deck_roll])
    w.reset_board(0, [0.0, 0.0, BOARD["wheel_radius"]], [0, 0, 0, 1], [0, 0, 0], [0, 0, 0],
                  deck_roll=deck_roll or 0.0)
    for _ in range(40):                          # settle on the wheels
        w.substep(None)
    return w


def _speed(w: SkateWorld) -> tuple[float, float, float]:
    s = w.read_full_state()
    v_S = w.board_R[0].T @ s["board_vel"][0]
    return float(v_S[0]), float(v_S[1]), float(s["board_angvel"][0][2])


def run(cfg: Config, roll_deg: float | None = None, push_force: float | None = None,
        coast_speed: float | None = None, side_force: float | None = None, seconds: float = 1.0,
        propulsion: bool = True) -> dict:
    w = _world(cfg, propulsion, None if roll_deg is None else math.radians(roll_deg))
    steps = int(round(seconds / w.dt))
    out: dict = {"seconds": seconds, "propulsion": propulsion, "board_mass": w.nominal_board_mass,
                 "wheel_radius": w.prop.wheel_radius, "friction": {
                     "tau_static": w.prop.tau_static, "mu_r": w.prop.mu_r, "c_omega": w.prop.c_omega,
                     "epsilon": w.prop.epsilon, "axle_load_share": w.prop.axle_load_share}}
    if coast_speed is not None:
        w.reset_board(0, [0.0, 0.0, BOARD["wheel_radius"]], [0, 0, 0, 1], [coast_speed, 0, 0], [0, 0, 0],
                      deck_roll=w.deck_roll_hold[0] if w.deck_roll_hold is not None else 0.0,
                      wheel_omega=coast_speed / BOARD["wheel_radius"])
    start, R0 = w.board_pos[0].copy(), w.board_R[0].copy()
    v_start = _speed(w)[0]
    if push_force is not None:
        w.ext_deck_force_W[0] = [push_force, 0.0, 0.0]
    if side_force is not None:
        w.ext_deck_force_W[0, 1] = side_force
    yaw_rates = []
    for i in range(steps):
        w.substep(None)
        if i >= steps // 2:
            yaw_rates.append(_speed(w)[2])
    vx, vy, wz = _speed(w)
    drift_S = R0.T @ (w.board_pos[0] - start)             # in the board's starting frame S_0
    out.update(speed=vx, lateral_speed=vy, yaw_rate=float(np.mean(yaw_rates)) if yaw_rates else wz,
               displacement=float(drift_S[0]), lateral_drift=float(drift_S[1]))
    if roll_deg is not None:
        psi = math.radians(roll_deg)
        target = sk.axle_yaw_targets(np.array([psi]), w.gamma1, w.gamma2)[0]
        dF, dR = w.board_q[0, 1], w.board_q[0, 2]
        # Kinematic turn rate of a board on two steered axles: v (tan dF - tan dR) / wheelbase.
        out["yaw_rate_kinematic"] = vx * (math.tan(dF) - math.tan(dR)) / BOARD["wheelbase"]
        out.update(roll_deg=roll_deg, deck_roll_deg=math.degrees(w.board_q[0, 0]), front_yaw_deg=math.degrees(dF),
                   rear_yaw_deg=math.degrees(dR), front_yaw_law_deg=math.degrees(target[0]),
                   rear_yaw_law_deg=math.degrees(target[1]))
    if propulsion and (push_force is not None or coast_speed is not None):
        out["predicted_speed"] = sk.predict_rolling_speed(v_start, push_force or 0.0, seconds, w.nominal_board_mass,
                                                          w.wheel_inertia, w.prop)
        out["start_speed"] = v_start
        if push_force is None:
            out["deceleration"] = (v_start - vx) / seconds
            out["predicted_deceleration"] = (v_start - out["predicted_speed"]) / seconds
    w.close()
    return out
