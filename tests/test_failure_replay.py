"""The failure replay (a training aid of issue 11, session 18): a share of resets redraws x_int from the
draws of recent episodes that fell; the rule, the environment's use of it, and the protocol turning it off."""
import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.domain_rand import X_INT_DIM, FailureReplay
from papl.envs.skate_env import SkateEnv


def test_keeps_the_newest_falls_and_replays_them_at_the_probability():
    r = FailureReplay(probability=0.25, buffer=3)
    fresh = np.zeros((4000, X_INT_DIM))
    rngs = [np.random.default_rng(i) for i in range(4000)]
    assert r.draw(fresh, rngs) is fresh                            # nothing kept: fresh draws
    r.record(np.full((2, X_INT_DIM), 1.0))
    r.record(np.stack([np.full(X_INT_DIM, v) for v in (2.0, 3.0)]))
    assert len(r.kept) == 3 and set(r.kept[:, 0]) == {1.0, 2.0, 3.0}     # the oldest left first
    out = r.draw(fresh, rngs)
    taken = out[:, 0] != 0.0
    assert abs(taken.mean() - 0.25) < 0.03 and r.replayed == taken.sum()
    assert np.all(out[taken] == out[taken][:, :1])                 # whole rows, from the kept ones
    assert {1.0, 2.0, 3.0} == set(out[taken, 0])                   # each kept draw chosen
    assert np.all(fresh == 0.0)                                    # the fresh draws are not written over
    again = r.draw(fresh, [np.random.default_rng(i) for i in range(4000)])
    np.testing.assert_array_equal(out, again)                      # the environments' own generators decide
    for bad in ((1.5, 4), (-0.1, 4), (0.5, 0)):
        with pytest.raises(ValueError, match="failure_replay"):
            FailureReplay(*bad)


def _cfg(mode="train", probability=1.0):
    over = {"domain_rand": {"mode": mode, "failure_replay": {"enabled": True, "probability": probability,
                                                             "buffer": 64}},
            "env": {"seed": 3, "num_envs": 3}}
    return load_config("papl", over)


def in_rows(x, rows):
    return bool(len(rows)) and bool(np.any(np.all(np.isclose(x, rows, rtol=0, atol=1e-12), axis=1)))


def test_the_environment_replays_the_draws_of_episodes_that_fell():
    env = SkateEnv(_cfg(), num_envs=3)
    fallen, replays = [], 0
    for _ in range(400):
        before, had = env.x_int.copy(), len(env.failure_replay.kept) > 0
        _, _, done, extras = env.step(torch.ones(3, 12) * 3.0)     # wild actions: episodes fall
        d = done.numpy().astype(bool)
        fell = d & env.terminated & ~env.term_causes["blowup"]
        fallen += list(before[fell])
        assert extras["log"]["DomainRand/failure_replay_kept"] == len(env.failure_replay.kept)
        if had:                      # probability 1: every reset once a fall is kept takes a kept draw
            for x in env.x_int[d]:
                assert in_rows(x, np.asarray(fallen))
                replays += 1
        if replays >= 3:
            break
    assert replays >= 3, "too few resets after a fall"
    assert all(in_rows(k, np.asarray(fallen)) for k in env.failure_replay.kept)   # only fallen draws are kept
    assert env.failure_replay.replayed >= replays       # (a reset in the step of the first fall replays it too)
    replayed = extras["log"]["DomainRand/failure_replayed_total"]
    assert 1 <= replayed <= env.failure_replay.replayed             # logged before the resets
    env.close()
    with pytest.raises(ValueError, match="needs domain_rand.mode train"):
        SkateEnv(_cfg(mode="test"), num_envs=1)


def test_workers_report_the_replay_summed_over_them():
    from papl.envs.workers import make_env
    env = make_env(_cfg(), 2)                                     # 3 environments in 2 worker processes
    try:
        kept = []
        for _ in range(200):
            _, _, done, extras = env.step(torch.ones(3, 12) * 3.0)
            kept.append(extras["log"].get("DomainRand/failure_replay_kept", 0.0))
            if kept[-1] >= 2:
                break
        assert "DomainRand/failure_replayed_total" in extras["log"] and max(kept) >= 2   # reported through the workers
    finally:
        env.close()


def test_the_protocol_turns_it_off():
    from papl.eval.tracking import Protocol, protocol_config
    _, pc = protocol_config({**_cfg().to_dict(), "task": "papl"}, None, Protocol())
    assert not pc.domain_rand.failure_replay.enabled
