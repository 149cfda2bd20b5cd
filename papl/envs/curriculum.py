"""Grid-adaptive command curriculum (Margolis et al., walk-these-ways; paper Sec. IV-A, Fig. 3-(2)).

The command space (c_v, c_omega) is split into a grid of cells.  Only active cells are
sampled (uniformly within a cell).  Training starts with the cells around an easy command;
a cell's neighbours (3 x 3) become active when an environment that rode a command from that
cell tracked it well: its mean r1 tracking value exp(-eps1 / 0.3) passed the threshold in every
mode it spent at least ``min_samples`` steps in (c_v is tracked in PUSHING, c_omega in
CARVING), and it did not fall.  The covered fraction of the grid is logged every step.
"""
from __future__ import annotations

import numpy as np


class GridCurriculum:
    def __init__(self, v_range, w_range, num_bins_v: int, num_bins_w: int, init_v, init_w,
                 threshold_v: float, threshold_w: float, min_samples: int):
        if num_bins_v < 1 or num_bins_w < 1:
            raise ValueError("curriculum.num_bins_v and num_bins_w must be >= 1")
        self.v_edges = np.linspace(v_range[0], v_range[1], num_bins_v + 1)
        self.w_edges = np.linspace(w_range[0], w_range[1], num_bins_w + 1)
        self.active = np.zeros((num_bins_v, num_bins_w), bool)
        v_lo, v_hi = self.v_edges[:-1], self.v_edges[1:]
        w_lo, w_hi = self.w_edges[:-1], self.w_edges[1:]
        tol = 1e-9                                    # edges from linspace carry rounding error
        rows = (v_hi > init_v[0] + tol) & (v_lo < init_v[1] - tol)
        cols = (w_hi > init_w[0] + tol) & (w_lo < init_w[1] - tol)
        self.active[np.ix_(rows, cols)] = True
        if not self.active.any():
            raise ValueError(f"curriculum init_v {init_v} / init_w {init_w} select no cell of the grid")
        self.threshold_v, self.threshold_w, self.min_samples = threshold_v, threshold_w, int(min_samples)

    @classmethod
    def from_config(cls, commands_cfg) -> "GridCurriculum | None":
        """The curriculum of ``commands.curriculum`` over ``commands.lin_vel_x`` x ``ang_vel_yaw``; None if disabled."""
        cc = commands_cfg.curriculum
        if not cc.enabled:
            return None
        return cls(commands_cfg.lin_vel_x, commands_cfg.ang_vel_yaw, cc.num_bins_v, cc.num_bins_w, cc.init_v,
                   cc.init_w, cc.threshold_v, cc.threshold_w, cc.min_samples)

    @property
    def coverage(self) -> float:
        return float(self.active.mean())

    def cell_of(self, commands: np.ndarray) -> np.ndarray:
        """(M, 2) commands -> (M, 2) cell indices."""
        i = np.clip(np.searchsorted(self.v_edges, commands[:, 0], side="right") - 1, 0, self.active.shape[0] - 1)
        j = np.clip(np.searchsorted(self.w_edges, commands[:, 1], side="right") - 1, 0, self.active.shape[1] - 1)
        return np.stack([i, j], 1)

    def sample(self, rngs) -> np.ndarray:
        """(len(rngs), 2) commands from the active cells, one from each environment's generator:
        cells equally likely, uniform inside a cell."""
        cells = np.argwhere(self.active)
        n = len(rngs)
        pick = cells[[r.integers(len(cells)) for r in rngs]] if n else np.zeros((0, 2), int)
        u = np.array([r.uniform(size=2) for r in rngs]).reshape(n, 2)
        v = self.v_edges[pick[:, 0]] + u[:, 0] * (self.v_edges[pick[:, 0] + 1] - self.v_edges[pick[:, 0]])
        w = self.w_edges[pick[:, 1]] + u[:, 1] * (self.w_edges[pick[:, 1] + 1] - self.w_edges[pick[:, 1]])
        return np.stack([v, w], 1)

    def passed(self, sum_v, n_v, sum_w, n_w, fell) -> np.ndarray:
        """Did each ridden command pass?  Every mode seen >= min_samples steps must pass its
        threshold, at least one mode must have been seen, and the robot must not have fallen."""
        seen_v, seen_w = n_v >= self.min_samples, n_w >= self.min_samples
        ok_v = ~seen_v | (sum_v / np.maximum(n_v, 1) >= self.threshold_v)
        ok_w = ~seen_w | (sum_w / np.maximum(n_w, 1) >= self.threshold_w)
        return (seen_v | seen_w) & ok_v & ok_w & ~fell

    def update(self, commands: np.ndarray, success: np.ndarray) -> int:
        """Grow the grid around the cells of the successful commands; returns the cells added."""
        before = int(self.active.sum())
        for i, j in self.cell_of(commands[success]):
            self.active[max(i - 1, 0):i + 2, max(j - 1, 0):j + 2] = True
        return int(self.active.sum()) - before

    def state_dict(self) -> dict:
        return {"active": self.active.copy()}

    def load_state_dict(self, state: dict) -> None:
        if state["active"].shape != self.active.shape:
            raise ValueError(f"curriculum grid {state['active'].shape} does not match {self.active.shape}")
        self.active = state["active"].copy()


