import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: longer physics or learning checks (CI runs them in a reduced size)")


@pytest.fixture
def base_cfg():
    from papl.config import load_config
    return load_config("base")


SMALL_NETS = {"runner": {"actor": {"hidden_dims": [32, 32]}, "critic": {"hidden_dims": [32, 32]}}}


def untrained_policy(task, d, nets=None):
    """An untrained policy of ``task`` saved like a run folder in ``d``: model_0.pt and config.yaml (with its task)."""
    import yaml
    from papl.envs.registry import env_class
    from papl.runners.papl_runner import quiet_runner
    from papl.tasks import get_task_config, train_cfg
    d.mkdir(parents=True, exist_ok=True)
    cfg = get_task_config(task, {**(nets or SMALL_NETS), "env": {"num_envs": 1}})
    env = env_class(cfg)(cfg)
    quiet_runner(env, train_cfg(cfg)).save(str(d / "model_0.pt"))
    env.close()
    with open(d / "config.yaml", "w") as fh:
        yaml.safe_dump({"task": task, **cfg.to_dict()}, fh)
    return d


@pytest.fixture(scope="session")
def experts(tmp_path_factory):
    """Two untrained papl policies of different weights, as experts for the merge and kickstart tests:
    (their folder, a, b)."""
    import torch
    root = tmp_path_factory.mktemp("experts")
    torch.manual_seed(0)
    a = untrained_policy("papl", root / "a")
    torch.manual_seed(1)
    b = untrained_policy("papl", root / "b")
    return root, a, b
