"""The reward table of the paper (Table III), one small named method per term.

R_M = R_dep + R_ind.  The mode-dependent terms r1..r7 use the error column of the current
mode M(phi) (CARVING or PUSHING) and give nothing in TRANSITION.  The mode-independent terms
r8..r11 are sums of sub-terms with their own coefficients; each sub-term is its own method
here (``alignment_body_tilt``, ``safety_collision``, ...), so that tensorboard shows each one.
Every method returns the term's value *before* its scale; the scales (the table's
coefficients: 5.0 for r1, -2.0 for r6, -5e-6 for the action rate, ...) live in the task's
``rewards.scales``; the temperatures in ``rewards.temperatures``.  A term whose scale is 0 or
absent is not computed.

Conventions where the table is terse (docs/rewards.md):
  * |v| of a 2- or 3-vector is its Euclidean norm; ||q - q*||_1 is the L1 norm, as written.
  * r2 CARVING: "|p^S_B,xz|" is read as |p^S_B,x| (its z error has its own term).
  * r9, r10 norms are plain norms (not squared), as written.
  * c_i in r6 is "foot i on the deck" (the contact pattern of the table is about the deck);
    in r5 and r7 it is "foot i touches anything".
"""
from __future__ import annotations

import numpy as np

from papl.assets.build_urdf import LEGS
from papl.envs.references import (FOOT_ON_GROUND_Z, grounded_left_feet, in_mount_window, stroke_phase,
                                  stroke_targets, transition_references)
from papl.envs.robot import LEFT_FEET, LEFT_JOINTS, RIGHT_FEET, RIGHT_JOINTS
from papl.envs.skateboard import roll_for_yaw_rate


CARVING, PUSHING, TRANSITION = 0, 1, 2    # M(phi), Sec. IV-A (skate_env.motion_mode)
_LEFT_REAR = np.array([leg[0] == "R" for leg, left in zip(LEGS, LEFT_FEET) if left])   # of (FL, RL)


def _norm(x):
    return np.linalg.norm(x, axis=-1)


