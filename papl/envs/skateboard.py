"""Skateboard dynamics of the paper's Sec. III, as batched numpy functions.

Frames (paper Sec. II): W world, S skateboard frame (the board's base link: x forward,
y left, z up, at axle height), D deck (rolls about S's x axis by psi_D).

Sign convention (stated once, used everywhere):
  * ``deck_roll`` psi_D > 0 is a rotation about +x_S: the left edge rises, the deck leans
    to the RIGHT.  A rider leaning right turns the board right (negative yaw rate).
  * ``axle_yaw`` delta_i is a rotation of axle i about +z_S.  Both axles of a real board
    steer the board the same way, so relative to the deck the rear axle yaws opposite
    to the front one:  delta_F = -s_F(psi_D),  delta_R = +s_R(psi_D)  with
    s_i(psi) = arctan(gamma1_i sin(gamma2_i psi))   (Eq. 1).
    Leaning left (psi_D < 0) gives delta_F > 0 and delta_R < 0: the front wheels head left,
    the rear wheels head right, and a rolling board turns left (positive yaw rate).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from papl.assets.build_urdf import BOARD

STEER_SIGN = np.array([-1.0, 1.0])     # front, rear: see the module docstring
WHEELBASE = BOARD["wheelbase"]         # m, between the axles (go1_facts)


def steering_magnitude(psi: np.ndarray, gamma1: np.ndarray, gamma2: np.ndarray) -> np.ndarray:
    """s_i(psi) = arctan(gamma1_i sin(gamma2_i psi)), Eq. (1); broadcasts over the last axis (front, rear)."""
    return np.arctan(gamma1 * np.sin(gamma2 * psi))


def axle_yaw_targets(deck_roll: np.ndarray, gamma1: np.ndarray, gamma2: np.ndarray) -> np.ndarray:
    """Desired (delta_F, delta_R) for deck roll psi_D (shape (N,) -> (N, 2)), Eq. (1) with the sign convention."""
    return STEER_SIGN * steering_magnitude(deck_roll[:, None], gamma1, gamma2)


def roll_for_yaw_rate(yaw_rate: np.ndarray, speed: np.ndarray, gamma1, gamma2, max_roll: float = 0.3) -> np.ndarray:
    """Deck roll psi* whose steady turn rate v (tan dF - tan dR) / L equals ``yaw_rate`` (Eq. 1 inverted;
    the speed floored at 0.2 m/s, psi* clipped to +-max_roll).  Vectorised over environments."""
    grid = np.linspace(-max_roll, max_roll, 601)
    d = axle_yaw_targets(grid, np.asarray(gamma1), np.asarray(gamma2))
    curvature = (np.tan(d[:, 0]) - np.tan(d[:, 1])) / WHEELBASE               # decreasing in psi
    want = yaw_rate / np.maximum(speed, 0.2)
    return np.interp(-want, -curvature, grid)                                 # np.interp needs increasing x


def implicit_pd_torque(q, qd, target, kp, kd, inertia, dt):
    """PD torque ``kp (target - q) - kd qd`` evaluated at the end of the step (backward Euler).

    The paper tracks the axle yaw with PD controllers (Sec. III-A); Isaac Gym's joint drives
    are implicit.  An explicit PD with the paper's damping (kd ~ 2.75 N m s/rad) on a truck
    whose yaw inertia is ~4e-3 kg m^2 is unstable at dt = 5 ms (kd dt / I ~ 3.4 > 2).  Solving
    tau = kp (target - q') - kd qd'  with  qd' = qd + dt tau / I,  q' = q + dt qd'  gives
        tau = [kp (target - q) - (kd + kp dt) qd] / [1 + dt (kd + kp dt) / I],
    which has the same static stiffness (tau = kp (target - q) at rest) and is stable for any gain.
    """
    c = kd + kp * dt
    return (kp * (target - q) - c * qd) / (1.0 + dt * c / inertia)


def bushing_torque(deck_roll, deck_roll_rate, kp, kd):
    """Restoring roll torque of the bushings, -k_P psi_D - k_D psi_D_dot (Sec. III-A).

    The rider's roll torque sum_i p_Fi^D x f_Fi^D acts through PyBullet's own foot-deck
    contacts, so it is not added here (that would count it twice)."""
    return -kp * deck_roll - kd * deck_roll_rate


@dataclass
class PropulsionParams:
    """Parameters of the propulsion model (Sec. III-B); see ``skateboard.propulsion`` in base.yaml."""
    wheel_radius: float
    tau_static: float
    mu_r: float
    c_omega: float
    epsilon: float
    axle_load_share: float
    gravity: float = 9.81


def propulsion(f_deck_S: np.ndarray, axle_yaw: np.ndarray, wheel_omega: np.ndarray,
               wheel_contact: np.ndarray, board_mass: np.ndarray, p: PropulsionParams):
    """Wheel torques of the propulsion model, Sec. III-B.

    Args:
        f_deck_S: (N, 3) net force on the deck in S, f_D^S = -sum_{feet on deck} f_Fi^S + m_S g^S
            (plus any external push on the deck).
        axle_yaw: (N, 2) delta_F, delta_R.
        wheel_omega: (N, 4) wheel spin rates, order front-left, front-right, rear-left, rear-right.
        wheel_contact: (N, 4) bool, the wheel touches the ground.
        board_mass: (N,) m_S.

    Returns:
        tau_net: (N, 4) torque on each wheel joint, tau_ext - tau_fric.
        tau_ext: (N, 4) external torque per wheel (r/2 f_drive_i on a wheel touching the ground).
        tau_fric: (N, 4) friction torque per wheel.
        f_drive: (N, 2) projected deck force per axle (already scaled by the axle load share).

    Conventions (documented in docs/physics.md):
      * d_i^S = (cos delta_i, sin delta_i, 0) is the rolling direction of axle i;
        f_drive_i = share * f_D^S . d_i.  Each axle carries ``axle_load_share`` (1/2) of the deck
        force: with the paper's tau_ext = r/2 f_drive per wheel and the full force on both axles,
        the board would be driven by twice the push.
      * A wheel off the ground gets neither tau_ext nor rolling resistance (no load on it); its
        bearing's viscous term c_omega omega stays.
      * tau_fric follows the paper's piecewise law: below epsilon, static friction holds up to
        tau_static against tau_ext; above it, c_omega omega + r mu_r m_S |g| sign(omega).
    """
    d = np.stack([np.cos(axle_yaw), np.sin(axle_yaw)], axis=-1)            # (N, 2, 2)
    f_drive = p.axle_load_share * np.einsum("nk,nak->na", f_deck_S[:, :2], d)   # (N, 2)
    tau_axle = 0.5 * p.wheel_radius * f_drive                                 # r/2 f_drive_i
    tau_ext = np.repeat(tau_axle, 2, axis=1) * wheel_contact                  # (N, 4): FL, FR, RL, RR
    slow = np.abs(wheel_omega) < p.epsilon
    static = np.minimum(np.abs(tau_ext), p.tau_static) * np.sign(tau_ext)
    rolling = p.wheel_radius * p.mu_r * board_mass[:, None] * p.gravity * np.sign(wheel_omega) * wheel_contact
    dynamic = p.c_omega * wheel_omega + rolling
    tau_fric = np.where(slow, static, dynamic)
    return tau_ext - tau_fric, tau_ext, tau_fric, f_drive


def predict_rolling_speed(v0: float, push: float, seconds: float, board_mass: float, wheel_inertia: float,
                          p: PropulsionParams, n_wheels: int = 4, dt: float = 1e-4) -> float:
    """Speed of a board on level ground after ``seconds``, by Newton's law with the friction model.

    m_eff dv/dt = F_push - sum_j tau_fric_j / r, with m_eff = m_S + n I_w / r^2 (the wheels spin
    up with the board) and tau_fric as in ``propulsion`` (static phase included).  Integrated
    with a fine explicit step; this is the reference the simulator is checked against."""
    r = p.wheel_radius
    m_eff = board_mass + n_wheels * wheel_inertia / r ** 2
    v = v0
    for _ in range(int(round(seconds / dt))):
        omega = v / r
        tau_ext = 0.5 * r * p.axle_load_share * push       # per wheel, as in ``propulsion``
        if abs(omega) < p.epsilon:
            tau_f = min(abs(tau_ext), p.tau_static) * np.sign(tau_ext)
        else:
            tau_f = p.c_omega * omega + r * p.mu_r * board_mass * p.gravity * np.sign(omega)
        # The propulsion path carries n tau_ext / r = push exactly (two axles x share 1/2).
        v += dt * (n_wheels * (tau_ext - tau_f) / r) / m_eff
    return float(v)
