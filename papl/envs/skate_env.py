"""``SkateEnv``: the vectorised PAPL skateboarding environment (rsl-rl-lib 5.x ``VecEnv``).

One object simulates ``env.num_envs`` (Go1, skateboard) pairs in one PyBullet world
(``SkateWorld``) and returns observations as a ``TensorDict`` of the groups

  ``o``      (45)  proprioception, command, phase embedding, previous action (paper Sec. IV-B)
  ``x_scan``       height and deck/ground semantics on a grid around the body
  ``x_ext``  (14)  foot contacts, feet on deck, deck position and orientation in the body frame
  ``x_int``  (35)  Table I parameters, normalised
  ``x_full``       the critic's privileged state

documented dimension by dimension in docs/observations.md.  Rewards are small named
methods ``_reward_<term>`` collected by their scales in ``rewards.scales`` (legged_gym style).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import torch
from tensordict import TensorDict

try:  # rsl-rl-lib is a dependency; the base class only declares the interface.
    from rsl_rl.env import VecEnv
except ImportError:  # pragma: no cover
    VecEnv = object

from papl.assets.build_urdf import BOARD
from papl.config import Config, is_number
from papl.envs.curriculum import GridCurriculum, build_survival_schedules, record_survival
from papl.envs.domain_rand import DomainRandomizer, FailureReplay
from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window
from papl.envs.references import (com_shifted_postures, hip_targets, in_mount_window, mode_references,
                                  references_from_config)
from papl.envs.rewards import CARVING, PUSHING, TRANSITION, RewardTerms  # noqa: F401  (the modes: imported from here too)
from papl.envs.robot import LEFT_FEET, crouch_posture, postures
from papl.envs.snapshots import DYNAMIC_SHAPES, load_snapshots, resolve_snapshot_file
from papl.envs.world import SkateWorld
from papl.sensors.belly_camera import CameraSpec, FastDeckMasker, default_urdf, link_frames, robot_link_names
from papl.utils.rotations import euler_to_quat, matrix_to_euler, to_frame, yaw_matrix

TWO_PI = 2.0 * math.pi
O_LAST_ACTION = slice(33, 45)      # a_{t-1}'s columns in the actor observation o (docs/observations.md)
O_COMMAND_V = 5                    # c_v's column in o (x normalization.command_scale[0]; docs/observations.md)
DECK_HALF = np.array([BOARD["deck_size"][0] / 2, BOARD["deck_size"][1] / 2])


def c_v_scale(cfg) -> float:
    """The scale of c_v in o: normalization.command_scale's first value, legged_gym's lin_vel where it is null
    (SkateEnv._default_command_scale)."""
    cs = cfg.normalization.command_scale
    return float(cfg.normalization.lin_vel if cs is None else cs[0])


def episode_steps(cfg) -> int:
    """Policy steps of an episode: ``env.episode_length_s`` over the policy step ``sim.dt * sim.substeps``."""
    return int(math.ceil(cfg.env.episode_length_s / (cfg.sim.dt * cfg.sim.substeps)))


def check_actions(actions, num_envs: int, num_actions: int, dtype=np.float64) -> np.ndarray:
    """The learner's actions as a (num_envs, num_actions) array; a wrong shape or a NaN is an error."""
    if isinstance(actions, torch.Tensor):
        a = actions.detach().cpu().numpy().astype(dtype, copy=False)
    else:
        a = np.asarray(actions, dtype=dtype)
    if a.shape != (num_envs, num_actions):
        raise ValueError(f"actions must have shape ({num_envs}, {num_actions}), got {tuple(a.shape)}")
    if not np.all(np.isfinite(a)):
        bad = np.nonzero(~np.isfinite(a).all(1))[0]
        raise ValueError(f"actions contain NaN or inf for environments {bad.tolist()[:10]}")
    return a


def motion_mode(phase: np.ndarray) -> np.ndarray:
    """M(phi), paper Sec. IV-A: CARVING on [0.2pi, 0.8pi], PUSHING on [1.2pi, 1.8pi], else TRANSITION."""
    mode = np.full(phase.shape, TRANSITION)
    mode[(phase >= 0.2 * math.pi) & (phase <= 0.8 * math.pi)] = CARVING
    mode[(phase >= 1.2 * math.pi) & (phase <= 1.8 * math.pi)] = PUSHING
    return mode


