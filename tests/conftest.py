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


def script_module(name: str):
    """scripts/<name>.py imported as a module (its helpers tested without its CLI)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "scripts", f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_script(script: str, *args):
    """Run ``scripts/<script>``'s ``main(argv)`` in this process and return what ``subprocess.run(...,
    capture_output=True, text=True)`` would: a CompletedProcess with the exit code, stdout and stderr.

    A new interpreter spends ~5 s importing torch, pybullet and papl before it does anything (more in a
    slow spell of the machine); the suite runs scripts dozens of times.  The CLI's contract is kept:
    ``sys.exit(message)`` (the one-line errors) is exit code 1 with the message on stderr, argparse's
    errors their code 2, a code main returns is the exit code, and any other exception propagates, failing the
    test with its traceback (where a subprocess would print "Traceback").  torch's thread count is restored afterwards (some scripts set
    one thread).  train.py and the benchmarks stay subprocesses: they own threads, workers and writers."""
    import contextlib
    import importlib
    import io
    import subprocess
    scripts = os.path.join(ROOT, "scripts")
    if scripts not in sys.path:
        sys.path.insert(0, scripts)
    module = importlib.import_module(script[:-3] if script.endswith(".py") else script)
    import torch
    out, err, code = io.StringIO(), io.StringIO(), 0
    cwd, threads = os.getcwd(), torch.get_num_threads()
    try:
        os.chdir(ROOT)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = module.main([str(a) for a in args])
                code = rc if isinstance(rc, int) else 0        # main may return the exit code (sys.exit(main()))
            except SystemExit as e:
                if isinstance(e.code, str):
                    print(e.code, file=sys.stderr)
                    code = 1
                else:
                    code = int(e.code or 0)
    finally:
        os.chdir(cwd)
        torch.set_num_threads(threads)                 # some scripts set one thread for themselves
    return subprocess.CompletedProcess([script, *args], code, out.getvalue(), err.getvalue())