class SurvivalSchedule:
    """A training aid's value moved by ``step`` from ``start`` toward ``end`` each time the robot survives:
    when the mean length of the last ``window`` episodes that ended reaches ``advance_survival_s``.
    Survival counts policy steps since the environment's own reset, not rsl-rl's episode counter (which
    starts at random lengths), and the window is emptied after every change.  The environment (or the
    workers' main process) owns it and checkpoints carry its state under ``state_key``."""

    state_key = "value"
    config_key = ""
    env_attr = ""          # the environment's attribute holding the schedule (None when it is off)
    drives = ""            # the environment's attribute its value sets (for the resets from then on)

    def __init__(self, start: float, end: float, step: float, advance_survival_s: float, window: int, dt: float):
        self.check(start, end, step, window)
        self.start, self.end, self.step = float(start), float(end), float(step)
        self.threshold_steps = float(advance_survival_s) / dt
        self.window = int(window)
        self.value = float(start)
        self._recent: list = []
        self.changes = 0

    @staticmethod
    def check(start, end, step, window) -> None:
        if step <= 0 or window < 1:
            raise ValueError("a survival schedule needs step > 0 and window >= 1")

    @classmethod
    def from_config(cls, domain_cfg, dt: float):
        c = getattr(domain_cfg, cls.config_key)
        if not c.enabled:
            return None
        return cls(c.start, c.end, c.step, c.advance_survival_s, c.window, dt)

    def record(self, survived_steps) -> bool:
        """The survival of episodes that just ended; True when the value changed."""
        falling = self.end < self.start
        if (self.value <= self.end) if falling else (self.value >= self.end):
            return False
        self._recent.extend(float(x) for x in np.asarray(survived_steps).ravel())
        if len(self._recent) < self.window:
            return False
        self._recent = self._recent[-self.window:]
        if np.mean(self._recent) < self.threshold_steps:
            return False
        if falling:
            self.value = max(self.end, round(self.value - self.step, 6))
        else:
            self.value = min(self.end, round(self.value + self.step, 6))
        self._recent = []
        self.changes += 1
        return True

    def state_dict(self) -> dict:
        return {self.state_key: self.value, "recent": list(self._recent), "changes": self.changes}

    def load_state_dict(self, state: dict) -> None:
        self.value = float(state[self.state_key])
        self._recent = list(state.get("recent", []))
        self.changes = int(state.get("changes", 0))


class StiffnessCurriculum(SurvivalSchedule):
    """Bushing stiffness curriculum (issue 11; a training aid, not in the paper; base.yaml:
    domain_rand.bushing_curriculum): the simulated bushing K_P is Table I's draw times ``scale``.
    Training starts stiff (``start``, the deck hard to tip) and relaxes by ``step`` down to ``end``
    (1: the paper's bushing) each time the robot survives (``SurvivalSchedule``)."""

    state_key = "scale"
    config_key = "bushing_curriculum"
    env_attr, drives, fixed_key = "stiffness", "bushing_scale", "bushing_kp_scale"

    @staticmethod
    def check(start, end, step, window) -> None:
        if not start >= end > 0 or step <= 0 or window < 1:
            raise ValueError("domain_rand.bushing_curriculum needs start >= end > 0, step > 0, window >= 1")

    @property
    def scale(self) -> float:
        return self.value

    @scale.setter
    def scale(self, v: float) -> None:
        self.value = float(v)


class TestColumnCurriculum(SurvivalSchedule):
    """From Table I's training column to its testing column (issue 11, session 15; a training aid, not in
    the paper; base.yaml: domain_rand.test_curriculum): x_int is drawn from every parameter's training
    range widened a share ``share`` of the way to its testing range (``DomainRandomizer.sample``), and the
    share rises by ``step`` up to ``end`` (1: the testing column) each time the robot survives
    (``SurvivalSchedule``), as automatic domain randomisation widens its ranges (OpenAI et al. 2019)."""

    __test__ = False                     # not a pytest class
    state_key = "share"
    config_key = "test_curriculum"
    env_attr, drives, fixed_key = "test_column", "test_share", "test_share"

    @staticmethod
    def check(start, end, step, window) -> None:
        if not 0.0 <= start <= end <= 1.0 or step <= 0 or window < 1:
            raise ValueError("domain_rand.test_curriculum needs 0 <= start <= end <= 1, step > 0, window >= 1")

    @property
    def share(self) -> float:
        return self.value


# every survival schedule an environment may own (checkpoints, the workers' main process, the kickstart)
SURVIVAL_SCHEDULES = (StiffnessCurriculum, TestColumnCurriculum)


def build_survival_schedules(owner, domain_cfg, dt: float) -> None:
    """Give ``owner`` (an environment, the workers' main process) every schedule enabled in ``domain_cfg``
    (``owner.<env_attr>``, None when off) and the value each drives (``owner.<drives>``): the schedule's
    value, or the fixed value of ``domain_cfg.<fixed_key>`` when the schedule is off."""
    for kind in SURVIVAL_SCHEDULES:
        schedule = kind.from_config(domain_cfg, dt)
        setattr(owner, kind.env_attr, schedule)
        fixed = float(getattr(domain_cfg, kind.fixed_key))
        setattr(owner, kind.drives, schedule.value if schedule is not None else fixed)


def record_survival(owner, survived) -> None:
    """Feed the ended episodes' survival to every schedule ``owner`` holds and set the values they drive."""
    for kind in SURVIVAL_SCHEDULES:
        schedule = getattr(owner, kind.env_attr, None)
        if schedule is not None:
            schedule.record(survived)
            setattr(owner, kind.drives, schedule.value)