class SkateEnv(RewardTerms, VecEnv):
    """Vectorised skateboard environment; see the module docstring."""

    num_actions = 12
    with_board = True         # a subclass on flat ground (walk_env.py: WalkEnv) sets False
    num_commands = 2          # c = (c_v, c_omega)
    # per-episode skill figures (tensorboard, Episode_Skill/...): the evaluation's criteria (Sec. V-B,
    # issue 11) measured on the training episodes, each averaged over the episode's steps in its mode;
    # feet_on_deck_after_mount: the feet on the deck at the first CARVING step after the mount window
    # [1.8 pi, 0.2 pi] (4: mounted), averaged over the episode's mounts; speed_excess_pushing: the signed
    # v_D,x - c_v in PUSHING (session 28: to see in training whether the push drifts faster than c_v)
    # (tensorboard key, the per-episode sum in self._skill, the count of steps or mounts it is divided by)
    skill_sums = (("Episode_Skill/left_feet_ground_pushing", "left_ground", "n_push"),
                  ("Episode_Skill/speed_error_pushing", "speed_err", "n_push"),
                  ("Episode_Skill/feet_on_deck_carving", "on_deck", "n_carve"),
                  ("Episode_Skill/yaw_rate_error_carving", "yaw_err", "n_carve"),
                  ("Episode_Skill/feet_on_deck_after_mount", "mount_feet", "n_mount"),
                  ("Episode_Skill/speed_excess_pushing", "speed_excess", "n_push"))

    def __init__(self, cfg: Config, num_envs: int | None = None, device: str | None = None,
                 env_ids: Sequence[int] | None = None):
        """``env_ids``: the global indices of these environments when a simulator worker runs a
        slice of a larger set (papl/envs/workers.py); they fix each environment's random stream and
        its place on the grid, so results do not depend on how environments are split."""
        self.cfg = cfg
        if num_envs is not None:
            cfg.env.num_envs = int(num_envs)
        total = int(cfg.env.num_envs)
        self.global_ids = np.arange(total) if env_ids is None else np.asarray(env_ids, int)
        self.num_envs = n = len(self.global_ids)
        self.device = torch.device(device or cfg.env.device)
        # one generator per environment, seeded by (seed, global index)
        self.rngs = [np.random.default_rng([int(cfg.env.seed), int(g)]) for g in self.global_ids]
        self.world = SkateWorld(cfg, n, with_robot=True, global_ids=self.global_ids, grid_size=total,
                                with_board=self.with_board)
        self.substeps = int(cfg.sim.substeps)
        self.dt = cfg.sim.dt * self.substeps                    # policy step, s
        self.max_episode_length = episode_steps(cfg)
        self.q0 = self._nominal_posture()
        self.refs = references_from_config(cfg)
        # r2's body and r4's joint references per environment (rewards.com_references: moved against the CoM shift)
        self.com_offset = np.zeros((n, 3))
        self.q_ref_carving = np.tile(self.refs.q_carving, (n, 1))
        self.q_ref_pushing = np.tile(self.refs.q_pushing, (n, 1))
        self._deck_half = DECK_HALF
        self.curriculum = GridCurriculum.from_config(cfg.commands)
        # per-command tracking accumulators for the curriculum: sums and counts per mode
        self._track = {k: np.zeros(n) for k in ("sum_v", "n_v", "sum_w", "n_w")}
        self.curriculum_events: list = []
        self.apply_curriculum_each_step = True   # False in a worker: the main process owns the grid
        # training aids, each a curriculum owned like the grid or a fixed value: the bushing stiffness
        # (self.stiffness, self.bushing_scale) and the testing column's share (self.test_column, self.test_share)
        build_survival_schedules(self, cfg.domain_rand, self.dt)
        self._survival = np.zeros(n)                 # policy steps since each environment's own reset
        self.ended_survival = np.zeros(0)            # the survival of the environments that ended this step
        self.domain = DomainRandomizer(cfg.domain_rand.params, cfg.domain_rand.mode, cfg.domain_rand.draw_ranges,
                                       cfg.domain_rand.draw_ranges_share)
        if (self.test_column is not None or self.test_share) and cfg.domain_rand.mode != "train":
            raise ValueError("domain_rand.test_share and domain_rand.test_curriculum widen the training column toward "
                             f"the testing one: they need domain_rand.mode train, not {cfg.domain_rand.mode!r}")
        self.x_int = self.domain.sample(self.rngs, self.test_share)
        self.failure_replay = FailureReplay.from_config(cfg.domain_rand)     # training aid (None when off)
        if self.failure_replay is not None and cfg.domain_rand.mode != "train":
            raise ValueError("domain_rand.failure_replay replays training draws: it needs domain_rand.mode train, "
                             f"not {cfg.domain_rand.mode!r}")
        self._scan_grid = np.stack(np.meshgrid(np.asarray(cfg.scan.x_points, float),
                                               np.asarray(cfg.scan.y_points, float), indexing="ij"), -1).reshape(-1, 2)
        self.num_scan_points = len(self._scan_grid)
        # Body height for rho_0: deck top + foot radius + hip-to-foot (hip joints lie in the trunk frame's xy plane).
        self._start_height = BOARD["deck_top"] + 0.02 + cfg.robot.crouch.hip_to_foot

        # Per-environment state (numpy); torch only at the interface.
        self.episode_length_buf = torch.zeros(n, dtype=torch.long, device=self.device)
        self.actions = np.zeros((n, 12)); self.last_actions = np.zeros((n, 12))
        self.commands = np.zeros((n, self.num_commands))
        self.phase = np.zeros(n); self.phase_period = np.full(n, 8.0)
        self.phase_rate = np.ones(n)          # 1: the clock runs; 0: halted; any other rate: driven
        self.time_since_push = np.zeros(n); self.time_since_command = np.zeros(n)
        self._pending_deck_push = np.zeros((n, 3))   # deck impulse, applied as a force over the next step
        if cfg.sim.contact_force not in ("mean", "last"):
            raise ValueError(f"sim.contact_force must be 'mean' or 'last', got {cfg.sim.contact_force!r}")
        # foot contact forces of the last policy step (sim.contact_force): on the deck, on the ground, in W
        self.foot_deck_force_W = np.zeros((n, 4, 3)); self.foot_ground_force_W = np.zeros((n, 4, 3))
        for key, r in (("board_start_speed", cfg.env.board_start_speed), ("init_phase", cfg.env.init_phase),
                       ("pushing_start.phase", cfg.env.pushing_start.phase)):
            if len(r) != 2 or not r[0] <= r[1]:
                raise ValueError(f"env.{key} must be [low, high] with low <= high, got {r}")
        st = cfg.rewards.pushing_stroke
        if not (st.strokes > 0 and 0.0 < st.duty < 1.0 and st.amplitude >= 0 and st.lift >= 0 and len(st.weights) == 3):
            raise ValueError("rewards.pushing_stroke needs strokes > 0, 0 < duty < 1, amplitude >= 0, lift >= 0 and "
                             f"three weights (x, y, z), got {st.to_dict()}")
        if cfg.rewards.transition_refs.lift < 0:
            raise ValueError(f"rewards.transition_refs.lift must be >= 0, got {cfg.rewards.transition_refs.lift}")
        if cfg.rewards.transition_refs.ground_x_weight < 0:
            raise ValueError("rewards.transition_refs.ground_x_weight must be >= 0, got "
                             f"{cfg.rewards.transition_refs.ground_x_weight}")
        cref = cfg.rewards.com_references
        if not (is_number(cref.gain) and 0.0 <= cref.gain <= 1.0):
            raise ValueError(f"rewards.com_references.gain must be a number in [0, 1], got {cref.gain!r}")
        cr = cfg.rewards.carving_roll
        if not (cr.max_roll > 0 and cr.min_speed > 0):
            raise ValueError(f"rewards.carving_roll needs max_roll > 0 and min_speed > 0, got {cr.to_dict()}")
        cx = cfg.normalization.clip_x_int
        if cx is not None and not (is_number(cx) and cx > 0):
            raise ValueError(f"normalization.clip_x_int must be null or a number > 0, got {cx!r}")
        if cfg.env.phase_rate < 0.0:
            raise ValueError(f"env.phase_rate must be >= 0 (0 holds the clock), got {cfg.env.phase_rate}")
        if not 0.0 <= cfg.env.pushing_start.probability <= 1.0:
            raise ValueError(f"env.pushing_start.probability must be in [0, 1], got {cfg.env.pushing_start.probability}")
        # the PUSHING reference pose as a start (env.pushing_start): trunk frame B in S, and the joints
        self._pushing_start_height = BOARD["wheel_radius"] + self.refs.body_pushing[2]
        self.started_pushing = np.zeros(n, bool)     # which environments' current episode began in that pose
        ts = cfg.env.transition_start
        if not 0.0 <= ts.probability <= 1.0:
            raise ValueError(f"env.transition_start.probability must be in [0, 1], got {ts.probability}")
        unknown = sorted(set(ts.windows) - {"dismount", "mount"})
        if unknown or not ts.windows:
            raise ValueError(f"env.transition_start.windows must name dismount and/or mount, got {list(ts.windows)}")
        if len(ts.progress) != 2 or not 0.0 <= ts.progress[0] <= ts.progress[1] <= 1.0:
            raise ValueError(f"env.transition_start.progress must be [low, high] with 0 <= low <= high <= 1, "
                             f"got {list(ts.progress)}")
        for key, r in (("pushing_start", cfg.env.pushing_start.board_speed), ("transition_start", ts.board_speed)):
            if len(r) != 2 or not 0.0 <= r[0] <= r[1]:
                raise ValueError(f"env.{key}.board_speed must be [low, high] with 0 <= low <= high, got {list(r)}")
        if ts.enabled:                                # every pose of both windows must be within the joint limits
            grid = np.concatenate([np.linspace(0.8, 1.2, 41), np.linspace(1.8, 2.2, 41)]) * math.pi
            try:
                self._transition_pose(grid)
            except ValueError as e:
                raise ValueError(f"env.transition_start: a transition reference pose cannot be reached: {e}") from None
        self.started_transition = np.zeros(n, bool)  # which environments' current episode began mid-transition
        ss = cfg.env.snapshot_start
        if not 0.0 <= ss.probability <= 1.0:
            raise ValueError(f"env.snapshot_start.probability must be in [0, 1], got {ss.probability}")
        if len(ss.blend) != 2 or not 0.0 <= ss.blend[0] <= ss.blend[1] <= 1.0:
            raise ValueError(f"env.snapshot_start.blend must be [low, high] with 0 <= low <= high <= 1, got {list(ss.blend)}")
        bad = [k for k in ss.without if k not in DYNAMIC_SHAPES]
        if bad:
            raise ValueError(f"env.snapshot_start.without {bad}: not parts of the dynamic state {list(DYNAMIC_SHAPES)}")
        self.snapshots = load_snapshots(resolve_snapshot_file(ss.file)) if ss.enabled else None
        if self.snapshots is not None:                 # parts of the dynamic state not restored: they start at 0
            self.snapshots = {k: v for k, v in self.snapshots.items() if k not in ss.without}
            if ss.restore_x_int and "x_int" not in self.snapshots:
                raise ValueError(f"env.snapshot_start.restore_x_int: {ss.file!r} holds no x_int (record it again "
                                 f"with scripts/record_starts.py, which stores it since session 45)")
            if ss.restore_command and "command" not in self.snapshots:
                raise ValueError(f"env.snapshot_start.restore_command: {ss.file!r} holds no command (record it again "
                                 f"with scripts/record_starts.py, which stores it since session 46)")
        self.file_snapshots = self.snapshots          # all of the file's states (select_snapshots picks rows of them)
        self.snapshot_row = np.full(n, -1)           # the row of self.snapshots each environment's current episode
                                                     # began in (-1: not a snapshot start; started_snapshot)
        self.blowups_total = 0
        self.terminated = np.zeros(n, bool); self.time_outs = np.zeros(n, bool)
        self.term_causes = {k: np.zeros(n, bool) for k in ("overturn", "off_board", "board_flip", "trunk_contact",
                                                          "blowup")}
        cs = cfg.normalization.command_scale
        self.command_scale = np.asarray(self._default_command_scale() if cs is None else cs, float)
        if self.command_scale.shape != (self.num_commands,):
            raise ValueError(f"normalization.command_scale must have {self.num_commands} values, got {cs}")
        self._init_rewards()
        self._skill = {name: np.zeros(n) for _, total, count in self.skill_sums for name in (total, count)}
        self._prev_phase = np.zeros(n)        # the phase of the step before (the mount's end, _accumulate_skills)
        self.extras: dict = {}
        self.log_constants: dict = {}          # scalars logged every step (the runner adds the rank layout)
        self._prev = None
        self.reset_idx(np.arange(n))
        self.state = self.world.read_full_state()
        self.obs = self._compute_observations()

    def _default_command_scale(self) -> list:
        ns = self.cfg.normalization
        return [ns.lin_vel, ns.ang_vel]

    def _nominal_posture(self) -> np.ndarray:
        """q0, the posture the actions are offsets from: the crouch of rho_0 (Sec. IV-A)."""
        return crouch_posture(self.cfg.robot.crouch.hip_to_foot, self.cfg.robot.crouch.foot_inset)

    # ------------------------------------------------------------------ rsl-rl interface
    def get_observations(self) -> TensorDict:
        return self.obs

    def reset(self):
        self.reset_idx(np.arange(self.num_envs))
        self.state = self.world.read_full_state()
        self.obs = self._compute_observations()
        return self.obs, self.extras

    def step(self, actions: torch.Tensor):
        a = self._check_actions(actions)
        clip = self.cfg.robot.clip_actions
        self.last_actions = self.actions
        self.actions = np.clip(a, -clip, clip)
        q_target = self.q0 + self.cfg.robot.action_scale * self.actions
        w = self.world
        w.update_com_torque(self.state["body_R"])
        self._apply_deck_pushes()
        mean_force = self.cfg.sim.contact_force == "mean"
        if mean_force:
            self.foot_deck_force_W[:] = 0.0; self.foot_ground_force_W[:] = 0.0
        for _ in range(self.substeps):
            w.substep(q_target)
            if mean_force:
                self.foot_deck_force_W += w.foot_deck_force_W; self.foot_ground_force_W += w.foot_ground_force_W
        if mean_force:
            self.foot_deck_force_W /= self.substeps; self.foot_ground_force_W /= self.substeps
        else:
            self.foot_deck_force_W[:] = w.foot_deck_force_W; self.foot_ground_force_W[:] = w.foot_ground_force_W
        w.ext_deck_force_W[:] = 0.0
        self.state = self.world.read_full_state()
        self.episode_length_buf += 1
        self._advance_clock()
        self._check_termination()
        rew = self._compute_rewards()
        self._accumulate_tracking()
        self._accumulate_skills()
        done = self.terminated | self.time_outs
        env_ids = np.nonzero(done)[0]
        self._survival += 1
        self.ended_survival = self._survival[env_ids].copy()
        self._survival[env_ids] = 0
        if self.failure_replay is not None and len(env_ids):   # the draws that fell (blow-ups excluded), replayed
            fell = env_ids[self.terminated[env_ids] & ~self.term_causes["blowup"][env_ids]]
            self.failure_replay.record(self.x_int[fell])
        log = self._episode_log(env_ids)
        if len(env_ids):
            self._judge_commands(env_ids, self.terminated[env_ids])
            self.reset_idx(env_ids)
            self.state = self.world.read_full_state(env_ids, into=self.state)    # only the reset ones again
        self._resample_commands_and_push()
        if self.apply_curriculum_each_step:
            if self.curriculum is not None:
                self.apply_curriculum()
            record_survival(self, self.ended_survival)          # the values for the resets from the next step on
        # no environment was reset: the state the rewards saw is the state to observe
        self.obs = self._compute_observations(self.frames if len(env_ids) == 0 else None)
        self.extras = {"time_outs": torch.as_tensor(self.time_outs & ~self.terminated, device=self.device),
                       "log": log}
        return (self.obs, torch.as_tensor(rew, dtype=torch.float32, device=self.device),
                torch.as_tensor(done, device=self.device), self.extras)

    def close(self):
        self.world.close()

    def deck_masks(self) -> np.ndarray:
        """(N, H, W) uint8 belly-camera deck masks of the current state (papl/sensors/belly_camera.py,
        the fast path; the ``camera`` config).  Built on first use."""
        if getattr(self, "_masker", None) is None:
            c = self.cfg.camera
            self.camera_spec = CameraSpec(height=int(c.height), width=int(c.width), fov_x_deg=float(c.fov_x_deg),
                                          offset_B=tuple(float(v) for v in c.offset_B), near=float(c.near))
            self._link_names = robot_link_names(self.world.client, self.world.robots[0])
            self._masker = FastDeckMasker(self.camera_spec, default_urdf(), self._link_names)
        s = self.state
        lp, lR = link_frames(self.world.client, self.world.robots, len(self._link_names))
        return self._masker.masks(s["body_pos"], s["body_R"], s["deck_pos"], s["deck_R"], lp, lR)

    def refresh_observations(self) -> TensorDict:
        """Recompute the observation from the current state, after commands or the phase were set
        from outside (evaluation, a navigator); the simulation does not advance."""
        self.obs = self._compute_observations()
        return self.obs

    # ------------------------------------------------------------------ input checks
    def _check_actions(self, actions) -> np.ndarray:
        return check_actions(actions, self.num_envs, self.num_actions)

    # ------------------------------------------------------------------ phase clock
    def _advance_clock(self):
        """phi_t = 2 pi t / T_phi mod 2 pi (Sec. IV-A), advanced at ``phase_rate`` times real time."""
        self.phase = np.mod(self.phase + TWO_PI * self.dt / self.phase_period * self.phase_rate, TWO_PI)

    def set_phase(self, env_ids: Sequence[int] | np.ndarray, phase: float | np.ndarray) -> None:
        """Drive the clock from outside (a navigator, the power experiment): set phi for ``env_ids``."""
        self.phase[np.asarray(env_ids)] = np.mod(phase, TWO_PI)

    def set_phase_rate(self, env_ids: Sequence[int] | np.ndarray, rate: float | np.ndarray) -> None:
        """0 halts the clock, 1 runs it in real time, anything else advances it at that rate."""
        self.phase_rate[np.asarray(env_ids)] = rate

    def hold_phase(self, env_ids: Sequence[int] | np.ndarray, phase: float | np.ndarray) -> None:
        """Set phi and halt the clock there (probes, evaluate.py's --hold_phase).  A reset restarts
        the clock: hold it again after every step that may have reset an environment."""
        self.set_phase(env_ids, phase)
        self.set_phase_rate(env_ids, 0.0)

    def select_snapshots(self, rows: Sequence[int] | np.ndarray) -> None:
        """Start the next snapshot starts from these rows of env.snapshot_start.file alone (a probe's many
        copies of one recorded state: scripts/probe_hop_noise.py); the rows of the file as loaded, not of an
        earlier selection."""
        if self.file_snapshots is None:
            raise ValueError("select_snapshots: env.snapshot_start is not enabled, there are no recorded states")
        rows = np.asarray(rows).ravel()
        m = len(self.file_snapshots["phase"])
        if rows.size == 0 or not np.issubdtype(rows.dtype, np.integer) or rows.min() < 0 or rows.max() >= m:
            raise ValueError(f"select_snapshots: rows must be integers in [0, {m}) (the file's states), got {rows.tolist()}")
        self.snapshots = {k: v[rows] for k, v in self.file_snapshots.items()}

    @property
    def started_snapshot(self) -> np.ndarray:
        """Which environments' current episode began in a recorded state (env.snapshot_start)."""
        return self.snapshot_row >= 0

    @property
    def mode(self) -> np.ndarray:
        return motion_mode(self.phase)

    # ------------------------------------------------------------------ resets
    def reset_idx(self, env_ids: np.ndarray) -> None:
        """Reset only these environments (the others sharing the world are not touched)."""
        env_ids = np.asarray(env_ids, dtype=int)
        if len(env_ids) == 0:
            return
        rngs = [self.rngs[k] for k in env_ids]
        x = self.domain.sample(rngs, self.test_share)
        self.x_int[env_ids] = x if self.failure_replay is None else self.failure_replay.draw(x, rngs)
        self._apply_domain(env_ids)
        self.actions[env_ids] = 0.0; self.last_actions[env_ids] = 0.0    # a snapshot start sets its a_{t-1} in _place
        self._place(env_ids, rngs)
        self._prev_phase[env_ids] = self.phase[env_ids]
        self.foot_deck_force_W[env_ids] = 0.0; self.foot_ground_force_W[env_ids] = 0.0
        self.episode_length_buf[torch.as_tensor(env_ids)] = 0
        self.time_since_push[env_ids] = 0.0
        self._sample_commands(env_ids)
        row = self.snapshot_row[env_ids]
        if self.cfg.env.snapshot_start.restore_command and (row >= 0).any():   # the command the state was ridden under
            self.commands[env_ids[row >= 0]] = self.snapshots["command"][row[row >= 0]]
        for key in self.episode_sums:
            self.episode_sums[key][env_ids] = 0.0
        for v in self._skill.values():
            v[env_ids] = 0.0

    def _place(self, env_ids: np.ndarray, rngs: list) -> None:
        """rho_0 (Sec. IV-A): the board, the robot on it, and the phase clock of a new episode."""
        cfg, w = self.cfg, self.world
        noise = cfg.robot.init_noise
        p_lo, p_hi = cfg.env.init_phase                                  # phi_0 (issue 11; the paper: none given)
        phi0 = np.mod(self._draw(rngs, p_lo, p_hi, 1)[:, 0], TWO_PI) if p_hi > p_lo else np.full(len(env_ids), p_lo % TWO_PI)
        ps = cfg.env.pushing_start
        pushing = (np.zeros(len(env_ids), bool) if not ps.enabled
                   else (phi0 >= ps.phase[0]) & (phi0 <= ps.phase[1])
                   & (self._draw(rngs, 0.0, 1.0, 1)[:, 0] < ps.probability))
        self.started_pushing[env_ids] = pushing
        ts = cfg.env.transition_start
        if ts.enabled:
            mount = in_mount_window(phi0)
            window = np.where(mount, "mount" in ts.windows, "dismount" in ts.windows)
            transition = ((motion_mode(phi0) == TRANSITION) & window & ~pushing
                          & (self._draw(rngs, 0.0, 1.0, 1)[:, 0] < ts.probability))
            if transition.any() and list(ts.progress) != [0.0, 1.0]:    # phi_0 again, at progress u in its window
                u = self._draw(rngs, ts.progress[0], ts.progress[1], 1)[:, 0]
                window_start = np.where(mount, 1.8 * math.pi, 0.8 * math.pi)
                phi0 = np.where(transition, np.mod(window_start + 0.4 * math.pi * u, TWO_PI), phi0)
        else:
            transition = np.zeros(len(env_ids), bool)
        snap = np.zeros(len(env_ids), bool)
        if self.snapshots is not None:                                   # env.snapshot_start: a recorded state
            m = len(self.snapshots["phase"])
            snap = self._draw(rngs, 0.0, 1.0, 1)[:, 0] < cfg.env.snapshot_start.probability
            row = np.minimum((self._draw(rngs, 0.0, 1.0, 1)[:, 0] * m).astype(int), m - 1)
            pushing &= ~snap; transition &= ~snap
            self.started_pushing[env_ids] = pushing
            phi0 = np.where(snap, np.mod(self.snapshots["phase"][row], TWO_PI), phi0)
            if cfg.env.snapshot_start.restore_x_int and snap.any():   # the conditions the state was reached under
                self.x_int[env_ids[snap]] = self.snapshots["x_int"][row[snap]]
                self._apply_domain(env_ids[snap])
        self.snapshot_row[env_ids] = np.where(snap, row, -1) if self.snapshots is not None else -1
        self.started_transition[env_ids] = transition
        v_lo, v_hi = cfg.env.board_start_speed
        v0 = self._draw(rngs, v_lo, v_hi, 1)[:, 0] if v_hi > v_lo else np.full(len(env_ids), float(v_lo))
        for start, which in ((ps, pushing), (ts, transition)):           # a pushing or transition start: its board_speed
            if which.any():
                s_lo, s_hi = start.board_speed
                v_s = self._draw(rngs, s_lo, s_hi, 1)[:, 0] if s_hi > s_lo else np.full(len(env_ids), float(s_lo))
                v0[which] = v_s[which]
        if snap.any():                                   # alpha of snapshot_start.blend: the board speed now, the pose below
            b_lo, b_hi = cfg.env.snapshot_start.blend
            alpha = (self._draw(rngs, b_lo, b_hi, 1)[:, 0] if b_hi > b_lo else np.full(len(env_ids), float(b_lo)))[snap]
            if (alpha < 1.0).any():                      # the references' speed: transition_start.board_speed
                s_lo, s_hi = ts.board_speed
                v_ref = (self._draw(rngs, s_lo, s_hi, 1)[:, 0] if s_hi > s_lo else np.full(len(env_ids), float(s_lo)))[snap]
            else:
                v_ref = 0.0
            v0[snap] = v_ref + alpha * (self.snapshots["board_speed"][row[snap]] - v_ref)
        # a snapshot's dynamic state (snapshots.DYNAMIC_SHAPES; 0 where its file lacks it), alpha of the way
        board_q, board_qd, qd = np.zeros((len(env_ids), 3)), np.zeros((len(env_ids), 3)), np.zeros((len(env_ids), 12))
        if snap.any():
            for key, arr in (("board_q", board_q), ("board_qd", board_qd), ("qd", qd)):
                if key in self.snapshots:
                    arr[snap] = alpha[:, None] * self.snapshots[key][row[snap]]
            if "last_action" in self.snapshots:                          # a_{t-1}, an actor input
                a_prev = alpha[:, None] * self.snapshots["last_action"][row[snap]]
                self.actions[env_ids[snap]] = a_prev; self.last_actions[env_ids[snap]] = a_prev
        for i, k in enumerate(env_ids):
            origin = w.origins[k]
            w.reset_board(k, origin + [0.0, 0.0, BOARD["wheel_radius"]], [0.0, 0.0, 0.0, 1.0], [v0[i], 0.0, 0.0],
                          [0.0, 0.0, 0.0], deck_roll=board_q[i, 0], wheel_omega=v0[i] / BOARD["wheel_radius"],
                          axles=board_q[i, 1:3], rates=board_qd[i])
        dxy = self._draw(rngs, -noise.body_xy, noise.body_xy, 2)
        yaw = self._draw(rngs, -noise.body_yaw, noise.body_yaw, 1)[:, 0]
        # rho_0: the crouch q0 at the deck's centre; a pushing start: q^pushing with the body at p^pushing_B
        q = np.where(pushing[:, None], self.refs.q_pushing, self.q0) + self._draw(rngs, -noise.joint_pos,
                                                                                   noise.joint_pos, 12)
        body = np.where(pushing[:, None], [self.refs.body_pushing[0], self.refs.body_pushing[1], self._pushing_start_height],
                        [0.0, 0.0, self._start_height])
        if transition.any():                                             # env.transition_start: the references at phi_0
            body_t, q_t = self._transition_pose(phi0[transition])
            body[transition] = body_t + [0.0, 0.0, BOARD["wheel_radius"]]
            q[transition] += q_t - self.q0                               # the same joint noise, about the pose
        rpy = np.stack([np.zeros(len(env_ids)), np.zeros(len(env_ids)), yaw], 1)
        vel = np.stack([v0, np.zeros(len(env_ids)), np.zeros(len(env_ids))], 1)
        if snap.any():                                                   # as recorded (alpha 1): no pose noise
            r, s, a = row[snap], self.snapshots, alpha[:, None]
            if (alpha < 1.0).any():                                      # from the references at the recorded phase
                body_t, q_t = self._transition_pose(phi0[snap])
                body_t = body_t + [0.0, 0.0, BOARD["wheel_radius"]]
                rpy_t = np.zeros((len(r), 3))
                vel_t = np.stack([v_ref, np.zeros(len(r)), np.zeros(len(r))], 1)
            else:
                body_t = q_t = rpy_t = vel_t = 0.0
            body[snap] = body_t + a * (s["body_pos_S"][r] + [0.0, 0.0, BOARD["wheel_radius"]] - body_t)
            dxy[snap] = 0.0
            rpy[snap] = rpy_t + a * (s["body_rpy_S"][r] - rpy_t)
            vel[snap] = vel_t + a * (s["body_vel_S"][r] - vel_t)
            q[snap] = q_t + a * (s["q"][r] - q_t)
        for i, k in enumerate(env_ids):
            pos = w.origins[k] + body[i] + [dxy[i, 0], dxy[i, 1], 0.0]
            w.reset_robot(k, pos, euler_to_quat(rpy[i]), vel[i], q[i], qd[i])
        self.phase[env_ids] = phi0
        self.phase_rate[env_ids] = cfg.env.phase_rate                    # 1: the paper's clock; 0: held at phi_0
        lo, hi = cfg.phase.period_range
        self.phase_period[env_ids] = self._draw(rngs, lo, hi, 1)[:, 0]   # T_phi ~ U(4, 12) s per episode

    def _transition_pose(self, phase: np.ndarray) -> tuple:
        """env.transition_start's pose at ``phase``: the body's reference in S (N, 3) and the joints (N, 12)
        that put the feet on their references with the trunk level there (robot.posture's leg IK)."""
        body, feet = mode_references(phase, self.refs, self.cfg.rewards.transition_refs.lift)
        return body, postures(hip_targets(body, feet))

    def _apply_domain(self, env_ids: np.ndarray) -> None:
        """Write x_int into the simulator: Table I, one row per environment."""
        d, w, x = self.domain, self.world, self.x_int
        w.joint_kp[env_ids] = d.get(x[env_ids], "joint_kp")
        w.joint_kd[env_ids] = d.get(x[env_ids], "joint_kd")
        w.com_shift[env_ids] = d.get(x[env_ids], "com_shift")
        if self.cfg.rewards.com_references.enabled:          # aid: the references move against the shift
            wanted = np.zeros((len(env_ids), 3))
            wanted[:, :2] = -self.cfg.rewards.com_references.gain * w.com_shift[env_ids, :2]
            q_c, q_p, self.com_offset[env_ids] = com_shifted_postures(self.refs, wanted)   # within reach
            self.q_ref_carving[env_ids], self.q_ref_pushing[env_ids] = q_c, q_p
        bp = w.board_params
        for name in ("truck_kp", "truck_kd", "bushing_kp", "bushing_kd"):
            getattr(bp, name)[env_ids] = d.get(x[env_ids], name)
        bp.bushing_kp[env_ids] *= self.bushing_scale         # training aid (base.yaml: domain_rand.bushing_*)
        payload, fric, rest = d.get(x, "payload_mass"), d.get(x, "friction"), d.get(x, "restitution")
        deck = d.get(x, "deck_mass")
        for k in env_ids:
            w.set_robot_dynamics(k, payload[k], fric[k], rest[k])
            w.set_deck_mass(k, deck[k])

    # ------------------------------------------------------------------ commands and pushes
    def _sample_commands(self, env_ids: np.ndarray) -> None:
        c = self.cfg.commands
        rngs = [self.rngs[k] for k in env_ids]
        if self.curriculum is not None:
            self.commands[env_ids] = self.curriculum.sample(rngs)
        else:
            lo, hi = np.array([c.lin_vel_x[0], c.ang_vel_yaw[0]]), np.array([c.lin_vel_x[1], c.ang_vel_yaw[1]])
            self.commands[env_ids] = self._draw(rngs, lo, hi, 2)
        self.time_since_command[env_ids] = 0.0
        for v in self._track.values():
            v[env_ids] = 0.0

    def _accumulate_tracking(self) -> None:
        """Per-mode r1 tracking of the current command, for the curriculum."""
        if not hasattr(self, "command_tracking"):
            return
        w, v = self.command_tracking
        carving, pushing = self._mode_now == CARVING, self._mode_now == PUSHING
        self._track["sum_w"] += w * carving; self._track["n_w"] += carving
        self._track["sum_v"] += v * pushing; self._track["n_v"] += pushing

    def _accumulate_skills(self) -> None:
        """Per-episode sums behind ``skill_log_keys``: left feet on the ground and |c_v - v_D,x| in
        PUSHING, feet on the deck and |c_omega - omega_D,z| in CARVING (the evaluation's terms), and the
        feet on the deck where a mount ends."""
        f, k, c = self.frames, self._skill, self.commands
        push, carve = self._mode_now == PUSHING, self._mode_now == CARVING
        k["n_push"] += push; k["n_carve"] += carve
        k["left_ground"] += push * f["foot_on_ground"][:, LEFT_FEET].sum(1)
        k["speed_err"] += push * np.abs(c[:, 0] - f["deck_vel_S"][:, 0])
        k["speed_excess"] += push * (f["deck_vel_S"][:, 0] - c[:, 0])
        k["on_deck"] += carve * f["foot_on_deck"].sum(1)
        k["yaw_err"] += carve * np.abs(c[:, 1] - f["deck_angvel_S"][:, 2])
        mounted = carve & in_mount_window(self._prev_phase)             # the mount window just ended
        k["n_mount"] += mounted; k["mount_feet"] += mounted * f["foot_on_deck"].sum(1)
        self._prev_phase = self.phase.copy()

    @property
    def skill_log_keys(self) -> tuple:
        """The tensorboard keys of ``skill_sums`` (a subclass sets only the table)."""
        return tuple(key for key, _, _ in self.skill_sums)

    def _skill_log(self, env_ids: np.ndarray) -> dict:
        """Means over the ended episodes that had steps in the mode; a figure no such episode had is left out."""
        k, out = self._skill, {}
        for key, total, count in self.skill_sums:
            n = k[count][env_ids]
            seen = n > 0
            if seen.any():
                out[key] = float(np.mean(k[total][env_ids][seen] / n[seen]))
        return out

    def _judge_commands(self, env_ids: np.ndarray, fell: np.ndarray) -> None:
        """Grow the curriculum from the commands of these environments (ending or resampled)."""
        if self.curriculum is None or len(env_ids) == 0:
            return
        t = self._track
        ok = self.curriculum.passed(t["sum_v"][env_ids], t["n_v"][env_ids], t["sum_w"][env_ids],
                                    t["n_w"][env_ids], fell)
        # applied at the end of the step (``apply_curriculum``): every environment samples from the
        # grid as it was when the step began, however the environments are split across workers
        self.curriculum_events.append(self.commands[env_ids][ok])

    def apply_curriculum(self) -> None:
        """Grow the grid from this step's successful commands."""
        for cmds in self.curriculum_events:
            self.curriculum.update(cmds, np.ones(len(cmds), bool))
        self.curriculum_events = []

    def _resample_commands_and_push(self) -> None:
        self.time_since_command += self.dt
        due = np.nonzero(self.time_since_command >= self.cfg.commands.resampling_time_s - 1e-9)[0]
        if len(due):
            self._judge_commands(due, np.zeros(len(due), bool))
            self._sample_commands(due)
        self.time_since_push += self.dt
        due = np.nonzero(self.time_since_push >= self.cfg.domain_rand.push_interval_s - 1e-9)[0]
        if len(due):
            self._push(due)

    def _push(self, env_ids: np.ndarray) -> None:
        """Random impulses to the body and the deck every ``push_interval_s`` (Sec. IV-D)."""
        dr, w = self.cfg.domain_rand, self.world
        rngs = [self.rngs[k] for k in env_ids]
        dv = self._draw(rngs, -dr.push_body_speed, dr.push_body_speed, 2)
        for i, k in enumerate(env_ids):
            w.add_body_velocity(k, dv[i])
        # The deck's impulse is a force held for one policy step; it enters f_D (Sec. III-B).
        dvd = self._draw(rngs, -dr.push_deck_speed, dr.push_deck_speed, 2)
        self._pending_deck_push[env_ids, :2] = dvd * w.board_mass[env_ids, None] / self.dt
        self.time_since_push[env_ids] = 0.0

    def _apply_deck_pushes(self) -> None:
        if np.any(self._pending_deck_push):
            self.world.ext_deck_force_W[:] = self._pending_deck_push
            self._pending_deck_push[:] = 0.0

    # ------------------------------------------------------------------ kinematic quantities
    def _frames(self) -> dict:
        """Quantities in the paper's frames S, D, B, computed once per step for rewards and observations."""
        s, w = self.state, self.world
        R_S, R_B, R_D = s["board_R"], s["body_R"], s["deck_R"]
        f = {}
        f["body_pos_S"] = to_frame(R_S, s["body_pos"] - s["board_pos"])
        f["body_vel_S"] = to_frame(R_S, s["body_vel"])
        f["body_vel_B"] = to_frame(R_B, s["body_vel"])
        f["body_angvel_B"] = to_frame(R_B, s["body_angvel"])
        f["body_rpy_W"] = matrix_to_euler(R_B)
        f["body_rpy_S"] = matrix_to_euler(np.einsum("nji,njk->nik", R_S, R_B))
        f["deck_vel_S"] = to_frame(R_S, s["deck_vel"])
        f["deck_angvel_S"] = to_frame(R_S, s["deck_angvel"])
        f["board_vel_S"] = to_frame(R_S, s["board_vel"])
        f["board_angvel_S"] = to_frame(R_S, s["board_angvel"])
        f["deck_pos_B"] = to_frame(R_B, s["deck_pos"] - s["body_pos"])
        f["deck_rpy_B"] = matrix_to_euler(np.einsum("nji,njk->nik", R_B, R_D))
        f["foot_pos_S"] = to_frame(R_S, s["foot_pos"] - s["board_pos"][:, None])
        f["foot_vel_S"] = to_frame(R_S, s["foot_vel"])
        f["foot_pos_D"] = to_frame(R_D, s["foot_pos"] - s["deck_pos"][:, None])
        f["foot_vel_W"] = s["foot_vel"]
        # foot velocity relative to the deck point under it, in D (r5)
        r_DF = s["foot_pos"] - s["deck_pos"][:, None]
        deck_point_vel = s["deck_vel"][:, None] + np.cross(s["deck_angvel"][:, None], r_DF)
        f["foot_vel_rel_D"] = to_frame(R_D, s["foot_vel"] - deck_point_vel)
        f["body_vel_rel_S"] = to_frame(R_S, s["body_vel"] - s["board_vel"])
        f["foot_rpy_S"] = matrix_to_euler(np.einsum("nji,nfjk->nfik", R_S, s["foot_R"]))
        # finite-difference accelerations over the policy step (zero right after a reset)
        prev = self._prev if self._prev is not None else {}
        cur = {"body_vel": s["body_vel"], "deck_vel": s["deck_vel"], "deck_angvel_S": f["deck_angvel_S"],
               "qd": w.qd}
        acc = {k: (v - prev[k]) / self.dt if k in prev else np.zeros_like(v) for k, v in cur.items()}
        f["body_acc_W"], f["deck_acc_W"], f["deck_angacc_S"], f["qdd"] = (acc["body_vel"], acc["deck_vel"],
                                                                         acc["deck_angvel_S"], acc["qd"])
        f["_cur"] = cur
        force = self.foot_deck_force_W + self.foot_ground_force_W             # sim.contact_force: mean or last
        f["foot_force_W"] = force
        f["foot_contact"] = np.linalg.norm(force, axis=-1) > 1.0
        f["foot_on_deck"] = np.linalg.norm(self.foot_deck_force_W, axis=-1) > 1.0
        f["foot_on_ground"] = np.linalg.norm(self.foot_ground_force_W, axis=-1) > 1.0
        return f

    def _height_scan(self) -> tuple[np.ndarray, np.ndarray]:
        """x_scan: surface height below each grid point and whether it is the deck.

        The scene is flat ground plus the deck (a box), so the scan is computed in closed form:
        each grid point (body-yaw frame around the body) is dropped onto the deck's top plane;
        inside the deck's 0.69 x 0.27 footprint it reads the deck, else the ground (z = 0).
        The trucks and wheels lie under the deck and cannot be seen from above."""
        s = self.state
        yaw = matrix_to_euler(s["body_R"])[:, 2]
        R = yaw_matrix(yaw)[:, :2, :2]
        pts = s["body_pos"][:, None, :2] + np.einsum("nij,pj->npi", R, self._scan_grid)      # (N, P, 2)
        R_D = s["deck_R"]
        nrm = R_D[:, :, 2]                                                            # deck normal in W
        top = s["deck_pos"] + nrm * (BOARD["deck_size"][2] / 2)
        nz = np.where(np.abs(nrm[:, 2]) > 1e-3, nrm[:, 2], 1e-3)
        z = top[:, None, 2] - (nrm[:, None, 0] * (pts[..., 0] - top[:, None, 0])
                               + nrm[:, None, 1] * (pts[..., 1] - top[:, None, 1])) / nz[:, None]
        p3 = np.concatenate([pts, z[..., None]], -1) - top[:, None, :]
        local = to_frame(R_D, p3)
        on_deck = (np.abs(local[..., 0]) <= DECK_HALF[0]) & (np.abs(local[..., 1]) <= DECK_HALF[1]) & (nrm[:, None, 2] > 0.2)
        height = np.where(on_deck, z, 0.0)
        return height, on_deck

    # ------------------------------------------------------------------ observations
    def _compute_observations(self, frames: dict | None = None) -> TensorDict:
        n, s, w, ns = self.num_envs, self.state, self.world, self.cfg.normalization
        f = self.frames = frames if frames is not None else self._frames()
        o = np.concatenate([
            f["body_angvel_B"] * ns.ang_vel,                              # 3
            f["body_rpy_W"][:, :2],                                       # 2 roll, pitch
            self.commands * self.command_scale,                           # 2 c_v, c_omega
            np.cos(self.phase)[:, None], np.sin(self.phase)[:, None],     # 2 phase embedding Phi
            w.q - self.q0,                                                # 12
            w.qd * ns.dof_vel,                                            # 12
            self.actions,                                                 # 12 a_{t-1}
        ], 1)
        height, on_deck = self._height_scan()
        rel_height = np.clip(s["body_pos"][:, None, 2] - height, -1.0, 1.0)
        x_scan = np.concatenate([rel_height, on_deck.astype(float)], 1)
        x_ext = np.concatenate([f["foot_contact"], f["foot_on_deck"], f["deck_pos_B"], f["deck_rpy_B"]], 1).astype(float)
        x_int = self.domain.normalise(self.x_int)
        if ns.clip_x_int is not None:                                 # diagnostic (base.yaml): the network sees
            x_int = np.clip(x_int, -ns.clip_x_int, ns.clip_x_int)    # at most this far out; the dynamics keep x_int
        x_full = np.concatenate([
            x_ext, x_int,                                                 # 14 + 35
            f["body_vel_B"] * ns.lin_vel,                                 # 3
            s["body_pos"][:, 2:3],                                        # 1 body height above ground
            f["body_pos_S"], f["body_rpy_S"],                             # 3 + 3 body relative to S
            f["board_vel_S"] * ns.lin_vel, f["board_angvel_S"] * ns.ang_vel,   # 3 + 3
            w.board_q[:, 0:3], w.board_qd[:, 0:3] * ns.dof_vel,          # 3 + 3 psi_D, delta_F, delta_R and rates
            w.board_qd[:, 3:7] * ns.wheel_omega,                          # 4 wheel spin
            f["foot_pos_S"].reshape(n, 12), (f["foot_vel_S"] * ns.lin_vel).reshape(n, 12),   # 12 + 12
            (f["foot_force_W"] * ns.contact_force).reshape(n, 12),       # 12
            np.stack([np.cos(self.phase), np.sin(self.phase)], 1),        # 2 (also in o; here for critics without o)
        ], 1)
        groups = {"o": o, "x_scan": x_scan, "x_ext": x_ext, "x_int": x_int, "x_full": x_full}
        self._prev = {k: v.copy() for k, v in f["_cur"].items()}   # for the next step's accelerations
        clip = ns.clip_observations
        out = {}
        for k, v in groups.items():
            if not np.all(np.isfinite(v)):   # never reaches the learner: _check_termination resets first
                raise FloatingPointError(f"observation group {k} is not finite after resets")
            out[k] = torch.as_tensor(np.clip(v, -clip, clip), dtype=torch.float32, device=self.device)
        return TensorDict(out, batch_size=[n], device=self.device)

    # ------------------------------------------------------------------ terminations
    def _check_termination(self) -> None:
        s, tc, w = self.state, self.cfg.termination, self.world
        finite = np.ones(self.num_envs, bool)
        for key in ("body_pos", "body_vel", "body_angvel", "board_vel", "deck_pos", "deck_vel", "board_pos"):
            finite &= np.isfinite(s[key]).reshape(self.num_envs, -1).all(1)
        finite &= np.isfinite(w.q).all(1) & np.isfinite(w.qd).all(1) & np.isfinite(w.board_qd).all(1)
        vmax = self.cfg.sim.blowup_speed
        with np.errstate(invalid="ignore"):
            fast = (np.linalg.norm(s["body_vel"], axis=1) > vmax) | (np.linalg.norm(s["deck_vel"], axis=1) > vmax) \
                | (s["body_pos"][:, 2] > self.cfg.sim.blowup_height) | (s["board_pos"][:, 2] > self.cfg.sim.blowup_height)
        blowup = ~finite | fast
        s_safe = {k: np.where(np.isfinite(v), v, 0.0) for k, v in s.items()}
        overturn = s_safe["body_R"][:, 2, 2] < math.cos(tc.max_body_tilt)
        dist = np.linalg.norm(s_safe["body_pos"][:, :2] - s_safe["deck_pos"][:, :2], axis=1)
        off_board = (dist > tc.max_body_board_distance) if self.with_board else np.zeros(self.num_envs, bool)
        board_flip = (s_safe["board_R"][:, 2, 2] < math.cos(tc.max_board_tilt)) | w.deck_ground
        trunk = w.body_collision if tc.trunk_contact else np.zeros(self.num_envs, bool)
        self.term_causes = {"overturn": overturn & ~blowup, "off_board": off_board & ~blowup,
                            "board_flip": board_flip & ~blowup, "trunk_contact": trunk & ~blowup, "blowup": blowup}
        self.terminated = overturn | off_board | board_flip | trunk | blowup
        self.time_outs = (self.episode_length_buf.cpu().numpy() >= self.max_episode_length)
        if blowup.any():
            self.blowups_total += int(blowup.sum())
            self.state = s_safe          # rewards of these environments are computed on zeros, then reset

    # ------------------------------------------------------------------ rewards
    def _init_rewards(self) -> None:
        scales = dict(self.cfg.rewards.scales)
        unknown = [k for k in scales if not hasattr(self, f"_reward_{k}")]
        if unknown:
            valid = sorted(m[len("_reward_"):] for m in dir(self) if m.startswith("_reward_"))
            raise ValueError(f"rewards.scales names unknown terms {unknown}; valid terms: {valid}")
        rc = self.cfg.rewards
        if rc.exp_negative.enabled and rc.only_positive_rewards:
            raise ValueError("rewards.exp_negative.enabled and rewards.only_positive_rewards are two ways to combine "
                             "the terms: set rewards.only_positive_rewards=false to use exp_negative")
        if rc.exp_negative.enabled and not float(rc.exp_negative.sigma) > 0.0:
            raise ValueError(f"rewards.exp_negative.sigma must be > 0, got {rc.exp_negative.sigma}")
        for key in ("coast_speed_overspeed", "pushing_overspeed_margin"):   # a non-number: load_config's error
            if not float(rc[key]) >= 0.0:
                raise ValueError(f"rewards.{key} must be >= 0, got {rc[key]}")
        if not float(rc.total_scale) > 0.0:
            raise ValueError(f"rewards.total_scale must be > 0, got {rc.total_scale}")
        self.reward_total_scale = float(rc.total_scale)
        factor = self.dt if self.cfg.rewards.scale_by_dt else 1.0
        self.reward_scales = {k: float(v) * factor for k, v in scales.items() if v != 0}
        self.reward_functions = {k: getattr(self, f"_reward_{k}") for k in self.reward_scales}
        self.episode_sums = {k: np.zeros(self.num_envs) for k in self.reward_scales}

    def _compute_rewards(self) -> np.ndarray:
        rew = np.zeros(self.num_envs)
        self.frames = self._frames()
        self._mode_now = self.mode
        self._safety_cache = None                      # the five r11 events: computed once per step
        blow = self.term_causes["blowup"]
        term = np.zeros(self.num_envs)
        neg = np.zeros(self.num_envs)
        for name, fn in self.reward_functions.items():
            r = self.reward_scales[name] * fn()
            r = np.where(blow, 0.0, r)
            self.episode_sums[name] += r
            if name == "termination":
                term = r
            else:                                      # the positive and the negative part of each term
                rew += np.maximum(r, 0.0)
                neg += np.minimum(r, 0.0)
        rc = self.cfg.rewards
        if rc.exp_negative.enabled:                    # walk-these-ways: r_pos * exp(r_neg / sigma)
            rew = rew * np.exp(neg / float(rc.exp_negative.sigma))
        else:
            rew = rew + neg
            if rc.only_positive_rewards:               # legged_gym: clipped at 0
                rew = np.maximum(rew, 0.0)
        self._safety_cache = None
        return (rew + term) * self.reward_total_scale

    def _episode_log(self, env_ids: np.ndarray) -> dict:
        log = {}
        if len(env_ids):
            for k, v in self.episode_sums.items():
                log[f"Episode_Reward/{k}"] = float(np.mean(v[env_ids]))
            log.update(self._skill_log(env_ids))
        for k, v in self.term_causes.items():
            log[f"Episode_Termination/{k}"] = float(np.sum(v))
        log["Episode_Termination/time_out"] = float(np.sum(self.time_outs & ~self.terminated))
        if self.with_board:                            # the falls (not blow-ups) by the protocol's phase windows
            fell = self.terminated & ~self.term_causes["blowup"]
            names = violation_window(self.phase[fell]) if fell.any() else np.array([], dtype=object)
            for name, _, _ in VIOLATION_WINDOWS:
                log[f"Episode_Falls/{name}"] = float(np.sum(names == name))
            if self.snapshots is not None:             # the episodes begun in a recorded state: how they ended
                log["Episode_Falls/snapshot_fell"] = float(np.sum(fell & self.started_snapshot))
                log["Episode_Falls/snapshot_time_out"] = float(np.sum(self.time_outs & ~self.terminated
                                                                      & self.started_snapshot))
        log["Sim/blowups_total"] = float(self.blowups_total)
        if self.curriculum is not None:
            log["Curriculum/coverage"] = self.curriculum.coverage
        log["Curriculum/bushing_scale"] = float(self.bushing_scale)
        log["Curriculum/test_share"] = float(self.test_share)
        if self.failure_replay is not None:
            log["DomainRand/failure_replay_kept"] = float(len(self.failure_replay.kept))
            log["DomainRand/failure_replayed_total"] = float(self.failure_replay.replayed)
        log.update(self.log_constants)
        return log

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _draw(rngs, low, high, dim: int) -> np.ndarray:
        """(len(rngs), dim) uniform draws, one row from each environment's own generator."""
        return np.array([r.uniform(low, high, dim) for r in rngs]).reshape(len(rngs), dim)
