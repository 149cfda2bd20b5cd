"""Go1 kinematics the environment needs: joint order, leg sides, the crouching posture q0."""
from __future__ import annotations

import numpy as np

from papl.assets.build_urdf import GO1, LEGS

JOINT_NAMES = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "thigh", "calf"))
FOOT_NAMES = tuple(f"{leg}_foot" for leg in LEGS)
THIGH_NAMES = tuple(f"{leg}_thigh" for leg in LEGS)
CALF_NAMES = tuple(f"{leg}_calf" for leg in LEGS)
LEFT_FEET = np.array([leg[1] == "L" for leg in LEGS])           # F_left: FL, RL
RIGHT_FEET = ~LEFT_FEET                                          # F_right: FR, RR
LEFT_JOINTS = np.repeat(LEFT_FEET, 3)                             # J_left
RIGHT_JOINTS = ~LEFT_JOINTS


JOINT_LOWER = np.array([GO1["hip_range"][0], GO1["thigh_range"][0], GO1["calf_range"][0]] * 4)
JOINT_UPPER = np.array([GO1["hip_range"][1], GO1["thigh_range"][1], GO1["calf_range"][1]] * 4)


def leg_ik(forward: float, lateral: float, down: float) -> np.ndarray:
    """Closed-form inverse kinematics of a Go1 LEFT leg (mirror ``lateral`` for a right leg).

    The foot target is given relative to the hip joint, in the trunk frame: ``forward`` along x,
    ``lateral`` along +y (outward for a left leg), ``down`` below the hip joint.  Leg model
    (go1_facts): hip roll about x, then the thigh joint offset w = 0.08 m along the rolled y
    axis, then a sagittal two-link leg (thigh and calf, both L = 0.213 m) in the rolled plane.
      * Hip roll a: the point (w, -l) of the rolled (y, z) plane must land on (lateral, -down);
        rotation preserves length, so l = sqrt(lateral^2 + down^2 - w^2) and a is the angle
        between the two directions.
      * Sagittal: the foot at (forward, -l) from the thigh joint, d = |(forward, l)|:
        calf = -2 acos(d / 2L), thigh = acos(d / 2L) + atan2(-forward, l).
    Returns (hip, thigh, calf)."""
    L, w = GO1["link_length"], GO1["thigh_offset"]
    l2 = lateral ** 2 + down ** 2 - w ** 2
    if l2 <= 0:
        raise ValueError(f"foot target (lateral {lateral}, down {down}) is inside the hip offset")
    l = np.sqrt(l2)
    a = np.arctan2(lateral, down) - np.arctan2(w, l)
    d = np.hypot(forward, l)
    if d >= 2 * L:
        raise ValueError(f"foot target {d:.3f} m from the thigh joint is out of reach (2L = {2 * L})")
    alpha = np.arccos(d / (2 * L))
    return np.array([a, alpha + np.arctan2(-forward, l), -2 * alpha])


def posture(feet: dict) -> np.ndarray:
    """q (12) from per-leg foot targets {leg: (forward, outward, down)} relative to each hip joint."""
    q = []
    for leg in LEGS:
        fwd, out, down = feet[leg]
        hip, thigh, calf = leg_ik(fwd, GO1["thigh_offset"] + out, down)
        q += [hip if leg[1] == "L" else -hip, thigh, calf]
    q = np.array(q)
    if np.any(q < JOINT_LOWER) or np.any(q > JOINT_UPPER):
        raise ValueError(f"posture {np.round(q, 3)} violates the joint limits")
    return q


def postures(targets: np.ndarray) -> np.ndarray:
    """q (N, 12) from (N, 4, 3) foot targets (forward, outward, down) from each hip, legs in LEGS order."""
    return np.array([posture({leg: tuple(t[i]) for i, leg in enumerate(LEGS)}) for t in np.asarray(targets)])


def crouch_posture(hip_to_foot: float, foot_inset: float) -> np.ndarray:
    """Nominal crouching posture q0 (paper Sec. IV-A), by closed-form leg IK (``leg_ik``).

    Each foot is placed straight below its hip joint in x (the four feet stand at
    x = +-0.1881 m, well inside the 0.69 m deck), ``hip_to_foot`` below the hip joint, and
    ``foot_inset`` closer to the body's centre line than the thigh joint's lateral offset
    (0.0468 + 0.08 = 0.127 m): with the default 0.035 m the feet stand at |y| = 0.092 m, 4 cm
    inside the 0.135 m half-width of the deck.  The standing Go1 has hip_to_foot ~ 0.28 m;
    0.22 m is the crouch: knees bent, body ~0.25 m above the deck.
    """
    L = GO1["link_length"]
    if not 0.05 < hip_to_foot < 2 * L:
        raise ValueError(f"robot.crouch.hip_to_foot must be in (0.05, {2 * L}) m, got {hip_to_foot}")
    return posture({leg: (0.0, -float(foot_inset), float(hip_to_foot)) for leg in LEGS})
