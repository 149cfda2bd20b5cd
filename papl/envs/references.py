"""The reference postures of the reward table (Table III): p^carving, p^pushing, q^carving, q^pushing.

Defined here once, in the skateboard frame S (origin at axle height in the board's centre,
x forward, y left, z up).  Heights in S: the deck top is at 0.13 - r = 0.102 m, so a foot
(sphere, radius 0.02) standing on the deck has its centre at z = 0.122; on the ground at
z = 0.02 - r = -0.008.

CARVING: all four feet on the deck (r3, r6), the robot in its crouch q0 at the deck's centre:
  the body straight above the board centre at z = 0.122 + hip_to_foot, feet under the hips
  (x = +-0.1881) and ``foot_inset`` inside the thigh offset (|y| = 0.127 - inset).
PUSHING: right feet on the deck, left feet on the ground beside it (r3, r6, r7: the left
  legs swing and kick, so r3 weighs their x error only 0.2).  The body stays level (r8) and
  moves ``body_y`` to the left so that the right feet stay on the deck's right half and the
  left feet land ``left_foot_out`` outside the thigh offset, clear of the deck's left edge
  (0.135 m) by more than a foot radius; the right legs shorten and the left legs reach the
  ground, 0.13 m lower.  q^pushing follows by the same leg IK as q0.  With ``right_foot_in`` the
  right feet stand that far inside their thigh offset: the same ``body_y`` shifted by it keeps the
  feet where they were and moves the trunk over the deck (issue 11, session 8: with a left foot
  lifted, the trunk at 0.06 m is ~1 cm inside the triangle of the three others; at 0 it is ~6 cm in).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from papl.assets.build_urdf import BOARD, GO1, LEGS
from papl.envs.robot import posture, postures

FOOT_RADIUS = GO1["foot_radius"]
FOOT_ON_DECK_Z = BOARD["deck_top"] - BOARD["wheel_radius"] + FOOT_RADIUS      # 0.122 in S
FOOT_ON_GROUND_Z = FOOT_RADIUS - BOARD["wheel_radius"]                         # -0.008 in S
HIP_XY = np.array([[s * GO1["hip_offset"][0], t * GO1["hip_offset"][1]]
                   for s, t in ((1, -1), (1, 1), (-1, -1), (-1, 1))])         # FR, FL, RR, RL
LEFT = np.array([leg[1] == "L" for leg in LEGS])


@dataclass
class References:
    body_carving: np.ndarray     # (3,) p^carving_B in S
    body_pushing: np.ndarray     # (3,) p^pushing_B in S
    feet_carving: np.ndarray     # (4, 2) p^carving_F,xy in S
    feet_pushing: np.ndarray     # (4, 2) p^pushing_F,xy in S
    q_carving: np.ndarray        # (12,)
    q_pushing: np.ndarray        # (12,)


def pushing_feet(body_height: float, left_foot_out: float, right_foot_in: float = 0.0,
                 lifted: str | None = None, lift: float = 0.0) -> dict:
    """The PUSHING pose's foot targets for ``robot.posture`` ({leg: (forward, outward, down)} from each
    hip): right feet on the deck ``right_foot_in`` inside their thigh offset, left feet on the ground
    ``left_foot_out`` outside theirs; the left leg ``lifted`` (FL or RL) raised by ``lift``."""
    return {leg: ((0.0, -right_foot_in, body_height - FOOT_ON_DECK_Z) if leg[1] == "R" else
                  (0.0, left_foot_out, body_height - FOOT_ON_GROUND_Z - (lift if leg == lifted else 0.0)))
            for leg in LEGS}


def build_references(hip_to_foot: float, foot_inset: float, body_y: float, body_height: float,
                     left_foot_out: float, right_foot_in: float = 0.0) -> References:
    w = GO1["thigh_offset"]
    side = np.where(LEFT, 1.0, -1.0)
    # CARVING
    body_c = np.array([0.0, 0.0, FOOT_ON_DECK_Z + hip_to_foot])
    feet_c = HIP_XY + np.stack([np.zeros(4), side * (w - foot_inset)], 1)
    q_c = posture({leg: (0.0, -foot_inset, hip_to_foot) for leg in LEGS})
    # PUSHING: body level at (0, body_y, body_height); right feet right_foot_in inside their thigh
    # joints on the deck (0: straight below), left feet left_foot_out further out, on the ground.
    body_p = np.array([0.0, body_y, body_height])
    out = np.where(LEFT, left_foot_out, -right_foot_in)
    feet_p = HIP_XY + np.stack([np.zeros(4), side * (w + out)], 1) + [0.0, body_y]
    q_p = posture(pushing_feet(body_height, left_foot_out, right_foot_in))
    half_width = BOARD["deck_size"][1] / 2
    if np.any(np.abs(feet_p[~LEFT, 1]) > half_width - FOOT_RADIUS):
        raise ValueError("pushing reference: a right foot would not stand on the deck")
    if np.any(feet_p[LEFT, 1] < half_width + FOOT_RADIUS):
        raise ValueError("pushing reference: a left foot would touch the deck instead of the ground")
    return References(body_c, body_p, feet_c, feet_p, q_c, q_p)


def stroke_targets(s: np.ndarray, amplitude: float, duty: float, lift: float, center: float = 0.0) -> tuple:
    """A left foot's push stroke at stroke phase ``s`` (any real; taken mod 1): (forward offset from
    its PUSHING place, height above the ground, stance).  Stance (s < duty): down, sweeping back
    from center + amplitude to center - amplitude; swing: lifted by up to ``lift`` (a half sine),
    coming forward.  A foot ahead of its hip brakes the body (its leg force points back), one behind
    it drives the body: a push sweeps behind the hip (center < 0)."""
    s = np.mod(s, 1.0)
    stance = s < duty
    u = np.where(stance, s / duty, (s - duty) / (1.0 - duty))
    forward = center + np.where(stance, amplitude * (1.0 - 2.0 * u), amplitude * (2.0 * u - 1.0))
    height = np.where(stance, 0.0, lift * np.sin(np.pi * u))
    return forward, height, stance


def stroke_phase(phase: np.ndarray, strokes: float) -> np.ndarray:
    """The stroke clock of the pushing-stroke aid: ``strokes`` strokes over PUSHING's window
    [1.2 pi, 1.8 pi] of phi (Sec. IV-A), starting at its beginning; read from phi, so the policy
    sees it through Phi = (cos phi, sin phi)."""
    return strokes * (np.asarray(phase) - 1.2 * np.pi) / (0.6 * np.pi)


def _feet_3d(refs: References) -> tuple:
    """CARVING's and PUSHING's feet (4, 3) in S: their xy references at the height of a foot standing on
    the deck (every CARVING foot, PUSHING's right feet) or on the ground (PUSHING's left feet)."""
    carving = np.concatenate([refs.feet_carving, np.full((4, 1), FOOT_ON_DECK_Z)], 1)
    pushing = np.concatenate([refs.feet_pushing, np.where(LEFT, FOOT_ON_GROUND_Z, FOOT_ON_DECK_Z)[:, None]], 1)
    return carving, pushing


COM_OFFSET_SCALES = (1.0, 0.75, 0.5, 0.25, 0.0)     # tried in turn where a moved posture is out of reach


def references_from_config(cfg) -> References:
    """The references of a task config (``robot.crouch``, ``rewards.pushing``)."""
    rp = cfg.rewards.pushing
    return build_references(cfg.robot.crouch.hip_to_foot, cfg.robot.crouch.foot_inset, rp.body_y, rp.body_height,
                            rp.left_foot_out, rp.right_foot_in)


def _transition_progress(phase) -> tuple:
    """(phase mod 2 pi, in the dismount window, in the mount window, progress u in [0, 1] through the window
    (0 outside both), the PUSHING reference's weight in the body there: u through a dismount, 1 - u through a
    mount, 0 outside)."""
    phase = np.mod(np.asarray(phase, float), 2 * np.pi)
    dismount = (phase >= 0.8 * np.pi) & (phase < 1.2 * np.pi)
    mount = in_mount_window(phase)
    u = np.where(dismount, (phase - 0.8 * np.pi) / (0.4 * np.pi),
                 np.where(mount, np.mod(phase - 1.8 * np.pi, 2 * np.pi) / (0.4 * np.pi), 0.0))
    u = np.clip(u, 0.0, 1.0)
    return phase, dismount, mount, u, np.where(dismount, u, np.where(mount, 1.0 - u, 0.0))


def pushing_weight(phase) -> np.ndarray:
    """How far the body's reference is PUSHING's at ``phase`` (N,): 0 in CARVING, 1 in PUSHING, rising through
    the dismount and falling through the mount with the window's progress, as ``transition_references``' body."""
    phase, _, _, _, w_body = _transition_progress(phase)
    return np.where((phase >= 1.2 * np.pi) & (phase < 1.8 * np.pi), 1.0, w_body)


def com_shifted_postures(refs: References, offset: np.ndarray) -> tuple:
    """r4's joint references (N, 12) of CARVING and PUSHING with the body moved by ``offset`` (N, 3) in S
    from its references and the feet kept on theirs (``rewards.com_references``: the trunk moved against
    Table I's CoM shift), by ``robot.postures``' leg IK, the trunk level; a zero offset gives
    ``refs.q_carving`` and ``refs.q_pushing``.  Where a moved posture is beyond the joint limits or the
    leg's reach (PUSHING's left legs, already stretched to the ground, when the trunk moves right), that
    row's offset is scaled down by the first of ``COM_OFFSET_SCALES`` that both postures allow.
    Returns (q_carving, q_pushing, the offset used (N, 3))."""
    offset = np.asarray(offset, float).reshape(-1, 3)
    carving, pushing = _feet_3d(refs)

    def both(off):
        n = len(off)
        return (postures(hip_targets(refs.body_carving + off, np.broadcast_to(carving, (n, 4, 3)).copy())),
                postures(hip_targets(refs.body_pushing + off, np.broadcast_to(pushing, (n, 4, 3)).copy())))
    try:
        return (*both(offset), offset.copy())
    except ValueError:
        pass
    q_c, q_p, used = np.zeros((len(offset), 12)), np.zeros((len(offset), 12)), np.zeros_like(offset)
    for k, off in enumerate(offset):                      # resets only: a few rows, each tried in turn
        for s in COM_OFFSET_SCALES:
            try:
                (c,), (p,) = both(s * off[None])
            except ValueError:
                continue
            q_c[k], q_p[k], used[k] = c, p, s * off
            break
    return q_c, q_p, used


def in_mount_window(phase) -> np.ndarray:
    """Whether ``phase`` (any real; taken mod 2 pi) is in the mount window [1.8 pi, 0.2 pi) of Sec. IV-A."""
    phase = np.mod(np.asarray(phase, float), 2 * np.pi)
    return (phase >= 1.8 * np.pi) | (phase < 0.2 * np.pi)


def _left_steps(u: np.ndarray) -> np.ndarray:
    """(N, 4) progress of each foot's step through a TRANSITION window of progress ``u`` (N,): FL steps in
    the first half, RL in the second (0 before its step, 1 after it; the right feet's columns unused)."""
    start = np.where(LEFT, np.where(np.array([leg[0] == "F" for leg in LEGS]), 0.0, 0.5), 0.0)   # FL, RL
    return np.clip((u[:, None] - start) / 0.5, 0.0, 1.0)


def grounded_left_feet(phase) -> np.ndarray:
    """(N, 4) bool: the left feet whose ``transition_references`` reference is their PUSHING place on the
    ground, fixed in S: a dismount's FL (RL) once it has stepped down, a mount's RL (FL) before it steps up.
    A foot standing on the ground moves back in S as fast as the board rolls, so holding it at a place of S
    asks for a board at rest (rewards.transition_refs.ground_x_weight weighs that x error)."""
    _, dismount, mount, u, _ = _transition_progress(phase)
    step = _left_steps(u)
    return LEFT & ((dismount[:, None] & (step >= 1.0)) | (mount[:, None] & (step <= 0.0)))


def transition_references(phase: np.ndarray, refs: References, lift: float) -> tuple:
    """The transition aid's references (base.yaml: rewards.transition_refs): the body and the feet
    move from one mode's reference to the other's through TRANSITION (Sec. IV-A: the dismount on
    [0.8 pi, 1.2 pi], CARVING -> PUSHING; the mount on [1.8 pi, 0.2 pi], PUSHING -> CARVING).
    Progress u runs 0 -> 1 through the window.  The body and the right feet move with u; the left
    feet step one after the other, FL in the first half of the window and RL in the second, each
    lifted by up to ``lift`` (a half sine) so that it clears the deck's edge.
    Returns (body (N, 3), feet (N, 4, 3)) in S, and ``in_window`` (N,); outside a window both are
    the nearest mode's references (unused: the aid only judges TRANSITION)."""
    # w_body, the weight of the PUSHING reference: rises through a dismount, falls through a mount
    phase, dismount, mount, u, w_body = _transition_progress(phase)
    step = _left_steps(u)
    w_feet = np.where(LEFT, np.where(dismount[:, None], step, np.where(mount[:, None], 1.0 - step, 0.0)),
                      w_body[:, None])
    body = (1.0 - w_body)[:, None] * refs.body_carving + w_body[:, None] * refs.body_pushing
    carving, pushing = _feet_3d(refs)
    feet = (1.0 - w_feet)[..., None] * carving + w_feet[..., None] * pushing
    moving = LEFT & (step > 0.0) & (step < 1.0)
    feet[..., 2] += np.where(moving, lift * np.sin(np.pi * step), 0.0)
    return body, feet, dismount | mount


def mode_references(phase: np.ndarray, refs: References, lift: float) -> tuple:
    """The body (N, 3) and feet (N, 4, 3) references in S at any ``phase``: PUSHING's and CARVING's in
    their modes, ``transition_references``' through the two TRANSITION windows (the left feet on the
    ground in PUSHING, on the deck in CARVING)."""
    phase = np.mod(np.asarray(phase, float), 2 * np.pi)
    body, feet, window = transition_references(phase, refs, lift)
    pushing = (phase >= 1.2 * np.pi) & (phase < 1.8 * np.pi)
    feet = np.where(pushing[:, None, None], _feet_3d(refs)[1], feet)        # outside the windows: CARVING's
    body = np.where(window[:, None], body, np.where(pushing[:, None], refs.body_pushing, refs.body_carving))
    return body, feet


def hip_targets(body: np.ndarray, feet: np.ndarray) -> np.ndarray:
    """(N, 4, 3) foot targets (forward, outward, down) from each hip joint for ``robot.posture``, from
    body (N, 3) and feet (N, 4, 3) positions in S, the trunk level and facing along x_S."""
    rel = feet - body[:, None, :]
    rel[..., :2] -= HIP_XY
    out = np.where(LEFT, 1.0, -1.0) * rel[..., 1] - GO1["thigh_offset"]
    return np.stack([rel[..., 0], out, -rel[..., 2]], -1)
