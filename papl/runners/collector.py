"""``RolloutCollector``: one PPO rollout gathered by a frozen copy of the actor and critic.

The collector is a shallow copy of the learner's rsl-rl ``PPO`` object with its own actor,
critic (deep copies, synchronised from the learner before each rollout), rollout storage and
transition, so rsl-rl's own ``act`` / ``process_env_step`` / ``compute_returns`` record the
rollout without touching the learner's models or storage.  That lets ``PaplRunner`` run it in a
background thread while the learner's ``update`` runs on the previous rollout: the simulator
workers step while the learner computes gradients (``runner.overlap_collection``).

* The copy's actions are drawn from its own ``torch.Generator``: the learner's mini-batch
  shuffles draw from torch's global generator in the other thread, and sharing one generator
  between two threads would make a seeded run depend on thread timing.
* Returns and advantages are computed with the same critic that valued the rollout (the
  behaviour critic), in the collector thread.
"""
from __future__ import annotations

import copy
import threading
import time

import torch

from rsl_rl.modules.distribution import GaussianDistribution
from rsl_rl.utils import check_nan


class CollectorError(RuntimeError):
    """The configuration cannot be collected by a ``RolloutCollector``."""


def model_copy(model: torch.nn.Module) -> torch.nn.Module:
    """A deep copy of an rsl-rl model.  Its distribution module keeps the torch distribution of the
    last forward pass, whose tensors may belong to an autograd graph (which deepcopy refuses); the
    copy starts without it."""
    dist = getattr(model, "distribution", None)
    last = getattr(dist, "_distribution", None)
    if dist is not None:
        dist._distribution = None
    try:
        return copy.deepcopy(model)
    finally:
        if dist is not None:
            dist._distribution = last


class RolloutCollector:
    """``threaded``: the rollout will run beside the learner's update (``start`` / ``wait``).  That
    needs a Gaussian action distribution (sampled from the collector's own generator) and no RND
    (whose network the update trains).  Collected in the learner's thread (``collect``), other
    distributions (sampled from torch's global generator, as rsl-rl does) and RND work too."""

    def __init__(self, alg, env, num_steps: int, logger, check_for_nan: bool = True, threaded: bool = False):
        dist = getattr(alg.get_policy(), "distribution", None)
        if threaded and alg.rnd is not None:
            raise CollectorError("runner.overlap_collection does not support RND (its intrinsic reward network "
                                 "would be trained and queried from two threads); set runner.overlap_collection=false")
        if threaded and not isinstance(dist, GaussianDistribution):
            raise CollectorError(f"runner.overlap_collection needs a Gaussian action distribution, got "
                                 f"{type(dist).__name__}; set runner.overlap_collection=false")
        self.env, self.num_steps, self.logger, self.check_for_nan = env, int(num_steps), logger, check_for_nan
        self.shadow = copy.copy(alg)                      # shares hyper-parameters; nothing below is shared
        self.shadow.actor = self.shadow._raw_actor = model_copy(alg._raw_actor)
        self.shadow.critic = self.shadow._raw_critic = model_copy(alg._raw_critic)
        for p in (*self.shadow.actor.parameters(), *self.shadow.critic.parameters()):
            p.requires_grad_(False)
        self.shadow.storage = copy.deepcopy(alg.storage)
        self.shadow.transition = type(alg.transition)()
        self.generator = torch.Generator(device=alg.device)
        if isinstance(dist, GaussianDistribution):
            self.shadow.actor.distribution.sample = self._sample     # instance attribute: this copy only
        self._thread: threading.Thread | None = None
        self._result = None
        self._stop = threading.Event()
        self.last_duration = 0.0

    # -------------------------------------------------------------- the copy
    def _sample(self) -> torch.Tensor:
        d = self.shadow.actor.distribution._distribution         # torch Normal(loc, scale) of this step
        noise = torch.randn(d.loc.shape, generator=self.generator, device=d.loc.device, dtype=d.loc.dtype)
        return d.loc + d.scale * noise

    def sync(self, alg) -> None:
        """Copy the learner's current parameters (and normalisers) into the collector's models."""
        self.shadow.actor.load_state_dict(alg._raw_actor.state_dict())
        self.shadow.critic.load_state_dict(alg._raw_critic.state_dict())
        self.shadow.actor.train(alg._raw_actor.training)
        self.shadow.critic.train(alg._raw_critic.training)

    # -------------------------------------------------------------- one rollout
    def collect(self, obs):
        """Step the environments ``num_steps`` times; returns the last observations.  The filled
        storage (with returns and advantages) is ``self.storage``."""
        start = time.monotonic()
        sh = self.shadow
        with torch.inference_mode():
            for _ in range(self.num_steps):
                if self._stop.is_set():
                    raise InterruptedError("rollout stopped")
                actions = sh.act(obs)
                obs, rewards, dones, extras = self.env.step(actions.to(self.env.device))
                if self.check_for_nan:
                    check_nan(obs, rewards, dones)
                obs, rewards, dones = obs.to(sh.device), rewards.to(sh.device), dones.to(sh.device)
                sh.process_env_step(obs, rewards, dones, extras)
                self.logger.process_env_step(rewards, dones, extras, sh.intrinsic_rewards if sh.rnd else None)
            sh.compute_returns(obs)
        self.last_duration = time.monotonic() - start
        return obs

    @property
    def storage(self):
        return self.shadow.storage

    def swap_storage(self, alg) -> None:
        """Give the filled storage to the learner; take its (cleared) one for the next rollout."""
        alg.storage, self.shadow.storage = self.shadow.storage, alg.storage
        self.shadow.storage.clear()

    # -------------------------------------------------------------- in a thread
    def start(self, obs) -> None:
        if self._thread is not None:
            raise RuntimeError("a rollout is already being collected")
        self._result = None

        def run():
            try:
                self._result = ("ok", self.collect(obs))
            except BaseException as e:            # re-raised in the learner's thread by wait()
                self._result = ("error", e)

        self._thread = threading.Thread(target=run, name="papl-rollout", daemon=True)
        self._thread.start()

    def wait(self):
        """Block until the rollout started by ``start`` is complete; returns its last observations
        (or raises what the collection raised, e.g. a ``WorkerError``)."""
        if self._thread is None:
            raise RuntimeError("no rollout is being collected")
        self._thread.join()
        self._thread = None
        status, value = self._result
        if status == "error":
            raise value
        return value

    def stop(self, timeout: float = 30.0) -> None:
        """Ask a running rollout to stop after its current step, and wait for it (used when the
        learner fails, so that no thread keeps stepping the environments)."""
        if self._thread is not None:
            self._stop.set()
            self._thread.join(timeout)
            self._thread = None
            self._stop.clear()
