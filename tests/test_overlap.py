"""Rollout collection overlapped with the PPO update (PaplRunner, runner.overlap_collection)."""
import copy
import os
import signal

import pytest
import torch

from papl.config import load_config
from papl.envs.workers import WorkerError, make_env
from papl.runners.collector import CollectorError, model_copy
from papl.runners.papl_runner import PaplRunner
from papl.tasks import train_cfg


def setup(k, overlap=True, n=4, steps=6):
    cfg = load_config("papl", {"env": {"num_envs": n, "seed": 3, "worker_timeout_s": 10.0}})
    tc = train_cfg(cfg)
    tc.update(num_steps_per_env=steps, overlap_collection=overlap)
    for m in ("actor", "critic"):
        tc[m]["hidden_dims"] = [32, 32]
    torch.manual_seed(11)
    env = make_env(cfg, k)
    return env, PaplRunner(env, tc, log_dir=None, device="cpu")


def record_updates(runner):
    """Wrap PPO.update: before each, keep the actor as it is and the rollout it is given."""
    seen, real = [], runner.alg.update

    def update():
        st = runner.alg.storage
        seen.append({"actor": copy.deepcopy(runner.alg.get_policy().state_dict()),
                     "obs": st.observations.flatten(0, 1).clone(), "actions": st.actions.flatten(0, 1).clone(),
                     "log_prob": st.actions_log_prob.flatten(0, 1).clone()})
        return real()
    runner.alg.update = update
    return seen


def log_prob_under(runner, state, rec):
    actor = model_copy(runner.alg.get_policy())
    actor.load_state_dict(state)
    with torch.no_grad():
        actor(rec["obs"], stochastic_output=True)
        return actor.get_output_log_prob(rec["actions"]).view(-1, 1)


@pytest.mark.parametrize("overlap", [False, True])
def test_rollout_is_acted_by_the_policy_of_the_expected_iteration(overlap):
    env, runner = setup(1, overlap)
    seen = record_updates(runner)
    try:
        runner.learn(4)
    finally:
        env.close()
    assert runner.overlap_enabled() is overlap and len(seen) == 4
    for it in range(1, 4):
        now = log_prob_under(runner, seen[it]["actor"], seen[it])
        before = log_prob_under(runner, seen[it - 1]["actor"], seen[it])
        acted, other = (before, now) if overlap else (now, before)
        # the stored log-probabilities are those of the policy that acted: one update old when
        # overlapped (lag 1), the current one otherwise (lag 0)
        torch.testing.assert_close(seen[it]["log_prob"], acted, rtol=1e-4, atol=1e-4)
        assert (seen[it]["log_prob"] - other).abs().max() > 1e-4
    lag = [t["wait"] <= t["iteration"] for t in runner.iteration_timings]
    assert all(lag) and len(lag) == 4


def test_overlapped_training_is_reproducible():
    finals = []
    for _ in range(2):
        env, runner = setup(1, True)
        try:
            runner.learn(3)
        finally:
            env.close()
        finals.append(runner.alg.get_policy().state_dict())
    for k in finals[0]:
        assert torch.equal(finals[0][k], finals[1][k]), k


def test_in_process_environments_collect_sequentially():
    env, runner = setup(0, True)
    try:
        assert not runner.overlap_enabled()
        runner.learn(2)
    finally:
        env.close()


def test_a_worker_killed_during_an_overlapped_update_is_a_named_error():
    env, runner = setup(1, True)
    real = runner.alg.update
    calls = []

    def update():
        calls.append(1)
        if len(calls) == 2:                           # the collector thread is stepping the worker now
            os.kill(env.procs[0].pid, signal.SIGKILL)
        return real()
    runner.alg.update = update
    try:
        with pytest.raises(WorkerError, match=r"simulator worker 0 .*(died|closed)"):
            runner.learn(5)
    finally:
        env.close()
    assert len(calls) == 2


def test_non_gaussian_policy_is_a_clear_error_when_overlapped():
    env, runner = setup(1, True)
    runner.alg.get_policy().distribution = torch.nn.Identity()
    try:
        with pytest.raises(CollectorError, match="Gaussian action distribution"):
            runner.learn(1)
    finally:
        env.close()


def test_learner_threads_rule():
    from papl.envs.workers import learner_threads
    cores = os.cpu_count() or 1
    assert learner_threads(0, 1) == cores                      # in-process: every core
    assert learner_threads(1, 1, overlapped=False) == cores    # workers sleep while it learns
    assert learner_threads(cores - 1, 1) == 1                  # overlapped: the cores left, at least one
    assert learner_threads(cores + 3, 1) == 1
    assert learner_threads(1, 2 * cores) == 1


def test_critic_warmup_keeps_the_actor_and_trains_the_critic():
    """runner.critic_warmup_iterations (session 43): in the run's first N iterations the actor (its std
    too) is what it was and the critic moves; after them the actor moves as well."""
    env, runner = setup(0, overlap=False)
    runner.cfg["critic_warmup_iterations"] = 2
    seen = record_updates(runner)
    critics, update = [], runner.alg.update

    def update_and_keep_the_critic():
        critics.append(copy.deepcopy(runner.alg._raw_critic.state_dict()))
        return update()
    runner.alg.update = update_and_keep_the_critic
    actor0 = copy.deepcopy(runner.alg._raw_actor.state_dict())
    critic0 = copy.deepcopy(runner.alg._raw_critic.state_dict())
    try:
        runner.learn(3)
    finally:
        env.close()
    assert len(seen) == 3
    assert any(not torch.equal(v, critic0[k]) for k, v in critics[2].items())   # learnt in the warm-up
    for k, v in actor0.items():                 # the actor the 2nd and 3rd updates were given: unchanged
        assert torch.equal(seen[1]["actor"][k], v) and torch.equal(seen[2]["actor"][k], v), k
    moved = [k for k, v in runner.alg._raw_actor.state_dict().items() if not torch.equal(v, actor0[k])]
    assert moved                                # the third update (after the warm-up) moved it


def test_a_negative_critic_warmup_is_a_named_error():
    env, runner = setup(0, overlap=False)
    runner.cfg["critic_warmup_iterations"] = -1
    try:
        with pytest.raises(ValueError, match="critic_warmup_iterations must be >= 0"):
            runner.learn(1)
    finally:
        env.close()
