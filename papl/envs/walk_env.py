"""``WalkEnv``: the go1_walk control task of issue 11, the plain Go1 walking on flat ground.

The same Go1 URDF, joint PD (Table I's K_P, K_D, the 33.5 N m clip), action scale, 50 Hz policy,
PyBullet world and runner as the skateboard task, with legged_gym's flat-terrain velocity-tracking
recipe instead of the skateboard (``legged_gym/envs/base/legged_robot.py`` and its config, read, not
copied): commands (v_x, v_y, omega_z) in the trunk frame, resampled every 10 s; the 48 observations
of legged_gym (base linear and angular velocity, projected gravity, commands, joint offsets and
velocities, the last action) with its scales and noise; its reward terms and scales (``go1_walk.yaml``);
ends on a trunk contact or an overturn.  Differences, all kept small and written in go1_walk.yaml:
the yaw rate is commanded directly (no heading command) and Table I's robot randomisation is used
instead of legged_gym's friction range.

Its job: if this does not walk after a few million steps, suspect the shared stack (PD, action
scale, observation scales, PPO settings) before the skateboard.  It is also the walking baseline
of the paper's power comparison (Sec. V-D).
"""
from __future__ import annotations

import math

import numpy as np
import torch
from tensordict import TensorDict

from papl.envs.robot import posture
from papl.envs.skate_env import SkateEnv
from papl.utils.rotations import euler_to_quat, matrix_to_euler, to_frame

LEGS_FRONT = np.array([True, True, False, False])       # FR, FL, RR, RL


