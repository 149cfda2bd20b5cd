"""The testing-column curriculum (a training aid of issue 11, session 15): x_int drawn from Table I's
training column widened toward its testing column; rule, draws, simulator, protocol."""
import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.curriculum import TestColumnCurriculum
from papl.envs.domain_rand import DomainRandomizer
from papl.envs.skate_env import SkateEnv


def test_share_rises_only_when_the_window_survived_long_enough():
    c = TestColumnCurriculum(start=0.0, end=1.0, step=0.25, advance_survival_s=1.0, window=4, dt=0.02)  # 50 steps
    assert not c.record([100, 100, 100]) and c.share == 0.0          # the window is not full
    assert c.record([10]) and c.share == 0.25                          # mean 77.5 >= 50
    assert not c.record([10, 10, 10, 10]) and c.share == 0.25         # mean 10 < 50
    for _ in range(10):
        c.record([60] * 4)
    assert c.share == 1.0 and not c.record([1000] * 4)                 # stops at end
    d = TestColumnCurriculum(0.0, 1.0, 0.25, 1.0, 4, 0.02)
    d.load_state_dict(c.state_dict())
    assert d.share == 1.0 and d.changes == c.changes == 4
    for bad in ((0.5, 0.2), (0.0, 1.5), (-0.1, 1.0)):
        with pytest.raises(ValueError, match="test_curriculum"):
            TestColumnCurriculum(*bad, 0.1, 1.0, 4, 0.02)


def test_draws_lie_in_the_training_range_widened_by_the_share():
    cfg = load_config("papl")
    d = DomainRandomizer(cfg.domain_rand.params, "train")
    rngs = [np.random.default_rng(i) for i in range(4000)]
    for share in (0.0, 0.5, 1.0):
        x = d.sample(rngs, share)
        lo = d.train_low + share * (d.test_low - d.train_low)
        hi = d.train_high + share * (d.test_high - d.train_high)
        assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)
        wide = hi > lo
        assert np.all(x.min(0)[wide] < lo[wide] + 0.01 * (hi - lo)[wide])     # the whole range is drawn
        assert np.all(x.max(0)[wide] > hi[wide] - 0.01 * (hi - lo)[wide])
    fresh = lambda: [np.random.default_rng(i) for i in range(3)]  # noqa: E731
    np.testing.assert_array_equal(d.sample(fresh()), d.sample(fresh(), 0.0))      # share 0: the training column
    with pytest.raises(ValueError, match="not 'train'"):
        DomainRandomizer(cfg.domain_rand.params, "test").sample(rngs[:2], 0.5)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        d.sample(rngs[:2], 1.5)


def _cfg(mode="train", **column):
    over = {"domain_rand": {"mode": mode, "test_curriculum": {"enabled": True, **column}},
            "env": {"seed": 2, "num_envs": 4}}
    return load_config("papl", over)


def test_resets_draw_from_the_share_in_force_and_the_log_shows_it():
    cfg = _cfg(start=0.0, end=1.0, step=0.5, advance_survival_s=0.02, window=1)
    env = SkateEnv(cfg, num_envs=3)
    d = env.domain
    assert np.all(env.x_int >= d.train_low - 1e-12) and np.all(env.x_int <= d.train_high + 1e-12)
    shares = []
    for _ in range(200):
        _, _, done, extras = env.step(torch.ones(3, 12) * 3.0)       # wild actions: episodes end
        shares.append(extras["log"]["Curriculum/test_share"])
        if env.test_column.share == 1.0 and done.any():
            break
    assert shares[0] == 0.0 and env.test_share == 1.0
    assert np.all(env.x_int >= d.test_low - 1e-12) and np.all(env.x_int <= d.test_high + 1e-12)
    env.close()
    with pytest.raises(ValueError, match="need domain_rand.mode train"):
        SkateEnv(_cfg(mode="test"), num_envs=1)
    with pytest.raises(ValueError, match="need domain_rand.mode train"):
        SkateEnv(load_config("papl", {"domain_rand": {"mode": "test", "test_share": 0.3}}), num_envs=1)


def test_the_protocol_turns_it_off():
    from papl.eval.tracking import Protocol, protocol_config
    cfg = _cfg()
    for domain in ("test", "train"):
        _, pc = protocol_config({**cfg.to_dict(), "task": "papl"}, None, Protocol(domain=domain))
        assert not pc.domain_rand.test_curriculum.enabled and pc.domain_rand.test_share == 0.0
        assert pc.domain_rand.mode == domain


# the workers and checkpoints: tests/test_survival_schedules.py (both schedules at once)


