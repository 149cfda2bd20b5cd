"""``ComCorrection``: the kickstart teacher's labels corrected for Table I's shifted trunk CoM (issue 11, session 19).

Not in the paper: a training aid of ``runner.kickstart`` (``com_correction``).  The experts the kickstart clones
were trained on Table I's training column and barely move their joints with the CoM shift they read in x_int
(``scripts/probe_x_int.py``: ~40 mrad at the hips from one end of the testing column's shift to the other),
while the posture that puts the whole-body CoM back over the feet moves them ~400 mrad
(``rewards.com_references``; ``tests/test_com_references.py``: on a stiff deck the moved crouch stands, the
nominal one overturns).  PPO alone did not learn the difference in 500 iterations with the BC term holding
the student to the experts (docs/RESULTS.md, session 19).  With the correction every label becomes

    a_teacher(o) + G(phi) (-gain c_xy) / action_scale,

c the sample's CoM shift (read back from its normalised x_int), ``gain`` ``rewards.com_references.gain`` and
G(phi) the Jacobian of r4's joint references with respect to the trunk's offset (by finite differences of
``references.com_shifted_postures``): CARVING's, PUSHING's, and between them in the TRANSITION windows as the
body's reference moves (``references.pushing_weight``).  The teacher's skill is kept; its posture is shifted
by the same linear map that moves the reward's references, so that the student learns the feed-forward from
x_int by regression instead of by exploration.

Measured (docs/RESULTS.md, session 19, run kick_comfix): the student learnt the feed-forward in 150 iterations
(the hips' response to c_y 38 -> 279 mrad) and the training overturns quadrupled (0.04 -> 0.17 per step
window); the static posture, added to skills that already react to the tilt, does not keep the stepping robot
up.  Kept for the experiments that restrict it (a window, a stance, a smaller gain); off by default.

Session 42 (``scripts/probe_lateral_offset.py``): with the clock held in PUSHING, a trunk moved sideways against
a right CoM shift (c_y -0.1 m, the trunk +0.02 / +0.04 m to the left) keeps papl_calf_wip up in 17 / 19 of 20
trials against 12 as it is.  ``runner.kickstart.com_correction_windows`` restricts the correction to phase windows
(the kickstart's, by its ``windows`` edges), ``com_correction_axes`` to the lateral axis and ``com_correction_sides``
to the draws shifted to one side: with the running clock (the protocol's draws otherwise) the trunk moved 0.02 m
left in PUSHING keeps 17 of 30 trials at c_y -0.1 against 4, while moved 0.02 m right at c_y +0.1 it keeps 14
against 19 (the push slows: 0.27 m/s against 0.71), and a network trained on the two-sided correction fell twice as
often with a left shift (kick_s42_pushlean 5900).
"""
from __future__ import annotations

import numpy as np
import torch

from papl.envs.domain_rand import DomainRandomizer
from papl.envs.references import com_shifted_postures, pushing_weight, references_from_config

STEP = 0.01     # m, the finite difference of the references' Jacobian
AXES = ("x", "y")
SIDES = ("right", "left")     # a lateral CoM shift c_y < 0 (right) or > 0 (left)


def distinct_names(values, allowed, key: str) -> list:
    """``values`` as a list, or a ValueError naming ``key`` unless they are distinct names among ``allowed``."""
    values = list(values)
    if not values or any(v not in allowed for v in values) or len(set(values)) != len(values):
        raise ValueError(f"{key} must name distinct entries among {list(allowed)}, got {values}")
    return values


def joint_change(jac_carving: np.ndarray, jac_pushing: np.ndarray, offset: np.ndarray, phase,
                 action_scale: float) -> np.ndarray:
    """(M, 12) action change that moves the trunk by ``offset`` (M, 2) m in S with the feet kept: CARVING's
    Jacobian (12, 2) in CARVING, PUSHING's in PUSHING, between them in the transitions (``pushing_weight``)."""
    w = pushing_weight(phase)[:, None]
    return ((1.0 - w) * offset @ jac_carving.T + w * offset @ jac_pushing.T) / action_scale


class ComCorrection:
    def __init__(self, cfg):
        from papl.runners.merge_runner import WINDOW_NAMES
        self.domain = DomainRandomizer(cfg.domain_rand.params, "train")     # x_int's normalisation only
        self.cols = self.domain.slices["com_shift"]
        self.gain = float(cfg.rewards.com_references.gain)
        kc = cfg.runner.kickstart
        windows = distinct_names(kc.com_correction_windows, WINDOW_NAMES, "runner.kickstart.com_correction_windows")
        axes = distinct_names(kc.com_correction_axes, AXES, "runner.kickstart.com_correction_axes")
        sides = distinct_names(kc.com_correction_sides, SIDES, "runner.kickstart.com_correction_sides")
        self.window_mask = np.array([w in windows for w in WINDOW_NAMES])    # by merge_runner's window index
        self.axis_mask = np.array([x in axes for x in AXES], float)
        self.right, self.left = "right" in sides, "left" in sides
        self.action_scale = float(cfg.robot.action_scale)
        offsets = np.array([[0.0, 0.0, 0.0], [STEP, 0.0, 0.0], [0.0, STEP, 0.0]])
        q_c, q_p, used = com_shifted_postures(references_from_config(cfg), offsets)
        if not np.allclose(used, offsets):
            raise ValueError("com_correction: the references cannot move 1 cm; check rewards.pushing")
        self.jac_carving = (q_c[1:] - q_c[0]).T / STEP                        # (12, 2): dq / d(offset_x, offset_y)
        self.jac_pushing = (q_p[1:] - q_p[0]).T / STEP

    def com_shift(self, x_int_normalised) -> np.ndarray:
        """The trunk's CoM shift (M, 3), m, of samples whose actor input holds their normalised x_int (M, 35)."""
        return self.domain.denormalise(np.asarray(x_int_normalised, float))[:, self.cols]

    def delta_actions(self, x_int_normalised, phase, window=None) -> np.ndarray:
        """(M, 12) added to the teacher's mean actions: the joint change that moves the trunk by -gain c_xy
        (the axes of ``com_correction_axes``); zero where ``window`` (M,), the kickstart's window index of each
        sample, is not one of ``com_correction_windows`` (``window`` None: every sample corrected); a lateral
        shift to a side not in ``com_correction_sides`` gets no lateral correction."""
        c = self.com_shift(x_int_normalised)[:, :2].copy()
        c[:, 1] = np.where(c[:, 1] < 0, c[:, 1] if self.right else 0.0, c[:, 1] if self.left else 0.0)
        offset = -self.gain * c * self.axis_mask
        if window is not None:
            offset = offset * self.window_mask[np.asarray(window, int)][:, None]
        return joint_change(self.jac_carving, self.jac_pushing, offset, phase, self.action_scale)

    def correct(self, targets: torch.Tensor, x_int_normalised: torch.Tensor, phase: np.ndarray,
                window=None) -> torch.Tensor:
        """The corrected labels of one rollout step: ``targets`` (N, 12) + ``delta_actions``."""
        d = self.delta_actions(x_int_normalised.detach().cpu().numpy(), phase, window)
        return targets + torch.as_tensor(d, dtype=targets.dtype, device=targets.device)
