"""The bushing-stiffness curriculum (a training aid of issue 11): rule and simulator."""
import numpy as np
import pytest
import torch

from papl.config import load_config
from papl.envs.curriculum import StiffnessCurriculum
from papl.envs.skate_env import SkateEnv


def test_scale_falls_only_when_the_window_survived_long_enough():
    c = StiffnessCurriculum(start=3.0, end=1.0, step=0.5, advance_survival_s=1.0, window=4, dt=0.02)  # 50 steps
    assert not c.record([100, 100, 100]) and c.scale == 3.0          # the window is not full
    assert c.record([10]) and c.scale == 2.5                           # mean 77.5 >= 50
    c = StiffnessCurriculum(3.0, 1.0, 0.5, 1.0, 4, 0.02)
    assert not c.record([10, 10, 10, 10]) and c.scale == 3.0          # mean 10 < 50
    assert c.record([60, 60, 60, 60]) and c.scale == 2.5               # the last 4: mean 60
    assert not c.record([60, 60, 60]) and c.scale == 2.5               # the window was emptied
    for _ in range(10):
        c.record([60] * 4)
    assert c.scale == 1.0 and not c.record([1000] * 4)                 # stops at end
    d = StiffnessCurriculum(3.0, 1.0, 0.5, 1.0, 4, 0.02)
    d.load_state_dict(c.state_dict())
    assert d.scale == 1.0 and d.changes == c.changes == 4
    with pytest.raises(ValueError):
        StiffnessCurriculum(1.0, 2.0, 0.5, 1.0, 4, 0.02)


def _cfg(**stiff):
    over = {"domain_rand": {"bushing_curriculum": {"enabled": True, **stiff}}, "env": {"seed": 2, "num_envs": 4}}
    return load_config("papl", over)


def test_simulated_bushing_is_the_draw_times_the_scale_and_resets_see_the_new_scale():
    cfg = _cfg(start=3.0, end=1.0, step=1.0, advance_survival_s=0.02, window=1)
    env = SkateEnv(cfg, num_envs=3)
    drawn = env.domain.get(env.x_int, "bushing_kp")
    np.testing.assert_allclose(env.world.board_params.bushing_kp, 3.0 * drawn)
    assert np.all((drawn >= 30.0) & (drawn <= 35.0))                  # x_int keeps Table I's draw
    scales = []
    for _ in range(150):
        _, _, done, extras = env.step(torch.ones(3, 12) * 3.0)       # wild actions: episodes end
        scales.append(extras["log"]["Curriculum/bushing_scale"])
        if env.stiffness.scale == 1.0:
            break
    assert scales[0] == 3.0 and env.stiffness.scale < 3.0
    # every environment's bushing is its own draw times the scale in force when it was last reset
    ratio = env.world.board_params.bushing_kp / env.domain.get(env.x_int, "bushing_kp")
    assert set(np.round(ratio, 6)) <= set(np.round(scales, 6)) | {3.0}
    env.close()


# the workers and checkpoints: tests/test_survival_schedules.py (both schedules at once)