def test_draw_ranges_replace_a_parameters_training_draw_and_keep_its_normalisation():
    """domain_rand.draw_ranges (a training aid, session 22): the named parameter comes from its own range in mode
    train whatever the share, the others as before; x_int's normalisation stays Table I's; a mode test draw and
    every other parameter are untouched; an unknown name or a bad range is an error that names it."""
    cfg = load_config("papl", {"domain_rand": {"draw_ranges": {"restitution": [0.08, 0.15]}}})
    plain = DomainRandomizer(load_config("papl").domain_rand.params, "train")
    d = DomainRandomizer(cfg.domain_rand.params, "train", cfg.domain_rand.draw_ranges)
    fresh = lambda n: [np.random.default_rng(i) for i in range(n)]  # noqa: E731
    j = d.slices["restitution"]
    for share in (0.0, 0.8):
        x, y = d.sample(fresh(2000), share), plain.sample(fresh(2000), share)
        assert x[:, j].min() >= 0.08 and x[:, j].max() <= 0.15 and x[:, j].min() < 0.082 and x[:, j].max() > 0.148
        others = np.ones(x.shape[1], bool)
        others[j] = False
        np.testing.assert_array_equal(x[:, others], y[:, others])         # one uniform per column: the rest unchanged
    np.testing.assert_array_equal(d.normalise(x), plain.normalise(x))     # Table I's training column maps to [-1, 1]
    t = DomainRandomizer(cfg.domain_rand.params, "test", cfg.domain_rand.draw_ranges)
    tp = DomainRandomizer(cfg.domain_rand.params, "test")
    np.testing.assert_array_equal(t.sample(fresh(50)), tp.sample(fresh(50)))   # the protocol's draws are Table I's
    env = SkateEnv(cfg, num_envs=3)
    assert np.all((env.x_int[:, j] >= 0.08) & (env.x_int[:, j] <= 0.15))
    with pytest.raises(ValueError, match="unknown parameter 'bounce'"):
        DomainRandomizer(cfg.domain_rand.params, "train", {"bounce": [0.0, 0.1]})
    with pytest.raises(ValueError, match="draw_ranges.restitution"):
        DomainRandomizer(cfg.domain_rand.params, "train", {"restitution": [0.2, 0.1]})


def test_draw_ranges_share_draws_the_corner_in_that_share_of_the_rows():
    """domain_rand.draw_ranges_share (session 30): with chance s a row's draw_ranges parameters come from their own
    ranges, else from the (widened) column; 1 is every row with the same numbers as before; the protocol sets it
    back to 1 whatever training used, so that an override's draw_ranges hold in every trial; outside [0, 1] it is
    an error that names the key."""
    from papl.eval.tracking import Protocol, protocol_config
    params = load_config("papl").domain_rand.params
    corner = {"bushing_kp": [25.0, 26.0]}
    fresh = lambda n: [np.random.default_rng(i) for i in range(n)]  # noqa: E731
    every = DomainRandomizer(params, "train", corner)
    np.testing.assert_array_equal(DomainRandomizer(params, "train", corner, 1.0).sample(fresh(50), 0.8),
                                  every.sample(fresh(50), 0.8))
    j = every.slices["bushing_kp"]
    for share in (0.0, 0.3, 0.7):
        x = DomainRandomizer(params, "train", corner, share).sample(fresh(2000), 0.5)
        k = x[:, j][:, 0]
        in_corner, in_column = k <= 26.0, k >= 27.5                       # the column at share 0.5: [27.5, 37.5]
        assert np.all(in_corner | in_column)
        assert abs(in_corner.mean() - share) < 0.04, (share, in_corner.mean())
        others = np.ones(x.shape[1], bool)
        others[j] = False
        lo = every.train_low + 0.5 * (every.test_low - every.train_low)     # the other parameters: the widened column
        hi = every.train_high + 0.5 * (every.test_high - every.train_high)
        assert np.all((x[:, others] >= lo[others] - 1e-12) & (x[:, others] <= hi[others] + 1e-12))
    with pytest.raises(ValueError, match="draw_ranges_share must be in \\[0, 1\\]"):
        DomainRandomizer(params, "train", corner, 1.5)
    with pytest.raises(ValueError, match="draw_ranges_share 0.3 has no domain_rand.draw_ranges"):
        DomainRandomizer(params, "train", {}, 0.3)
    env = SkateEnv(load_config("papl", {"domain_rand": {"draw_ranges": corner, "draw_ranges_share": 0.0}}), num_envs=4)
    assert np.all(env.domain.get(env.x_int, "bushing_kp") >= 30.0)    # share 0: the training column, 30-35
    saved = {"task": "papl", "domain_rand": {"draw_ranges_share": 0.3}}
    _, cfg = protocol_config(saved, None, Protocol(domain="train", overrides=("domain_rand.draw_ranges.bushing_kp=[25.0, 26.0]",)))
    assert cfg.domain_rand.draw_ranges_share == 1.0 and cfg.domain_rand.draw_ranges.to_dict() == corner


def test_draw_ranges_take_one_range_per_column_of_a_vector_parameter():
    """domain_rand.draw_ranges.com_shift as three [low, high] pairs (session 24): the lateral column alone drawn
    from [0.03, 0.1] (the CoM shifted left), x and z from their own pairs; the wrong number of pairs, a reversed
    pair, or per-column pairs for a one-column parameter are errors that name the parameter."""
    params = load_config("papl").domain_rand.params
    d = DomainRandomizer(params, "train", {"com_shift": [[-0.05, 0.05], [0.03, 0.1], [0.0, 0.0]]})
    x = d.get(d.sample([np.random.default_rng(i) for i in range(500)], 0.8), "com_shift")
    assert x[:, 1].min() >= 0.03 and x[:, 1].max() <= 0.1 and x[:, 1].max() > 0.09
    assert x[:, 0].min() >= -0.05 and x[:, 0].max() <= 0.05 and x[:, 0].min() < -0.04
    assert np.all(x[:, 2] == 0.0)
    for bad in ([[-0.05, 0.05], [0.03, 0.1]], [[-0.05, 0.05], [0.1, 0.03], [0.0, 0.0]], [0.1]):
        with pytest.raises(ValueError, match="draw_ranges.com_shift must be .*3 such pairs"):
            DomainRandomizer(params, "train", {"com_shift": bad})
    with pytest.raises(ValueError, match="draw_ranges.friction must be \\[low, high\\]"):
        DomainRandomizer(params, "train", {"friction": [[0.8, 1.0]]})
