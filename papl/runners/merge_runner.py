"""``MergeRunner``: the skills of several experts, each trained for a part of the phase cycle, in one actor.

The stages of docs/RESULTS.md learn the cycle's parts apart (pushing alone, the mount from inside it,
carving); the task wants one network.  This is policy distillation (Rusu et al. 2016) with DAgger's
state distribution (Ross et al. 2011): each window of the clock (Sec. IV-A) names the expert that acts
there, and the student learns the acting expert's mean action on the states it visits itself.

Windows, in units of pi (``PHASE_WINDOWS``): carving [0.2, 0.8), dismount [0.8, 1.2), pushing
[1.2, 1.8), mount [1.8, 2.2) (wrapping through 0).  Every window has exactly one expert.  ``edges``
moves the windows' boundaries (``parse_edges``, e.g. (0.8, 1.2, 1.6, 2.2): the mount's expert takes
over at 1.6 pi, in late PUSHING); the windows keep their names and order.  ``handoff`` says what a_{t-1}
(an actor input) an expert sees on the step it takes an environment over: the previous expert's action
("shared"), or 0 ("fresh"), as at the start of every episode it was trained on (docs/RESULTS.md,
session 12: the pushing expert's last action holds the mount's expert in the pushing stance).

Every expert is a PPO checkpoint of the same task network, fed the same observations (its
``normalization`` settings must agree).  The student is that network, started from the ``init``
expert (its weights, its critic, its curriculum states).  Every iteration:

1. Roll out ``num_steps_per_env`` steps in every environment.  Each step is acted by the composed
   teacher with probability beta = max(0, 1 - it / beta_iterations), else by the student (its mean
   action, plus ``action_noise`` times N(0, 1) in action units: DART's noise, states a little off the
   student's path); pure student from iteration ``beta_iterations`` on.
2. Label every step with the composed teacher's mean action; append (observation, label, window) to
   a ring buffer of the newest ``buffer_size`` samples.
3. ``num_updates`` Adam steps on mini-batches: the mean squared error of the student's mean action.

Checkpoints are ordinary PPO checkpoints of the task (``PaplRunner.save``, atomic): the student as
the actor, the init expert's critic, the optimizer's moments cleared, so ``evaluate.py``, ``play.py``
and ``train.py --resume_from`` take them like any other.  Tensorboard: ``Loss/bc`` and
``Loss/bc_<window>``, ``Merge/beta``, ``Merge/dataset_size``, ``Train/mean_episode_length`` and
``Train/mean_reward`` of the rollouts, the environment's ``Episode_*`` figures.
"""
from __future__ import annotations

import os
import time

import numpy as np
import torch

from papl.envs.skate_env import O_LAST_ACTION
from papl.runners.episodes import EpisodeTally
from papl.runners.papl_runner import CheckpointError, loaded_runner, resolve_policy

PHASE_WINDOWS = {"carving": (0.2, 0.8), "dismount": (0.8, 1.2), "pushing": (1.2, 1.8), "mount": (1.8, 2.2)}
WINDOW_NAMES = tuple(PHASE_WINDOWS)


DEFAULT_EDGES = tuple(PHASE_WINDOWS[w][1] for w in WINDOW_NAMES)     # (0.8, 1.2, 1.8, 2.2): each window's end
HANDOFFS = ("shared", "fresh")                                        # PhaseExperts: a_{t-1} at a take-over


def parse_edges(text) -> tuple[float, ...]:
    """The windows' ends in units of pi, carving's, dismount's, pushing's, mount's (``"0.8,1.2,1.6,2.2"``
    or a sequence): increasing, the mount's end in [2, carving's end + 2) (it wraps through 0, and carving
    [mount's end - 2, carving's end) is not empty).  A ValueError names what is wrong."""
    try:
        e = tuple(float(x) for x in (text.split(",") if isinstance(text, str) else text))
    except ValueError:
        raise ValueError(f"window edges must be four numbers (units of pi), got {text!r}") from None
    if len(e) != len(WINDOW_NAMES) or not all(np.isfinite(e)):
        raise ValueError(f"window edges must be four numbers (the ends of {list(WINDOW_NAMES)}), got {text!r}")
    if not all(a < b for a, b in zip(e, e[1:])) or not (2.0 <= e[3] < e[0] + 2.0) or e[0] <= 0:
        raise ValueError(f"window edges {e} must increase, with carving's end > 0 and the mount's end in "
                         f"[2, carving's end + 2)")
    return e