class WalkEnv(SkateEnv):
    """The Go1 on flat ground, legged_gym's velocity tracking; see the module docstring."""

    with_board = False
    num_commands = 3          # c = (v_x, v_y, omega_z)
    skill_sums = ()           # the skateboard's skill figures do not apply (skill_log_keys follows)

    def _accumulate_skills(self) -> None:
        pass

    def __init__(self, cfg, num_envs=None, device=None, env_ids=None):
        # the walk's own buffers exist before SkateEnv.__init__ resets and observes
        wc, o = cfg.walk, cfg.normalization
        self._total_envs = int(num_envs if num_envs is not None else cfg.env.num_envs)
        n = self._total_envs if env_ids is None else len(env_ids)
        self._air_time = np.zeros((n, 4))
        self._last_contact = np.zeros((n, 4), bool)
        self._last_qd = np.zeros((n, 12))
        # legged_gym's noise vector: noise_scales x noise_level x obs scale, uniform in +- that
        nz = wc.obs_noise
        self._noise = np.concatenate([np.full(3, nz.lin_vel * o.lin_vel), np.full(3, nz.ang_vel * o.ang_vel),
                                      np.full(3, nz.gravity), np.zeros(3), np.full(12, nz.dof_pos),
                                      np.full(12, nz.dof_vel * o.dof_vel), np.zeros(12)]) * float(wc.noise_level)
        # the noise of step t comes from a generator of (seed, t) drawn for all the environments of the
        # run, of which these take their rows: the same however the environments are split over workers
        self._noise_step = 0
        super().__init__(cfg, num_envs=num_envs, device=device, env_ids=env_ids)

    def _default_command_scale(self) -> list:
        ns = self.cfg.normalization
        return [ns.lin_vel, ns.lin_vel, ns.ang_vel]

    def _nominal_posture(self) -> np.ndarray:
        """legged_gym's default joint angles: hips out, thighs (front, rear), calves (walk.default_*)."""
        wc = self.cfg.walk
        q = []
        for i in range(4):
            left = i in (1, 3)
            q += [wc.default_hip if left else -wc.default_hip,
                  wc.default_thigh[0] if LEGS_FRONT[i] else wc.default_thigh[1], wc.default_calf]
        return np.array(q, float)

    # ------------------------------------------------------------------ resets
    def _place(self, env_ids: np.ndarray, rngs: list) -> None:
        """The robot standing in q0 near its origin, facing anywhere (legged_gym's flat start)."""
        cfg, w = self.cfg, self.world
        noise = cfg.robot.init_noise
        dxy = self._draw(rngs, -noise.body_xy, noise.body_xy, 2)
        yaw = self._draw(rngs, -math.pi, math.pi, 1)[:, 0]
        q = self.q0 + self._draw(rngs, -noise.joint_pos, noise.joint_pos, 12)
        for i, k in enumerate(env_ids):
            pos = w.origins[k] + [dxy[i, 0], dxy[i, 1], cfg.walk.start_height]
            w.reset_robot(k, pos, euler_to_quat([0.0, 0.0, yaw[i]]), [0.0, 0.0, 0.0], q[i])
        self.phase[env_ids] = 0.0
        self._air_time[env_ids] = 0.0; self._last_contact[env_ids] = False; self._last_qd[env_ids] = 0.0

    def _apply_domain(self, env_ids: np.ndarray) -> None:
        """Table I's robot rows (PD gains, CoM shift, payload, friction, restitution); no board."""
        d, w, x = self.domain, self.world, self.x_int
        w.joint_kp[env_ids] = d.get(x[env_ids], "joint_kp")
        w.joint_kd[env_ids] = d.get(x[env_ids], "joint_kd")
        w.com_shift[env_ids] = d.get(x[env_ids], "com_shift")
        payload, fric, rest = d.get(x, "payload_mass"), d.get(x, "friction"), d.get(x, "restitution")
        for k in env_ids:
            w.set_robot_dynamics(k, payload[k], fric[k], rest[k])

    def _sample_commands(self, env_ids: np.ndarray) -> None:
        c, wc = self.cfg.commands, self.cfg.walk
        rngs = [self.rngs[k] for k in env_ids]
        lo = np.array([c.lin_vel_x[0], wc.lin_vel_y[0], c.ang_vel_yaw[0]])
        hi = np.array([c.lin_vel_x[1], wc.lin_vel_y[1], c.ang_vel_yaw[1]])
        cmd = self._draw(rngs, lo, hi, 3)
        cmd[np.linalg.norm(cmd[:, :2], axis=1) < wc.min_command, :2] = 0.0     # legged_gym: small -> stand
        self.commands[env_ids] = cmd
        self.time_since_command[env_ids] = 0.0

    def deck_masks(self) -> np.ndarray:
        raise RuntimeError("go1_walk has no skateboard: there are no deck masks")

    # ------------------------------------------------------------------ kinematics
    def _frames(self) -> dict:
        s, w = self.state, self.world
        R_B = s["body_R"]
        f = {"body_vel_B": to_frame(R_B, s["body_vel"]), "body_angvel_B": to_frame(R_B, s["body_angvel"]),
             "body_rpy_W": matrix_to_euler(R_B),
             "gravity_B": to_frame(R_B, np.broadcast_to([0.0, 0.0, -1.0], (self.num_envs, 3)))}
        f["foot_force_W"] = self.foot_ground_force_W + self.foot_deck_force_W
        f["foot_contact"] = np.linalg.norm(f["foot_force_W"], axis=-1) > 1.0
        f["qdd"] = (w.qd - self._last_qd) / self.dt
        return f

    def _compute_observations(self, frames: dict | None = None) -> TensorDict:
        n, w, ns = self.num_envs, self.world, self.cfg.normalization
        f = self.frames = frames if frames is not None else self._frames()
        o = np.concatenate([
            f["body_vel_B"] * ns.lin_vel,                                 # 3 base linear velocity
            f["body_angvel_B"] * ns.ang_vel,                              # 3 base angular velocity
            f["gravity_B"],                                               # 3 projected gravity
            self.commands * self.command_scale,                           # 3 commands
            w.q - self.q0,                                                # 12 joint offsets
            w.qd * ns.dof_vel,                                            # 12 joint velocities
            self.actions,                                                 # 12 last action
        ], 1)
        self._noise_step += 1
        u = np.random.default_rng([int(self.cfg.env.seed), 7, self._noise_step]).uniform(
            -1.0, 1.0, (self._total_envs, o.shape[1]))[self.global_ids]
        o = o + self._noise * u
        self._last_qd = w.qd.copy()
        if not np.all(np.isfinite(o)):
            raise FloatingPointError("observation group o is not finite after resets")
        clip = ns.clip_observations
        return TensorDict({"o": torch.as_tensor(np.clip(o, -clip, clip), dtype=torch.float32, device=self.device)},
                          batch_size=[n], device=self.device)

    # ------------------------------------------------------------------ rewards (legged_gym's terms)
    def _compute_rewards(self) -> np.ndarray:
        rew = super()._compute_rewards()
        contact = self.frames["foot_contact"]
        self._air_time = np.where(contact, 0.0, self._air_time + self.dt)   # after feet_air_time read it
        self._last_contact = contact
        return rew

    def _reward_tracking_lin_vel(self):
        """exp(-|c_xy - v_xy|^2 / sigma), v in the trunk frame."""
        e = np.sum((self.commands[:, :2] - self.frames["body_vel_B"][:, :2]) ** 2, axis=1)
        return np.exp(-e / self.cfg.walk.tracking_sigma)

    def _reward_tracking_ang_vel(self):
        e = (self.commands[:, 2] - self.frames["body_angvel_B"][:, 2]) ** 2
        return np.exp(-e / self.cfg.walk.tracking_sigma)

    def _reward_lin_vel_z(self):
        return self.frames["body_vel_B"][:, 2] ** 2

    def _reward_ang_vel_xy(self):
        return np.sum(self.frames["body_angvel_B"][:, :2] ** 2, axis=1)

    def _reward_orientation(self):
        return np.sum(self.frames["gravity_B"][:, :2] ** 2, axis=1)

    def _reward_base_height(self):
        return (self.state["body_pos"][:, 2] - self.cfg.walk.base_height_target) ** 2

    def _reward_torques(self):
        return np.sum(self.world.tau ** 2, axis=1)

    def _reward_dof_acc(self):
        return np.sum(self.frames["qdd"] ** 2, axis=1)

    def _reward_action_rate(self):
        return np.sum((self.actions - self.last_actions) ** 2, axis=1)

    def _reward_collision(self):
        """Thighs (and the trunk, which also ends the episode) touching anything."""
        w = self.world
        return w.thigh_collision.sum(1) + w.body_collision.astype(float)

    def _reward_dof_pos_limits(self):
        lo, hi = self.soft_joint_limits()
        q = self.world.q
        return np.sum(np.clip(lo - q, 0.0, None) + np.clip(q - hi, 0.0, None), axis=1)

    def _reward_feet_air_time(self):
        """legged_gym: at each touchdown, (air time - target); only while a walk is commanded."""
        contact = self.frames["foot_contact"]
        first = contact & ~self._last_contact
        r = np.sum((self._air_time + self.dt - self.cfg.walk.feet_air_time_target) * first, axis=1)
        return r * (np.linalg.norm(self.commands[:, :2], axis=1) > self.cfg.walk.min_command)

    def _reward_termination(self):
        return (self.terminated & ~self.time_outs).astype(float)