class RewardTerms:
    """Mixin for SkateEnv: expects ``self.frames`` (kinematics in W, S, D, B), ``self.mode``,
    ``self.refs`` (papl.envs.references), ``self.cfg.rewards`` and the world's buffers."""

    # ---------------------------------------------------------------- helpers
    def _temp(self, name):
        return self.cfg.rewards.temperatures[name]

    def _by_mode(self, carving: np.ndarray, pushing: np.ndarray) -> np.ndarray:
        """Select the CARVING or PUSHING value per environment; TRANSITION gives 0."""
        m = self._mode_now
        return np.where(m == CARVING, carving, np.where(m == PUSHING, pushing, 0.0))

    # ---------------------------------------------------------------- r1 .. r7 (mode-dependent)
    def _reward_command(self):
        """r1 = exp(-eps1 / 0.3): CARVING tracks c_omega with the deck's yaw rate; PUSHING tracks
        c_v with the deck's forward speed and keeps sideways speed and yaw rate small."""
        f, c = self.frames, self.commands
        v, w = f["deck_vel_S"], f["deck_angvel_S"]
        e_c = np.abs(c[:, 1] - w[:, 2])
        e_p = 0.6 * np.abs(c[:, 0] - v[:, 0]) + 0.2 * np.abs(v[:, 1]) + 0.2 * np.abs(w[:, 2])
        t = self._temp("command")
        self.command_tracking = (np.exp(-e_c / t), np.exp(-e_p / t))       # read by the curriculum
        return self._by_mode(*self.command_tracking)

    def _reward_body_position(self):
        """r2 = exp(-eps2 / 0.2): body over the board centre at the carving height / at p^pushing_B
        (with ``rewards.transition_refs``, TRANSITION too: |p - p^transition_B|).  Every reference is moved by
        ``com_offset`` (``rewards.com_references``; zero without it)."""
        p, r = self.frames["body_pos_S"] - self.com_offset, self.refs
        e_c = np.abs(p[:, 0]) + 0.2 * np.abs(p[:, 1]) + np.abs(p[:, 2] - r.body_carving[2])
        e_p = _norm(p - r.body_pushing)
        t = self._temp("body_position")
        value = self._by_mode(np.exp(-e_c / t), np.exp(-e_p / t))
        if self.cfg.rewards.transition_refs.enabled:                  # aid: TRANSITION has a moving reference
            body, _, _ = self._transition_refs()
            value = np.where(self._mode_now == TRANSITION, np.exp(-_norm(p - body) / t), value)
        return value

    def _reward_foot_position(self):
        """r3 = exp(-eps3 / 0.3): feet at their references in S (left feet in PUSHING: x weighed 0.2;
        with ``rewards.pushing_stroke`` the left feet's reference is a stroke, ``_left_stroke_error``;
        with ``rewards.transition_refs`` TRANSITION pays for the feet stepping between the two: xy of
        the right feet, xyz of the left feet)."""
        p, r = self.frames["foot_pos_S"][..., :2], self.refs
        e_c = _norm(p - r.feet_carving).sum(1)
        d = p - r.feet_pushing
        if self.cfg.rewards.pushing_stroke.enabled:
            e_left = self._left_stroke_error()
        else:
            e_left = (0.2 * np.abs(d[:, LEFT_FEET, 0]) + 0.8 * np.abs(d[:, LEFT_FEET, 1])).sum(1)
        e_p = _norm(d[:, RIGHT_FEET]).sum(1) + e_left
        t = self._temp("foot_position")
        value = self._by_mode(np.exp(-e_c / t), np.exp(-e_p / t))
        if self.cfg.rewards.transition_refs.enabled:                  # aid: the feet step through TRANSITION
            _, feet, _ = self._transition_refs()
            q = self.frames["foot_pos_S"]
            d_t = q - feet
            # a left foot whose reference is its place on the ground: its x error weighed ground_x_weight
            # (Table III weighs PUSHING's 0.2); 1 holds it at a place of S, which only a board at rest allows
            d_t[..., 0] *= np.where(grounded_left_feet(self.phase), self.cfg.rewards.transition_refs.ground_x_weight, 1.0)
            e_t = _norm(d_t[:, RIGHT_FEET, :2]).sum(1) + _norm(d_t[:, LEFT_FEET]).sum(1)
            value = np.where(self._mode_now == TRANSITION, np.exp(-e_t / t), value)
        return value

    def _transition_refs(self):
        """The transition aid's references for this step (references.py: transition_references)."""
        return transition_references(self.phase, self.refs, self.cfg.rewards.transition_refs.lift)

    def _left_stroke_error(self):
        """The pushing-stroke aid's error of the left feet (base.yaml: rewards.pushing_stroke), summed
        over FL and RL.  x: in stance only the part of the foot ahead of the sweeping point counts
        (``two_sided``: both sides, the foot must sweep back with the point), in swing both sides;
        y: from Table III's place; z: from the ground in stance, from the lift in swing."""
        c = self.cfg.rewards.pushing_stroke
        wx, wy, wz = c.weights
        s = stroke_phase(self.phase, c.strokes)[:, None] + np.where(_LEFT_REAR, c.offset, 0.0)   # RL c.offset behind FL
        forward, height, stance = stroke_targets(s, c.amplitude, c.duty, c.lift, c.center)
        p = self.frames["foot_pos_S"][:, LEFT_FEET]
        ref = self.refs.feet_pushing[LEFT_FEET]
        dx = p[..., 0] - (ref[:, 0] + forward)
        ex = np.abs(dx) if c.two_sided else np.where(stance, np.maximum(dx, 0.0), np.abs(dx))
        ez = np.abs(p[..., 2] - (FOOT_ON_GROUND_Z + height))
        return (wx * ex + wy * np.abs(p[..., 1] - ref[:, 1]) + wz * ez).sum(1)

    def _reward_riding_posture(self):
        """r4 = exp(-eps4 / 0.4): joints at q^carving (L1) / at q^pushing (right legs 0.7, left 0.3;
        ``rewards.riding_posture_pushing``); per environment, moved with the trunk by ``rewards.com_references``."""
        q = self.world.q
        e_c = np.abs(q - self.q_ref_carving).sum(1)
        d = np.abs(q - self.q_ref_pushing)
        w_right, w_left = self.cfg.rewards.riding_posture_pushing
        e_p = w_right * d[:, RIGHT_JOINTS].sum(1) + w_left * d[:, LEFT_JOINTS].sum(1)
        t = self._temp("riding_posture")
        return self._by_mode(np.exp(-e_c / t), np.exp(-e_p / t))

    def _reward_foot_slip(self):
        """r5 = exp(-eps5 / 0.4): feet in contact do not slide: on the deck relative to the deck (D),
        the PUSHING left feet relative to the ground (W)."""
        f = self.frames
        c = f["foot_contact"]
        slip_D = _norm(f["foot_vel_rel_D"][..., :2]) * c
        slip_W = _norm(f["foot_vel_W"][..., :2]) * c
        e_c = slip_D.sum(1)
        e_p = slip_D[:, RIGHT_FEET].sum(1) + slip_W[:, LEFT_FEET].sum(1)
        t = self._temp("foot_slip")
        return self._by_mode(np.exp(-e_c / t), np.exp(-e_p / t))

    def _reward_contact_pattern(self):
        """r6 (scale -2.0): missing deck contacts: 4 - #feet on deck / 2 - #right feet on deck."""
        on = self.frames["foot_on_deck"]
        return self._by_mode(4.0 - on.sum(1), 2.0 - on[:, RIGHT_FEET].sum(1))

    def _reward_foot_clearance(self):
        """r7 (scale -0.4): PUSHING left feet in the air lower than 0.1 m above the ground (W)."""
        f = self.frames
        z = self.state["foot_pos"][:, LEFT_FEET, 2]
        swing = ~f["foot_contact"][:, LEFT_FEET]
        e_p = (np.maximum(self.cfg.rewards.clearance_height - z, 0.0) * swing).sum(1)
        return self._by_mode(np.zeros(self.num_envs), e_p)

    def _reward_carving_deck_roll(self):
        """Training aid (issue 11; not in Table III; scale 0 in every task): exp(-|psi_D - psi*| / T) in
        CARVING, psi* the deck roll whose steady turn at the board's speed is c_omega (Eq. 1 inverted,
        skateboard.py: roll_for_yaw_rate).  r1 pays for the yaw rate the roll makes a moment later; this
        pays for the roll itself, which the rider sets by where it stands on the deck."""
        c, w = self.cfg.rewards.carving_roll, self.world
        target = roll_for_yaw_rate(self.commands[:, 1], np.maximum(self.frames["board_vel_S"][:, 0], c.min_speed),
                                   w.gamma1, w.gamma2, max_roll=c.max_roll)
        e = np.abs(w.board_q[:, 0] - target)
        return self._by_mode(np.exp(-e / self._temp("carving_deck_roll")), np.zeros(self.num_envs))

    def _reward_pushing_deck_level(self):
        """Training aid (issue 11, session 37; not in Table III; scale 0 in every task): exp(-|psi_D| / T) in
        PUSHING, psi_D the deck's roll on its bushings.  r1's PUSHING error asks for no yaw rate, and by Eq. 1 a
        rolling board turns at a rate that grows with its roll: the level deck is the roll of that straight push
        (the carving aid's psi* at c_omega = 0).  papl_calf_wip pushes with its weight on the right feet and the
        deck right edge down (+0.155 rad on average over 1.3-1.6 pi; +0.18 before the hops that fall).  At scale 2
        on the main line (docs/RESULTS.md, session 37) the push got faster and fell more.  With
        ``rewards.pushing_deck_level_mount`` the mount window [1.8 pi, 2.2 pi) pays too."""
        level = np.exp(-np.abs(self.world.board_q[:, 0]) / self._temp("pushing_deck_level"))
        paid = self._mode_now == PUSHING
        if self.cfg.rewards.pushing_deck_level_mount:
            paid = paid | ((self._mode_now == TRANSITION) & in_mount_window(self.phase))
        return np.where(paid, level, 0.0)

    def _reward_pushing_overspeed(self):
        """Training aid (issue 11, session 48; not in Table III; scale 0 in every task, negative where used):
        max(v - c_v - m, 0) in PUSHING, v the deck's forward speed in S and m ``rewards.pushing_overspeed_margin``
        (m/s).  papl_lean_wip pushes past c_v before it hops: at c_v 1.0 with the CoM shifted left the board
        is at 1.24 m/s over 1.55-1.6 pi in the cycles that stay up and 1.41 in those that hop and fall (0.5 s
        before the hop, session 48's traces; session 46: 29 % of the mean action's hops from states above 1.1 m/s
        fall, 3 % below).  r1's PUSHING term charges a fast push as it charges a slow one; this charges the
        overshoot alone, linearly, so that the hop starts near c_v."""
        v = self.frames["deck_vel_S"][:, 0]
        excess = np.maximum(v - self.commands[:, 0] - float(self.cfg.rewards.pushing_overspeed_margin), 0.0)
        return np.where(self._mode_now == PUSHING, excess, 0.0)

    def _reward_coast_speed(self):
        """Training aid (issue 11, session 16; not in Table III; scale 0 in every task): exp(-max(c_v - v, 0) / T)
        in the mount window [1.8 pi, 0.2 pi) and in CARVING, v the deck's forward speed in S.  r1 pays for c_v
        only in PUSHING, and CARVING can turn only at speed (Eq. 1: the yaw rate grows with v); between the
        two lies the mount, where nothing pays for the speed the push made (the mount stopped the board,
        session 16).  One-sided by default: faster than c_v costs nothing; ``rewards.coast_speed_overspeed`` w
        makes the error max(c_v - v, 0) + w max(v - c_v, 0) (session 28: a push that overshoots c_v was paid in
        the mount and CARVING and cost only r1 in PUSHING).  With ``rewards.coast_speed_on_deck`` the value is
        weighed by the share of the feet on the deck, so that a rider beside a rolling board earns at most half.
        With ``rewards.coast_speed_dismount`` the dismount window [0.8 pi, 1.2 pi) pays too (session 24: the
        dismount took half the board's speed or more, so each push started slow); there the on-deck weight is the
        share of the right feet on the deck, the ones that stay on while the left feet step down."""
        rc = self.cfg.rewards
        v = self.frames["deck_vel_S"][:, 0]
        over = v - self.commands[:, 0]
        error = np.maximum(-over, 0.0) + float(rc.coast_speed_overspeed) * np.maximum(over, 0.0)
        value = np.exp(-error / self._temp("coast_speed"))
        transition = self._mode_now == TRANSITION
        mount = transition & in_mount_window(self.phase)
        dismount = transition & ~mount & rc.coast_speed_dismount
        if rc.coast_speed_on_deck:
            on = self.frames["foot_on_deck"]
            value = value * np.where(dismount, on[:, RIGHT_FEET].sum(1) / 2.0, on.sum(1) / 4.0)
        return np.where((self._mode_now == CARVING) | mount | dismount, value, 0.0)

    # ---------------------------------------------------------------- r8 alignment (every mode)
    def _reward_alignment_body_tilt(self):
        """r8a = exp(-||theta^S_B,xy|| / 0.5): body roll and pitch relative to the board."""
        return np.exp(-_norm(self.frames["body_rpy_S"][:, :2]) / self._temp("alignment_body_tilt"))

    def _reward_alignment_body_yaw(self):
        """r8b = exp(-|theta^S_B,z| / 0.2): body heading along the board."""
        return np.exp(-np.abs(self.frames["body_rpy_S"][:, 2]) / self._temp("alignment_body_yaw"))

    def _reward_alignment_velocity(self):
        """r8c = exp(-||v^S_B,xy|| / 0.3): body moves with the board (velocity relative to S)."""
        return np.exp(-_norm(self.frames["body_vel_rel_S"][:, :2]) / self._temp("alignment_velocity"))

    def _reward_alignment_feet(self):
        """r8d = exp(-sum_i ||theta^S_Fi,xz|| / 0.9): foot (calf) frames upright in roll and along the board."""
        a = self.frames["foot_rpy_S"][..., [0, 2]]
        return np.exp(-_norm(a).sum(1) / self._temp("alignment_feet"))

    # ---------------------------------------------------------------- r9 smoothness
    def _reward_smoothness_action_rate(self):
        return _norm(self.actions - self.last_actions)

    def _reward_smoothness_dof_vel(self):
        return _norm(self.world.qd)

    def _reward_smoothness_dof_acc(self):
        return _norm(self.frames["qdd"])

    def _reward_smoothness_torque(self):
        return _norm(self.world.tau)

    def _reward_smoothness_power(self):
        return np.maximum(self.world.tau * self.world.qd, 0.0).sum(1)

    # ---------------------------------------------------------------- r10 stabilisation
    def _reward_stabilization_body_acc(self):
        return _norm(self.frames["body_acc_W"])

    def _reward_stabilization_body_angvel(self):
        return _norm(self.frames["body_angvel_B"][:, :2])

    def _reward_stabilization_body_vz(self):
        return np.abs(self.state["body_vel"][:, 2])

    def _reward_stabilization_deck_acc(self):
        return _norm(self.frames["deck_acc_W"])

    def _reward_stabilization_deck_pitch_rate(self):
        return np.abs(self.frames["deck_angvel_S"][:, 1])

    def _reward_stabilization_deck_angacc(self):
        return _norm(self.frames["deck_angacc_S"])

    # ---------------------------------------------------------------- r11 safety (events)
    def soft_joint_limits(self) -> tuple:
        """(low, high) of each joint: ``rewards.soft_joint_limit`` of its half-range about its middle."""
        w, k = self.world, self.cfg.rewards.soft_joint_limit
        mid, half = 0.5 * (w.joint_upper + w.joint_lower), 0.5 * (w.joint_upper - w.joint_lower)
        return mid - k * half, mid + k * half

    def safety_events(self) -> dict:
        """The five events of r11, each (N,) or (N, 4), defined here once (cached for the step)."""
        if getattr(self, "_safety_cache", None) is not None:
            return self._safety_cache
        f, rc, w = self.frames, self.cfg.rewards, self.world
        half = self._deck_half
        p = f["foot_pos_D"]
        on_edge = f["foot_on_deck"] & ((np.abs(p[..., 0]) > half[0] - rc.edge_margin)
                                       | (np.abs(p[..., 1]) > half[1] - rc.edge_margin))
        force = _norm(f["foot_force_W"])
        lo, hi = self.soft_joint_limits()
        beyond = (w.q < lo) | (w.q > hi)
        collision = w.body_collision | w.thigh_collision.any(1)
        if rc.collision_calves:                                       # legged_gym's penalised contacts: thigh and calf
            collision = collision | w.calf_collision.any(1)
        self._safety_cache = {"foot_on_edge": on_edge,                                       # foot on the deck's rim
                "foot_force_excess": np.maximum(force - rc.contact_force_limit, 0.0),   # N above 80
                "collision": collision,                                       # trunk or a thigh (or a calf) touches
                "termination": self.terminated & ~self.time_outs,
                "joint_limit": beyond.any(1)}                                 # a joint past its soft limit
        return self._safety_cache

    def _reward_safety_foot_edge(self):
        return self.safety_events()["foot_on_edge"].sum(1).astype(float)

    def _reward_safety_foot_force(self):
        return self.safety_events()["foot_force_excess"].sum(1)

    def _reward_safety_collision(self):
        return self.safety_events()["collision"].astype(float)

    def _reward_termination(self):
        return self.safety_events()["termination"].astype(float)

    def _reward_safety_joint_limit(self):
        return self.safety_events()["joint_limit"].astype(float)
