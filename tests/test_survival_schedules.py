"""What every survival schedule (papl/envs/curriculum.py: SURVIVAL_SCHEDULES; the bushing-stiffness and the
testing-column curricula of issue 11) shares: the workers follow the main process's value as the in-process
environment does, and checkpoints carry it.  Both schedules run at once, so their interplay is checked too."""
import numpy as np
import torch

from papl.config import load_config
from papl.envs.curriculum import SURVIVAL_SCHEDULES
from papl.envs.skate_env import SkateEnv
from papl.envs.workers import make_env

LOG = {"stiffness": "Curriculum/bushing_scale", "test_column": "Curriculum/test_share"}


def _over(**schedule):
    return {"domain_rand": {"bushing_curriculum": {"enabled": True, "start": 3.0, "end": 1.0, **schedule},
                            "test_curriculum": {"enabled": True, "start": 0.0, "end": 1.0, **schedule}},
            "env": {"seed": 2, "num_envs": 4}}


def test_every_schedule_has_its_log_tag():
    assert {kind.env_attr for kind in SURVIVAL_SCHEDULES} == set(LOG)


def test_workers_follow_the_main_process_values_as_in_process():
    over = _over(step=0.5, advance_survival_s=0.1, window=2)
    runs = []
    for k in (0, 1):
        env = make_env(load_config("papl", over), k)
        assert env.num_envs == 4 and getattr(env, "runs_in_workers", False) == (k == 1)
        gen = torch.Generator().manual_seed(0)
        seq, rews = [], []
        for _ in range(60):
            _, rew, _, extras = env.step(torch.randn(env.num_envs, 12, generator=gen) * 2.0)
            seq.append(tuple(extras["log"][tag] for tag in LOG.values())); rews.append(rew[:4].numpy().copy())
        runs.append((seq, np.array(rews)))
        env.close()
    assert runs[0][0] == runs[1][0]
    assert min(s for s, _ in runs[0][0]) < 3.0 and max(t for _, t in runs[0][0]) > 0.0   # both moved
    np.testing.assert_array_equal(runs[0][1], runs[1][1])            # the same simulation, step for step


def test_checkpoints_carry_every_schedule(tmp_path):
    from papl.runners.papl_runner import PaplRunner
    from papl.tasks import train_cfg
    over = {**_over(), "env": {"num_envs": 2},
            "runner": {"actor": {"hidden_dims": [32]}, "critic": {"hidden_dims": [32]}}}
    cfg = load_config("papl", over)
    env = SkateEnv(cfg)
    r = PaplRunner(env, train_cfg(cfg), log_dir=None)
    env.stiffness.scale, env.test_column.value = 1.75, 0.3
    r.logger.save_model = lambda *a, **k: None
    r.save(str(tmp_path / "model_0.pt"))
    env.close()
    env = SkateEnv(load_config("papl", over))
    r = PaplRunner(env, train_cfg(cfg), log_dir=None)
    assert env.bushing_scale == 3.0 and env.test_share == 0.0
    r.load(str(tmp_path / "model_0.pt"))
    assert env.stiffness.scale == 1.75 and env.bushing_scale == 1.75
    assert env.test_column.share == 0.3 and env.test_share == 0.3
    env.close()