def phase_window(phase, edges=DEFAULT_EDGES) -> np.ndarray:
    """The index in ``WINDOW_NAMES`` of the window each phase (any real; taken mod 2 pi) is in, the
    windows ending at ``edges`` (units of pi)."""
    u = np.mod(np.asarray(phase, float), 2 * np.pi) / np.pi
    u = np.where(u + 2.0 < edges[3], u + 2.0, u)           # [0, 0.2) pi is the mount window's end
    return np.searchsorted(np.asarray(edges[:-1]), u, side="right")


ENSEMBLE_SEPARATOR = "+"                                                # an expert "A+B+C": the mean of A, B, C


def expert_members(spec: str) -> list[str]:
    """The checkpoints of one expert: ``"A"`` is A alone, ``"A+B+C"`` the ensemble of A, B and C (the mean of
    their mean actions; session 30).  A ValueError names an empty or repeated member."""
    members = [m.strip() for m in str(spec).split(ENSEMBLE_SEPARATOR)]
    if not all(members):
        raise ValueError(f"expert {spec!r} has an empty member (ensembles are CHECKPOINT+CHECKPOINT+...)")
    if len(set(members)) != len(members):
        raise ValueError(f"expert {spec!r} names a member twice")
    return members


def all_members(specs) -> list[str]:
    """Every checkpoint the experts ``specs`` name (an ensemble's members one by one), sorted, each once."""
    return sorted({m for spec in specs for m in expert_members(spec)})


def parse_assignment(specs: list[str]) -> dict[str, str]:
    """``["pushing,dismount=PATH", "carving,mount=PATH2"]`` -> {window: PATH}; every window exactly once.
    A PATH may be an ensemble ``A+B+C`` (``expert_members``)."""
    out = {}
    for spec in specs:
        if "=" not in spec:
            raise ValueError(f"--expert wants WINDOW[,WINDOW...]=CHECKPOINT, got {spec!r}")
        names, path = spec.split("=", 1)
        expert_members(path)
        for w in (s.strip() for s in names.split(",")):
            if w not in PHASE_WINDOWS:
                raise ValueError(f"unknown phase window {w!r} in --expert {spec!r}; windows: {list(WINDOW_NAMES)}")
            if w in out:
                raise ValueError(f"phase window {w!r} has two experts ({out[w]} and {path})")
            out[w] = path
    missing = [w for w in WINDOW_NAMES if w not in out]
    if missing:
        raise ValueError(f"phase windows without an expert: {missing} (each of {list(WINDOW_NAMES)} needs one)")
    return out


def expert_scales(path: str) -> tuple[str, dict]:
    """An expert's task and its observation scales (``normalization``, the task's defaults filled in for
    keys its stored config predates)."""
    from papl.tasks import run_task_config
    task, cfg = run_task_config(resolve_policy(path)[1])
    return task, cfg.normalization.to_dict()


def check_expert_scales(paths, task: str, normalization: dict, against: str) -> None:
    """Every expert (every member of an ensemble) is of ``task`` and reads its observations at
    ``normalization`` (``against`` names whose they are), or a ``CheckpointError`` names the first that does not."""
    for path in all_members(paths):
        t, scales = expert_scales(path)
        if t != task:
            raise CheckpointError(f"expert {path} is task {t!r}, {against} is {task!r}")
        if scales != normalization:
            raise CheckpointError(f"expert {path} reads its observations at other scales than {against} "
                                  f"(normalization {scales} vs {normalization})")


