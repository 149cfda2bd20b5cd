"""Go1 kinematics the environment needs: joint order, leg sides, the crouching posture q0."""
from __future__ import annotations

import numpy as np

from papl.assets.build_urdf import GO1, LEGS

JOINT_NAMES = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "thigh", "calf"))
FOOT_NAMES = tuple(f"{leg}_foot" for leg in LEGS)
THIGH_NAMES = tuple(f"{leg}_thigh" for leg in LEGS)
LEFT_FEET = np.array([leg[1] == "L" for leg in LEGS])           # F_left: FL, RL
RIGHT_FEET = ~LEFT_FEET                                          # F_right: FR, RR
LEFT_JOINTS = np.repeat(LEFT_FEET, 3)                             # J_left
RIGHT_JOINTS = ~LEFT_JOINTS


def crouch_posture(hip_to_foot: float, foot_inset: float) -> np.ndarray:
    """Nominal crouching posture q0 (paper Sec. IV-A), by closed-form leg inverse kinematics.

    Each foot is placed straight below its hip joint in x (so that the four feet stand at
    x = +-0.1881 m, well inside the 0.69 m deck), ``hip_to_foot`` below the hip joint, and
    ``foot_inset`` closer to the body's centre line than the thigh joint's lateral offset
    (0.0468 + 0.08 = 0.127 m): with the default 0.035 m the feet stand at |y| = 0.092 m, 4 cm
    inside the 0.135 m half-width of the deck.  The standing Go1 has hip_to_foot ~ 0.28 m;
    0.22 m is the crouch: knees bent, body ~0.25 m above the deck.

    Leg model (go1_facts): hip roll about x, then a sagittal two-link leg (thigh, calf, both
    0.213 m) in the hip-rolled plane.  In that plane the foot must be at distance
    h' = sqrt(hip_to_foot^2 + inset^2) from the thigh axis, straight below it.
    """
    L = GO1["link_length"]
    h = float(hip_to_foot)
    if not 0.05 < h < 2 * L:
        raise ValueError(f"robot.crouch.hip_to_foot must be in (0.05, {2 * L}) m, got {h}")
    inset = float(foot_inset)
    # Hip roll a: foot at lateral offset (sign * (0.08 - inset)) from the hip joint, height -h.
    # With thigh offset w = 0.08 along the rolled y axis and leg length l along rolled -z:
    #   y = w cos a - l sin a... for a left leg; we solve with the rolled-plane geometry below.
    w = GO1["thigh_offset"]
    y_target = w - inset                      # lateral foot offset from the hip joint (left leg)
    # Point (w, -l) in the rolled frame rotated by a: y = w cos a + l sin a, z = w sin a - l cos a
    # Require z = -h, y = y_target:  l^2 = y_target^2 + h^2 - w^2 (distance is preserved).
    l = np.sqrt(y_target ** 2 + h ** 2 - w ** 2)
    a = np.arctan2(y_target, h) - np.arctan2(w, l)   # angle of the target minus angle of (w, l)
    # Sagittal IK for a foot straight below the thigh joint at distance l.
    c = l / (2 * L)
    thigh = np.arccos(c)
    calf = -2 * np.arccos(c)
    q = []
    for leg in LEGS:
        left = leg[1] == "L"
        q += [a if left else -a, thigh, calf]
    q = np.array(q)
    lo = np.array([GO1["hip_range"][0], GO1["thigh_range"][0], GO1["calf_range"][0]] * 4)
    hi = np.array([GO1["hip_range"][1], GO1["thigh_range"][1], GO1["calf_range"][1]] * 4)
    if np.any(q < lo) or np.any(q > hi):
        raise ValueError(f"crouch posture {np.round(q, 3)} violates the joint limits")
    return q
