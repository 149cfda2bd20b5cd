"""The PyBullet side of the environment: N (Go1, skateboard) pairs in one DIRECT world
(or N Go1 alone on the ground, ``with_board=False``: the go1_walk control task, walk_env.py).

``SkateWorld`` owns the bodies and runs one physics step with the skateboard laws of the
paper's Sec. III applied (``substep``).  It keeps every quantity as a numpy array batched
over environments; the only per-environment Python is the PyBullet calls themselves
(counted in docs/benchmark.md).  ``SkateEnv`` (skate_env.py) builds the RL task on top.

Isolation of environments in one world: each environment's bodies collide only with each
other and with the shared ground (collision-filter bit ``1 + k % 30`` for environment k,
the ground has all bits), and origins are ``env.env_spacing`` apart; environments that
share a bit are at least five grid rows apart.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pybullet as pb

from papl.assets.build_urdf import BOARD
from papl.envs import skateboard as sk
from papl.envs.robot import CALF_NAMES, FOOT_NAMES, JOINT_NAMES, THIGH_NAMES
from papl.utils.rotations import from_frame, quat_to_matrix, to_frame

URDF_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "resources", "urdf")
BOARD_JOINTS = ("deck_roll", "front_axle_yaw", "rear_axle_yaw", "front_left_wheel_joint",
                "front_right_wheel_joint", "rear_left_wheel_joint", "rear_right_wheel_joint")
WHEEL_LINKS = ("front_left_wheel", "front_right_wheel", "rear_left_wheel", "rear_right_wheel")
AXLE_OFFSETS_S = np.array([[BOARD["wheelbase"] / 2, 0.0, 0.0], [-BOARD["wheelbase"] / 2, 0.0, 0.0]])
GROUND, BOARD_KIND, ROBOT = 0, 1, 2   # contact pairs are oriented so that A has the larger kind
_ENV_BITS = 30


def contact_rows(client: int):
    """Every contact of the world as arrays (bodyA, bodyB, linkA, linkB, position on B, force on A).

    PyBullet reports per point the normal force along contactNormalOnB (from B to A) and two
    friction forces along lateralFrictionDir1/2.  Measured here (tests/test_contacts.py): the
    friction vectors are the force on the manifold's first body whatever order a filtered query
    names the bodies in, while the normal is flipped to the query's order.  Only the unfiltered
    query returns pairs in the manifold's own order, where A's force is the sum of the three.
    """
    cps = pb.getContactPoints(physicsClientId=client)
    if not cps:
        return None
    a = np.array([(c[1], c[2], c[3], c[4], *c[6], *c[7], c[9], c[10], *c[11], c[12], *c[13]) for c in cps])
    ids = a[:, :4].astype(int)
    F = a[:, 7:10] * a[:, 10:11] + a[:, 12:15] * a[:, 11:12] + a[:, 16:19] * a[:, 15:16]
    return ids[:, 0], ids[:, 1], ids[:, 2], ids[:, 3], a[:, 4:7], F


def _matrix_to_quat(m: np.ndarray) -> list:
    """Rotation matrix -> quaternion (x, y, z, w) (Shepperd's method)."""
    t = np.trace(m)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    return list(q)


@dataclass
class BoardParams:
    """Per-environment skateboard parameters (from x_int), each (N,)."""
    truck_kp: np.ndarray
    truck_kd: np.ndarray
    bushing_kp: np.ndarray
    bushing_kd: np.ndarray


class SkateWorld:
    def __init__(self, cfg, num_envs: int, with_robot: bool = True, global_ids=None, grid_size: int | None = None,
                 with_board: bool = True):
        """``global_ids`` / ``grid_size``: these environments' places on the grid of all ``grid_size``
        environments (a simulator worker holds a slice); by default 0..num_envs-1 of num_envs.
        ``with_board=False``: robots only (no skateboard, no Sec. III laws)."""
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        if not (with_robot or with_board):
            raise ValueError("a world needs a robot or a board")
        self.cfg, self.n, self.with_robot, self.with_board = cfg, int(num_envs), with_robot, with_board
        self.dt = float(cfg.sim.dt)
        self.client = pb.connect(pb.DIRECT)
        c = self.client
        pb.setGravity(0, 0, -cfg.sim.gravity, physicsClientId=c)
        pb.setTimeStep(self.dt, physicsClientId=c)
        pb.setPhysicsEngineParameter(numSolverIterations=int(cfg.sim.solver_iterations),
                                     restitutionVelocityThreshold=float(cfg.sim.restitution_velocity_threshold),
                                     deterministicOverlappingPairs=1, physicsClientId=c)
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        self.ground = pb.createMultiBody(0, plane, physicsClientId=c)
        # Bullet multiplies the two bodies' coefficients: with the ground's (and the deck's) 1, a robot link
        # bounces with the robot's own Table I coefficient; with 0 (the default since session 22), never:
        # Bullet's multibody solver bounces contacts that close far slower than its threshold (docs/physics.md).
        pb.changeDynamics(self.ground, -1, lateralFriction=1.0, restitution=float(cfg.sim.ground_restitution),
                          physicsClientId=c)
        pb.setCollisionFilterGroupMask(self.ground, -1, 1, 0x7FFFFFFF, physicsClientId=c)

        gids = np.arange(self.n) if global_ids is None else np.asarray(global_ids, int)
        cols = int(np.ceil(np.sqrt(grid_size or self.n)))
        rows, colsi = np.divmod(gids, cols)
        self.origins = np.stack([rows * cfg.env.env_spacing, colsi * cfg.env.env_spacing, np.zeros(self.n)], 1)
        self.env_bits = 1 + (colsi + 6 * rows) % _ENV_BITS       # neighbours never share a bit

        flags = pb.URDF_USE_INERTIA_FROM_FILE
        board_urdf = os.path.join(URDF_DIR, cfg.skateboard.urdf)
        self.boards = [pb.loadURDF(board_urdf, self.origins[k] + [0, 0, BOARD["wheel_radius"]], flags=flags,
                                   physicsClientId=c) for k in range(self.n)] if with_board else []
        if with_board:
            self._board_index(self.boards[0])
        else:                                        # nothing matches these in the contact sort
            self.board_joints, self.wheel_links, self.deck_link, self.n_board_links = [], [], -2, 0
            self.nominal_board_mass = self.nominal_deck_mass = 0.0
        if abs(BOARD["wheel_radius"] - cfg.skateboard.wheel_radius) > 1e-9:
            raise ValueError(f"skateboard.wheel_radius {cfg.skateboard.wheel_radius} does not match the URDF's "
                             f"{BOARD['wheel_radius']}")
        self.robots: list[int] = []
        if with_robot:
            robot_urdf = os.path.join(URDF_DIR, cfg.robot.urdf)
            self.robots = [pb.loadURDF(robot_urdf, self.origins[k] + [0, 0, 0.5], flags=flags, physicsClientId=c)
                           for k in range(self.n)]
            self._robot_index(self.robots[0])
        self._setup_bodies()
        self._lookup_tables()

        # Per-environment parameters (set by the environment from x_int at reset).
        n = self.n
        self.joint_kp = np.full((n, 12), 40.0)
        self.joint_kd = np.full((n, 12), 1.0)
        self.board_params = BoardParams(np.full(n, 47.5), np.full(n, 2.75), np.full(n, 32.5), np.full(n, 1.9))
        self.board_mass = np.full(n, self.nominal_board_mass)
        self.trunk_mass = np.full(n, getattr(self, "nominal_trunk_mass", 0.0))
        self.com_shift = np.zeros((n, 3))            # trunk CoM shift in the body frame
        self.com_torque_W = np.zeros((n, 3))         # its gravity moment, refreshed per policy step
        self.ext_deck_force_W = np.zeros((n, 3))     # external push on the deck (impulses, checks)
        self.deck_roll_hold: np.ndarray | None = None   # checks: hold psi_D here (N,) rad, stiff PD
        sc = cfg.skateboard
        self.gamma1 = np.asarray(sc.steering.gamma1, float)
        self.gamma2 = np.asarray(sc.steering.gamma2, float)
        pr = sc.propulsion
        self.propulsion_on = bool(pr.enabled)
        self.prop = sk.PropulsionParams(wheel_radius=sc.wheel_radius, tau_static=pr.tau_static, mu_r=pr.mu_r,
                                        c_omega=pr.c_omega, epsilon=pr.epsilon,
                                        axle_load_share=pr.axle_load_share, gravity=cfg.sim.gravity)
        self.steps = 0
        # Buffers of the last physics step (filled by _read_fast / _read_contacts).
        self.q = np.zeros((n, 12)); self.qd = np.zeros((n, 12)); self.tau = np.zeros((n, 12))
        self.board_q = np.zeros((n, 7)); self.board_qd = np.zeros((n, 7))
        self.board_pos = np.zeros((n, 3)); self.board_R = np.tile(np.eye(3), (n, 1, 1))
        self._board_quat = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
        self.foot_deck_force_W = np.zeros((n, 4, 3)); self.foot_ground_force_W = np.zeros((n, 4, 3))
        self.wheel_ground = np.zeros((n, 4), bool)
        self.body_collision = np.zeros(n, bool); self.thigh_collision = np.zeros((n, 4), bool)
        self.calf_collision = np.zeros((n, 4), bool); self.calf_board = np.zeros((n, 4), bool)
        self.deck_ground = np.zeros(n, bool)
        self.tau_wheel = np.zeros((n, 4)); self.tau_ext = np.zeros((n, 4)); self.tau_fric = np.zeros((n, 4))
        self.f_drive = np.zeros((n, 2)); self.axle_target = np.zeros((n, 2))
        self._read_fast()
        self._read_contacts()

    # ------------------------------------------------------------------ construction
    def _joint_map(self, body) -> dict:
        return {pb.getJointInfo(body, j, physicsClientId=self.client)[1].decode(): j
                for j in range(pb.getNumJoints(body, physicsClientId=self.client))}

    def _link_map(self, body) -> dict:
        return {pb.getJointInfo(body, j, physicsClientId=self.client)[12].decode(): j
                for j in range(pb.getNumJoints(body, physicsClientId=self.client))}

    def _board_index(self, b):
        jm, lm = self._joint_map(b), self._link_map(b)
        self.board_joints = [jm[name] for name in BOARD_JOINTS]
        self.deck_link = lm["deck"]
        self.wheel_links = [lm[name] for name in WHEEL_LINKS]
        self.n_board_links = len(lm)
        c = self.client
        self.nominal_board_mass = sum(pb.getDynamicsInfo(b, l, physicsClientId=c)[0] for l in range(-1, len(lm)))
        self.nominal_deck_mass = pb.getDynamicsInfo(b, self.deck_link, physicsClientId=c)[0]
        self.deck_inertia = np.array(pb.getDynamicsInfo(b, self.deck_link, physicsClientId=c)[2])
        deck_com = pb.getDynamicsInfo(b, self.deck_link, physicsClientId=c)[3]
        self.deck_roll_inertia = self.deck_inertia[0] + self.nominal_deck_mass * (deck_com[1] ** 2 + deck_com[2] ** 2)
        self.wheel_inertia = pb.getDynamicsInfo(b, self.wheel_links[0], physicsClientId=c)[2][1]
        # Yaw inertia of a truck about its kingpin (axle + two wheels), used by the implicit PD.
        axle = pb.getDynamicsInfo(b, lm["front_axle"], physicsClientId=c)
        w = pb.getDynamicsInfo(b, self.wheel_links[0], physicsClientId=c)
        self.truck_yaw_inertia = axle[2][2] + 2 * (w[2][2] + w[0] * (BOARD["wheel_track"] / 2) ** 2)

    def _robot_index(self, r):
        jm, lm = self._joint_map(r), self._link_map(r)
        missing = [n for n in JOINT_NAMES if n not in jm]
        if missing:
            raise ValueError(f"robot URDF lacks joints {missing}")
        self.robot_joints = [jm[n] for n in JOINT_NAMES]
        self.foot_links = [lm[n] for n in FOOT_NAMES]
        self.thigh_links = [lm[n] for n in THIGH_NAMES]
        self.calf_links = [lm[n] for n in CALF_NAMES]
        self.n_robot_links = len(lm)
        c = self.client
        info = pb.getDynamicsInfo(r, -1, physicsClientId=c)
        self.nominal_trunk_mass = info[0]
        # PyBullet's base pose is that of the trunk's principal inertial frame (offset by the CoM
        # and, with products of inertia, turned ~1.7 deg in yaw from the URDF trunk frame).  The
        # paper's body frame B is the URDF trunk frame: convert with this fixed transform.
        self.trunk_inertial_pos = np.array(info[3])
        self.trunk_inertial_R = quat_to_matrix(np.array(info[4]))
        self.robot_mass = sum(pb.getDynamicsInfo(r, l, physicsClientId=c)[0] for l in range(-1, len(lm)))
        info = [pb.getJointInfo(r, j, physicsClientId=c) for j in self.robot_joints]
        self.joint_lower = np.array([i[8] for i in info]); self.joint_upper = np.array([i[9] for i in info])

    def _setup_bodies(self):
        c = self.client
        for k, b in enumerate(self.boards):
            nj = pb.getNumJoints(b, physicsClientId=c)
            # PyBullet's default velocity motors hold every joint still: switch them off.
            pb.setJointMotorControlArray(b, list(range(nj)), pb.VELOCITY_CONTROL, forces=[0.0] * nj,
                                         physicsClientId=c)
            for l in range(-1, nj):
                # No artificial damping (PyBullet's default 0.04 slows a rolling board by itself).
                pb.changeDynamics(b, l, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                                  physicsClientId=c)
            for l in self.wheel_links:
                pb.changeDynamics(b, l, lateralFriction=1.0, rollingFriction=0.0, spinningFriction=0.0,
                                  maxJointVelocity=1000.0, physicsClientId=c)
            pb.changeDynamics(b, self.deck_link, lateralFriction=1.0, restitution=float(self.cfg.sim.deck_restitution),
                              physicsClientId=c)
            self._set_group(b, nj, self.env_bits[k])
        for k, r in enumerate(self.robots):
            nj = pb.getNumJoints(r, physicsClientId=c)
            pb.setJointMotorControlArray(r, list(range(nj)), pb.VELOCITY_CONTROL, forces=[0.0] * nj,
                                         physicsClientId=c)
            for l in range(-1, nj):
                pb.changeDynamics(r, l, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                                  physicsClientId=c)
            self._set_group(r, nj, self.env_bits[k])

    def _set_group(self, body, nj, bit):
        group = 1 << int(bit)
        mask = group | 1                             # own environment and the ground (bit 0)
        for l in range(-1, nj):
            pb.setCollisionFilterGroupMask(body, l, group, mask, physicsClientId=self.client)

    def _lookup_tables(self):
        """Arrays mapping PyBullet body / link ids to (kind, env) and (foot, thigh, wheel) indices."""
        ids = [self.ground] + self.boards + self.robots
        size = max(ids) + 1
        self._kind = np.full(size, -1); self._env = np.full(size, -1)
        self._kind[self.ground] = GROUND
        for k, b in enumerate(self.boards):
            self._kind[b], self._env[b] = BOARD_KIND, k
        for k, r in enumerate(self.robots):
            self._kind[r], self._env[r] = ROBOT, k
        # link index + 1 (base = -1 -> 0)
        self._foot_of = np.full(64, -1); self._thigh_of = np.full(64, -1); self._wheel_of = np.full(64, -1)
        self._calf_of = np.full(64, -1)
        if self.with_robot:
            for i, l in enumerate(self.foot_links):
                self._foot_of[l + 1] = i
            for i, l in enumerate(self.thigh_links):
                self._thigh_of[l + 1] = i
            for i, l in enumerate(self.calf_links):
                self._calf_of[l + 1] = i
        for i, l in enumerate(self.wheel_links):
            self._wheel_of[l + 1] = i

    # ------------------------------------------------------------------ physics step
    def substep(self, q_target: np.ndarray | None) -> None:
        """One physics step: joint PD, steering PD, bushing, propulsion (Sec. III), then stepSimulation."""
        c, n = self.client, self.n
        if self.with_robot:
            # Joint PD, Sec. IV-B: tau_q = Kp (q0 + dq - q) - Kd qdot, clipped at the motor limit.
            tau = self.joint_kp * (q_target - self.q) - self.joint_kd * self.qd
            self.tau = np.clip(tau, -self.cfg.robot.torque_limit, self.cfg.robot.torque_limit)
        if self.with_board:
            self._board_laws()
        com = np.any(self.com_torque_W != 0, axis=1)
        for k, r in enumerate(self.robots):
            pb.setJointMotorControlArray(r, self.robot_joints, pb.TORQUE_CONTROL, forces=self.tau[k],
                                         physicsClientId=c)
            if com[k]:
                pb.applyExternalTorque(r, -1, self.com_torque_W[k], pb.WORLD_FRAME, physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        self.steps += 1
        self._read_fast()
        self._read_contacts()

    def _board_laws(self) -> None:
        """The skateboard's torques and forces of Sec. III for this physics step, applied."""
        c, n = self.client, self.n
        bp = self.board_params
        psi, psid = self.board_q[:, 0], self.board_qd[:, 0]
        # Steering, Eq. (1), tracked by the (implicit) truck-yaw PD.
        self.axle_target = sk.axle_yaw_targets(psi, self.gamma1, self.gamma2)
        tau_axle = sk.implicit_pd_torque(self.board_q[:, 1:3], self.board_qd[:, 1:3], self.axle_target,
                                         bp.truck_kp[:, None], bp.truck_kd[:, None], self.truck_yaw_inertia, self.dt)
        # Bushing: -k_P psi_D - k_D psi_D_dot; the feet's roll torque comes through the contacts.
        tau_deck = sk.bushing_torque(psi, psid, bp.bushing_kp, bp.bushing_kd)
        if self.deck_roll_hold is not None:
            # Checks only: a stiff implicit PD replaces the bushing and holds psi_D where asked.
            tau_deck = sk.implicit_pd_torque(psi, psid, self.deck_roll_hold, 3000.0, 60.0, self.deck_roll_inertia,
                                             self.dt)
        # Propulsion, Sec. III-B: f_D^S = -sum_{feet on deck} f_Fi^S + m_S g^S (+ external push).
        g_W = np.array([0.0, 0.0, -self.cfg.sim.gravity])
        f_deck_W = -self.foot_deck_force_W.sum(1) + self.ext_deck_force_W + self.board_mass[:, None] * g_W
        f_deck_S = to_frame(self.board_R, f_deck_W)
        cancel_W = None
        if self.propulsion_on:
            self.tau_wheel, self.tau_ext, self.tau_fric, self.f_drive = sk.propulsion(
                f_deck_S, self.board_q[:, 1:3], self.board_qd[:, 3:7], self.wheel_ground, self.board_mass, self.prop)
            # The engine itself carries the push on the deck through the free wheels.  Every
            # newton that the wheel torques put through the ground (tau_ext / r per wheel) is taken
            # off that direct path at the axle, so the push is counted once and the static-friction
            # law can hold the board (docs/physics.md).
            d_S = np.stack([np.cos(self.board_q[:, 1:3]), np.sin(self.board_q[:, 1:3]),
                            np.zeros((n, 2))], axis=-1)                                     # (N, 2, 3)
            per_axle = (self.tau_ext.reshape(n, 2, 2).sum(-1) / self.prop.wheel_radius)   # (N, 2)
            cancel_W = from_frame(self.board_R, -per_axle[..., None] * d_S)                 # (N, 2, 3)
            axle_pos_W = self.board_pos[:, None, :] + from_frame(self.board_R, np.broadcast_to(AXLE_OFFSETS_S, (n, 2, 3)))
            active = np.abs(per_axle) > 0
        else:
            self.tau_wheel = np.zeros((n, 4))
        board_tau = np.concatenate([tau_deck[:, None], tau_axle, self.tau_wheel], 1)
        push = np.any(self.ext_deck_force_W != 0, axis=1)
        for k in range(n):
            b = self.boards[k]
            pb.setJointMotorControlArray(b, self.board_joints, pb.TORQUE_CONTROL, forces=board_tau[k],
                                         physicsClientId=c)
            if cancel_W is not None:
                for i in (0, 1):
                    if active[k, i]:
                        pb.applyExternalForce(b, -1, cancel_W[k, i], axle_pos_W[k, i], pb.WORLD_FRAME,
                                              physicsClientId=c)
            if push[k]:
                pb.applyExternalForce(b, self.deck_link, self.ext_deck_force_W[k], self.deck_com_W(k),
                                      pb.WORLD_FRAME, physicsClientId=c)

    def deck_com_W(self, k: int):
        return pb.getLinkState(self.boards[k], self.deck_link, physicsClientId=self.client)[0]

    # ------------------------------------------------------------------ reads
    def _read_fast(self) -> None:
        """What the next physics step needs: joints of both bodies and the pose of S."""
        c, gjs, gbp = self.client, pb.getJointStates, pb.getBasePositionAndOrientation
        n = self.n
        if self.with_board:
            bj = self.board_joints
            states = [s for b in self.boards for s in gjs(b, bj, physicsClientId=c)]
            self.board_q = np.array([s[0] for s in states]).reshape(n, len(bj))
            self.board_qd = np.array([s[1] for s in states]).reshape(n, len(bj))
            poses = [gbp(b, physicsClientId=c) for b in self.boards]
            self.board_pos = np.array([p[0] for p in poses])
            self._board_quat = np.array([p[1] for p in poses])
        if self.with_robot:
            rj = self.robot_joints
            states = [s for r in self.robots for s in gjs(r, rj, physicsClientId=c)]
            self.q = np.array([s[0] for s in states]).reshape(n, 12)
            self.qd = np.array([s[1] for s in states]).reshape(n, 12)
        self.board_R = quat_to_matrix(self._board_quat)

    def _read_contacts(self) -> None:
        """All contacts of the world in one call, sorted into the arrays the laws and rewards use."""
        n = self.n
        self.foot_deck_force_W = np.zeros((n, 4, 3)); self.foot_ground_force_W = np.zeros((n, 4, 3))
        self.wheel_ground = np.zeros((n, 4), bool); self.body_collision = np.zeros(n, bool)
        self.thigh_collision = np.zeros((n, 4), bool); self.deck_ground = np.zeros(n, bool)
        self.calf_collision = np.zeros((n, 4), bool); self.calf_board = np.zeros((n, 4), bool)
        rows = contact_rows(self.client)
        if rows is None:
            return
        bodyA, bodyB, linkA, linkB, _, F = rows
        known = (bodyA < len(self._kind)) & (bodyB < len(self._kind))    # bodies a check added are not sorted
        if not known.all():
            bodyA, bodyB, linkA, linkB, F = bodyA[known], bodyB[known], linkA[known], linkB[known], F[known]
        kA, kB = self._kind[bodyA], self._kind[bodyB]
        # Orient every pair so that A has the larger kind (robot > board > ground): flip the force.
        swap = kB > kA
        bodyA, bodyB = np.where(swap, bodyB, bodyA), np.where(swap, bodyA, bodyB)
        linkA, linkB = np.where(swap, linkB, linkA), np.where(swap, linkA, linkB)
        kA, kB = np.maximum(kA, kB), np.minimum(kA, kB)
        F = np.where(swap[:, None], -F, F)
        env = self._env[bodyA]
        robot = kA == ROBOT
        foot = self._foot_of[linkA + 1]
        on_deck = robot & (kB == BOARD_KIND) & (linkB == self.deck_link) & (foot >= 0)
        np.add.at(self.foot_deck_force_W, (env[on_deck], foot[on_deck]), F[on_deck])
        on_ground = robot & (kB == GROUND) & (foot >= 0)
        np.add.at(self.foot_ground_force_W, (env[on_ground], foot[on_ground]), F[on_ground])
        body = robot & (linkA == -1)
        self.body_collision[env[body]] = True
        thigh = self._thigh_of[linkA + 1]
        th = robot & (thigh >= 0)
        self.thigh_collision[env[th], thigh[th]] = True
        calf = self._calf_of[linkA + 1]
        cf = robot & (calf >= 0)
        self.calf_collision[env[cf], calf[cf]] = True                 # a calf touches anything (session 25)
        cb = cf & (kB == BOARD_KIND)
        self.calf_board[env[cb], calf[cb]] = True                     # ... the board: deck, axles or wheels
        board = kA == BOARD_KIND
        wheel = self._wheel_of[linkA + 1]
        wg = board & (kB == GROUND) & (wheel >= 0)
        self.wheel_ground[env[wg], wheel[wg]] = True
        dg = board & (kB == GROUND) & (linkA == self.deck_link)
        self.deck_ground[env[dg]] = True

    def read_full_state(self, env_ids=None, into: dict | None = None) -> dict:
        """Everything the observations and rewards need, read once per policy step.

        With ``env_ids`` and ``into`` (the state read earlier in the step), only those environments
        are read again (after their reset) and a new dict is returned: ``into`` with their rows
        replaced.  The other environments' rows are not touched, which is exact, since a reset
        moves only its own bodies."""
        if env_ids is None:
            return self._read_state_rows(np.arange(self.n))
        ids = np.asarray(env_ids, dtype=int)
        rows = self._read_state_rows(ids)
        out = {k: v.copy() for k, v in into.items()}
        for k, v in rows.items():
            out[k][ids] = v
        return out

    def _read_state_rows(self, ids: np.ndarray) -> dict:
        """The state of environments ``ids``, one row each, in frame B for the trunk."""
        c, m = self.client, len(ids)
        out = {k: np.zeros(s) for k, s in (("body_pos", (m, 3)), ("body_quat", (m, 4)), ("body_vel", (m, 3)),
                                              ("body_angvel", (m, 3)), ("board_vel", (m, 3)),
                                              ("board_angvel", (m, 3)), ("deck_pos", (m, 3)), ("deck_quat", (m, 4)),
                                              ("deck_vel", (m, 3)), ("deck_angvel", (m, 3)),
                                              ("foot_pos", (m, 4, 3)), ("foot_vel", (m, 4, 3)),
                                              ("foot_quat", (m, 4, 4)))}
        if not self.with_board:
            out["deck_quat"][:, 3] = 1.0                   # no board: identity poses, zero velocities
        for i, k in enumerate(ids):
            if self.with_board:
                b = self.boards[k]
                v, w = pb.getBaseVelocity(b, physicsClientId=c)
                out["board_vel"][i], out["board_angvel"][i] = v, w
                ls = pb.getLinkState(b, self.deck_link, computeLinkVelocity=1, physicsClientId=c)
                out["deck_pos"][i], out["deck_quat"][i] = ls[0], ls[1]
                out["deck_vel"][i], out["deck_angvel"][i] = ls[6], ls[7]
            if self.with_robot:
                r = self.robots[k]
                p, q = pb.getBasePositionAndOrientation(r, physicsClientId=c)
                v, w = pb.getBaseVelocity(r, physicsClientId=c)
                out["body_pos"][i], out["body_quat"][i], out["body_vel"][i], out["body_angvel"][i] = p, q, v, w
                fs = pb.getLinkStates(r, self.foot_links, computeLinkVelocity=1, physicsClientId=c)
                out["foot_pos"][i] = [f[0] for f in fs]
                out["foot_vel"][i] = [f[6] for f in fs]
                out["foot_quat"][i] = [f[1] for f in fs]
        out["board_pos"] = self.board_pos[ids].copy()
        out["board_R"] = self.board_R[ids].copy()
        out["deck_R"] = quat_to_matrix(out["deck_quat"])
        if self.with_robot:
            # inertial frame (what PyBullet reports) -> URDF trunk frame B
            R_I = quat_to_matrix(out["body_quat"])
            R_B = np.einsum("nij,kj->nik", R_I, self.trunk_inertial_R)        # R_I R_local^T
            offset = from_frame(R_B, np.broadcast_to(self.trunk_inertial_pos, (m, 3)))
            out["body_pos"] = out["body_pos"] - offset
            out["body_vel"] = out["body_vel"] - np.cross(out["body_angvel"], offset)
            out["body_R"] = R_B
            out["foot_R"] = quat_to_matrix(out["foot_quat"])
        else:
            out["foot_R"] = np.tile(np.eye(3), (m, 4, 1, 1))
            out["body_R"] = np.tile(np.eye(3), (m, 1, 1))
        return out

    # ------------------------------------------------------------------ resets and parameters
    def reset_board(self, k: int, pos, quat, lin_vel, ang_vel, deck_roll=0.0, wheel_omega=0.0,
                    axles=(0.0, 0.0), rates=(0.0, 0.0, 0.0)) -> None:
        """``deck_roll`` psi_D and ``axles`` (delta_F, delta_R) in rad, ``rates`` their rates (rad/s)."""
        c, b = self.client, self.boards[k]
        pb.resetBasePositionAndOrientation(b, pos, quat, physicsClientId=c)
        pb.resetBaseVelocity(b, lin_vel, ang_vel, physicsClientId=c)
        vals = [float(deck_roll), float(axles[0]), float(axles[1]), 0.0, 0.0, 0.0, 0.0]
        vels = [float(r) for r in rates] + [wheel_omega] * 4
        for j, q, v in zip(self.board_joints, vals, vels):
            pb.resetJointState(b, j, q, v, physicsClientId=c)
        self.board_q[k], self.board_qd[k] = vals, vels
        self.board_pos[k] = pos
        self._board_quat[k] = quat
        self.board_R[k] = quat_to_matrix(np.asarray(quat, float))

    def reset_robot(self, k: int, pos, quat, lin_vel, q, qd=None) -> None:
        """Place the trunk frame B at ``pos`` with orientation ``quat`` (converted to PyBullet's inertial frame);
        the joints at ``q`` moving at ``qd`` (default at rest)."""
        c, r = self.client, self.robots[k]
        R_B = quat_to_matrix(np.asarray(quat, float))
        pos_I = np.asarray(pos, float) + R_B @ self.trunk_inertial_pos
        quat_I = _matrix_to_quat(R_B @ self.trunk_inertial_R)
        pb.resetBasePositionAndOrientation(r, pos_I.tolist(), quat_I, physicsClientId=c)
        pb.resetBaseVelocity(r, lin_vel, [0.0, 0.0, 0.0], physicsClientId=c)
        qd = np.zeros(len(q)) if qd is None else np.asarray(qd, float)
        for j, qi, vi in zip(self.robot_joints, q, qd):
            pb.resetJointState(r, j, float(qi), float(vi), physicsClientId=c)
        self.q[k], self.qd[k] = q, qd

    def add_body_velocity(self, k: int, dv_xy) -> None:
        """An impulse to robot k's trunk: add ``dv_xy`` to its horizontal velocity."""
        c, r = self.client, self.robots[k]
        v, om = pb.getBaseVelocity(r, physicsClientId=c)
        pb.resetBaseVelocity(r, [v[0] + float(dv_xy[0]), v[1] + float(dv_xy[1]), v[2]], om, physicsClientId=c)

    def set_robot_dynamics(self, k: int, payload: float, friction: float, restitution: float) -> None:
        c, r = self.client, self.robots[k]
        self.trunk_mass[k] = self.nominal_trunk_mass + payload
        pb.changeDynamics(r, -1, mass=float(self.trunk_mass[k]), physicsClientId=c)
        for l in range(-1, self.n_robot_links):
            pb.changeDynamics(r, l, lateralFriction=float(friction), restitution=float(restitution),
                              physicsClientId=c)

    def set_deck_mass(self, k: int, mass: float) -> None:
        scale = mass / self.nominal_deck_mass
        pb.changeDynamics(self.boards[k], self.deck_link, mass=float(mass),
                          localInertiaDiagonal=list(self.deck_inertia * scale), physicsClientId=self.client)
        self.board_mass[k] = self.nominal_board_mass - self.nominal_deck_mass + mass

    def update_com_torque(self, body_R: np.ndarray) -> None:
        """Gravity moment of the trunk's shifted centre of mass (Table I 'Shifted CoM').

        PyBullet cannot move a link's centre of mass after loading (changeDynamics has no such
        argument) and rebuilding a body at every reset is slow and changes its id.  We apply the
        moment the shift causes, (R_B c) x m_trunk g, as an external torque on the trunk, once per
        physics step, with R_B of the current policy step.  It reproduces the static balance
        effect exactly; the inertia change (m |c|^2 <= 0.03 kg m^2 at the test range's corner)
        and the inertial moment under acceleration are not modelled (docs/physics.md)."""
        g = np.array([0.0, 0.0, -self.cfg.sim.gravity])
        c_W = from_frame(body_R, self.com_shift)
        self.com_torque_W = np.cross(c_W, self.trunk_mass[:, None] * g)

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