class MeanActor(torch.nn.Module):
    """An ensemble of actors as one: the mean of their mean actions (each reads the observations through its
    own normaliser).  Session 30: the checkpoints of one line fall on different trials (docs/RESULTS.md,
    session 29), so their mean may fall on fewer; a teacher for kickstarting or DAgger onto one network."""

    def __init__(self, actors):
        super().__init__()
        if len(actors) < 2:
            raise ValueError("an ensemble needs at least two actors")
        self.members = torch.nn.ModuleList(actors)

    def forward(self, obs):
        return torch.stack([actor(obs) for actor in self.members]).mean(0)


def load_expert(env, cfg, spec: str, device: str = "cpu"):
    """The frozen actor of one expert: a checkpoint's (``resolve_policy``), or an ensemble's ``MeanActor``."""
    actors = []
    for p in expert_members(spec):
        actor = loaded_runner(env, cfg, resolve_policy(p)[0], device).alg.get_policy()
        actor.eval()
        for q in actor.parameters():
            q.requires_grad_(False)
        actors.append(actor)
    return actors[0] if len(actors) == 1 else MeanActor(actors).eval()


class PhaseExperts:
    """The composed teacher: the mean action of the expert whose window each environment's clock is in
    (an expert may be an ensemble, ``A+B+C``: the mean of its members' mean actions)."""

    def __init__(self, env, cfg, assignment: dict[str, str], device: str = "cpu", edges=DEFAULT_EDGES,
                 handoff: str = "shared"):
        """``handoff``: what an expert that takes an environment over sees as a_{t-1} on that first step
        (``HANDOFFS``): "shared", the environment's a_{t-1} (the previous expert's action); "fresh", 0, as
        at the start of every episode it was trained on, its own actions from then on."""
        if handoff not in HANDOFFS:
            raise ValueError(f"unknown hand-off {handoff!r}; one of {list(HANDOFFS)}")
        self.edges, self.handoff = parse_edges(edges), handoff
        self._who_prev = None                               # the acting expert of each environment, last step
        self.paths = sorted(set(assignment.values()))
        self.actors = [load_expert(env, cfg, p, device) for p in self.paths]
        # window index -> actor index
        self.of_window = np.array([self.paths.index(assignment[w]) for w in WINDOW_NAMES])

    def window(self, phase) -> np.ndarray:
        """The window (index in ``WINDOW_NAMES``) of each phase, with this composition's edges."""
        return phase_window(phase, self.edges)

    def step_inputs(self, phase) -> tuple[np.ndarray, np.ndarray | None]:
        """This step's window of every environment and, with the "fresh" hand-off, whether its expert
        takes it over at this step (else None).  Stateful: call it once per environment step, before
        acting.  A reset environment's a_{t-1} is 0 already, so a take-over there changes nothing, unless
        its episode began in a recorded state with its a_{t-1} (env.snapshot_start): the taking expert
        then sees 0 on that first step too."""
        window = self.window(phase)
        if self.handoff == "shared":
            return window, None
        who = self.of_window[window]
        fresh = np.zeros(len(who), bool) if self._who_prev is None else who != self._who_prev
        self._who_prev = who
        return window, fresh

    def __call__(self, obs, window: np.ndarray, fresh: np.ndarray | None = None) -> torch.Tensor:
        """The acting expert's mean action; rows where ``fresh`` see a_{t-1} = 0 (``step_inputs``)."""
        who = self.of_window[window]
        if fresh is not None and fresh.any():
            obs = obs.clone()
            obs["o"][torch.from_numpy(np.asarray(fresh)).to(obs["o"].device), O_LAST_ACTION] = 0.0
        out = None
        with torch.no_grad():
            for i, actor in enumerate(self.actors):
                rows = who == i
                if not rows.any():
                    continue
                a = actor(obs)
                if out is None:
                    out = torch.zeros_like(a)
                mask = torch.from_numpy(rows).to(a.device)[:, None]
                out = torch.where(mask, a, out)
        return out


class MergeDataset:
    """A ring buffer of (actor observation groups, teacher action, window)."""

    def __init__(self, capacity: int, dims: dict, action_dim: int):
        self.capacity, self.size, self.head = int(capacity), 0, 0
        self.obs = {g: np.zeros((self.capacity, d), np.float32) for g, d in dims.items()}
        self.actions = np.zeros((self.capacity, action_dim), np.float32)
        self.window = np.zeros(self.capacity, np.int64)

    def add(self, obs: dict, actions: np.ndarray, window: np.ndarray) -> None:
        n = len(actions)
        idx = (self.head + np.arange(n)) % self.capacity
        for g in self.obs:
            self.obs[g][idx] = obs[g]
        self.actions[idx] = actions
        self.window[idx] = window
        self.head = int((self.head + n) % self.capacity)
        self.size = int(min(self.capacity, self.size + n))

    def sample(self, batch: int, rng: np.random.Generator):
        i = rng.integers(0, self.size, size=min(int(batch), self.size))
        return ({g: torch.from_numpy(v[i]) for g, v in self.obs.items()}, torch.from_numpy(self.actions[i]),
                self.window[i])


class MergeRunner:
    def __init__(self, env, cfg, assignment: dict[str, str], init: str, log_dir: str | None = None,
                 device: str = "cpu", num_steps_per_env: int = 24, beta_iterations: int = 20,
                 action_noise: float = 0.0, buffer_size: int = 200_000, num_updates: int = 40,
                 batch_size: int = 1024, learning_rate: float = 3e-4, save_interval: int = 25, seed: int = 0,
                 edges=DEFAULT_EDGES, handoff: str = "shared", student: str | None = None):
        """``init``: the expert whose environment config the run uses and, unless ``student`` names
        another checkpoint of the same network (e.g. an earlier merge, to go on with it), whose weights the
        student starts from."""
        if init not in assignment.values():
            raise CheckpointError(f"--init {init} is not one of the experts {sorted(set(assignment.values()))}")
        for name, v in (("num_steps_per_env", num_steps_per_env), ("num_updates", num_updates),
                        ("batch_size", batch_size), ("buffer_size", buffer_size), ("save_interval", save_interval)):
            if int(v) < 1:
                raise ValueError(f"{name} must be >= 1, got {v}")
        if action_noise < 0 or learning_rate <= 0:
            raise ValueError("action_noise must be >= 0 and learning_rate > 0")
        self.env, self.cfg, self.device, self.log_dir = env, cfg, torch.device(device), log_dir
        self.teacher = PhaseExperts(env, cfg, assignment, device, edges, handoff)
        # the student last: its curriculum states (command grid, bushing) are the ones the env keeps
        self.runner = loaded_runner(env, cfg, resolve_policy(student or init)[0], device)
        self.runner.alg.optimizer.state.clear()             # PPO's Adam moments belong to the init weights
        self.student = self.runner.alg._raw_actor
        self.groups = list(self.student.obs_groups)
        self.num_steps_per_env, self.beta_iterations = int(num_steps_per_env), int(beta_iterations)
        self.action_noise, self.num_updates, self.batch_size = float(action_noise), int(num_updates), int(batch_size)
        self.save_interval = int(save_interval)
        obs = env.get_observations()
        self.action_dim = int(self.teacher(obs, np.zeros(env.num_envs, np.int64)).shape[1])
        self.dataset = MergeDataset(buffer_size, {g: int(obs[g].shape[1]) for g in self.groups}, self.action_dim)
        self.optimizer = torch.optim.Adam([p for n, p in self.student.named_parameters()
                                           if not n.startswith("distribution.") and p.requires_grad],
                                          lr=float(learning_rate))
        self.rng = np.random.default_rng(seed)
        self.current_iteration = 0
        self.writer = None
        self.last_scalars: dict = {}

    def beta(self, it: int) -> float:
        return 0.0 if self.beta_iterations <= 0 else max(0.0, 1.0 - it / self.beta_iterations)

    def learn(self, num_iterations: int) -> None:
        if self.log_dir is not None and self.writer is None:
            from torch.utils.tensorboard import SummaryWriter
            self.writer = SummaryWriter(self.log_dir)
        env, n = self.env, self.env.num_envs
        tally = EpisodeTally(n)
        start = self.current_iteration
        for it in range(start, start + num_iterations):
            t0 = time.monotonic()
            beta = self.beta(it)
            tally.clear()
            obs = env.get_observations()
            for _ in range(self.num_steps_per_env):
                window, fresh = self.teacher.step_inputs(env.phase)
                a_teacher = self.teacher(obs, window, fresh)      # the label: the acting expert's mean action
                with torch.no_grad():
                    a_student = self.student(obs)
                if self.action_noise > 0:
                    a_student = a_student + self.action_noise * torch.from_numpy(
                        self.rng.standard_normal(a_student.shape).astype(np.float32)).to(a_student.device)
                use_teacher = torch.from_numpy(self.rng.random(n) < beta).to(a_student.device)[:, None]
                self.dataset.add({g: obs[g].cpu().numpy() for g in self.groups}, a_teacher.cpu().numpy(), window)
                obs, rew, done, extras = env.step(torch.where(use_teacher, a_teacher, a_student))
                tally.record(rew, done, extras)
            t1 = time.monotonic()
            losses = self.update()
            t2 = time.monotonic()
            self.current_iteration = it
            self._log(it, beta, losses, tally, t1 - t0, t2 - t1)
            if self.log_dir is not None and ((it - start) % self.save_interval == 0 or it == start + num_iterations - 1):
                self.save(os.path.join(self.log_dir, f"model_{it}.pt"))
        if self.writer is not None:
            self.writer.flush()

    def update(self) -> dict:
        self.student.train()
        sums = np.zeros(len(WINDOW_NAMES)); counts = np.zeros(len(WINDOW_NAMES)); total = 0.0
        for _ in range(self.num_updates):
            obs, target, window = self.dataset.sample(self.batch_size, self.rng)
            pred = self.student({g: v.to(self.device) for g, v in obs.items()})
            err = ((pred - target.to(self.device)) ** 2).mean(-1)
            loss = err.mean()
            self.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(self.student.parameters(), 1.0)
            self.optimizer.step()
            total += float(loss.detach())
            e = err.detach().cpu().numpy()
            np.add.at(sums, window, e); np.add.at(counts, window, 1)
        self.student.eval()
        out = {"bc": total / self.num_updates}
        out |= {f"bc_{w}": sums[i] / counts[i] for i, w in enumerate(WINDOW_NAMES) if counts[i] > 0}
        return out

    def _log(self, it, beta, losses, tally, t_collect, t_learn) -> None:
        ended = tally.episodes()
        scalars = {"Merge/beta": beta, "Merge/dataset_size": self.dataset.size,
                   "Perf/collection_time": t_collect, "Perf/learning_time": t_learn}
        scalars |= {f"Loss/{k}": v for k, v in losses.items()}
        if ended:
            scalars["Train/mean_reward"], scalars["Train/mean_episode_length"] = ended
        for k, v in tally.log_means().items():
            if v is not None:
                scalars[k if "/" in k else f"Episode/{k}"] = v
        self.last_scalars = scalars
        if self.writer is not None:
            for k, v in scalars.items():
                self.writer.add_scalar(k, v, it)
        line = [f"it {it}", f"beta {beta:.2f}", f"D {self.dataset.size}", f"bc {losses.get('bc', float('nan')):.5f}"]
        if ended:
            line.append(f"len {scalars['Train/mean_episode_length']:.0f}")
        print(" | ".join(line), flush=True)

    def save(self, path: str) -> None:
        self.runner.current_learning_iteration = self.current_iteration
        self.runner.save(path)
