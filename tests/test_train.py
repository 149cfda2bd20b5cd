"""CI smoke-train: train.py for a few iterations on a few environments; checkpoints, resume, errors."""
import glob
import json
import os
import subprocess
import sys

import pytest
import torch

from conftest import run_script

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = ["--num_envs", "2", "--set", "runner.num_steps_per_env=6", "--set", "runner.save_interval=1",
         "--set", "runner.critic.hidden_dims=[64,32]", "--set", "runner.actor.hidden_dims=[64,32]"]


def train(tmp_path, *args, check=True):
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "train.py"), "--log_root", str(tmp_path), *args]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    if check and r.returncode != 0:
        raise AssertionError(r.stdout[-2000:] + r.stderr[-3000:])
    return r


def scalars(run_dir):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    acc = EventAccumulator(run_dir, size_guidance={"scalars": 0})
    acc.Reload()
    return {t: [e.value for e in acc.Scalars(t)] for t in acc.Tags()["scalars"]}


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    root = tmp_path_factory.mktemp("logs")
    train(root, "--task", "papl", "--max_iterations", "3", "--seed", "2", *SMALL)
    run = glob.glob(os.path.join(root, "papl", "*"))[0]
    return root, run


def test_smoke_train_writes_finite_losses_checkpoints_and_scalars(trained):
    root, run = trained
    s = scalars(run)
    for tag in ("Loss/value", "Loss/surrogate", "Perf/total_fps", "Perf/collection_time", "Curriculum/coverage",
                "Episode_Termination/overturn", "Episode_Falls/dismount"):
        assert tag in s, f"{tag} missing from tensorboard; have {sorted(s)[:20]}"
    for tag in [t for t in s if t.startswith("Loss/")]:
        assert all(map(lambda v: v == v and abs(v) < 1e12, s[tag])), tag
    assert sorted(os.path.basename(p) for p in glob.glob(os.path.join(run, "model_*.pt"))) == \
        ["model_0.pt", "model_1.pt", "model_2.pt"]
    assert not glob.glob(os.path.join(run, "*.tmp"))
    ck = torch.load(os.path.join(run, "model_2.pt"), weights_only=False)
    assert {"actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter"} <= set(ck)
    assert ck["infos"]["curriculum"]["active"].shape == (15, 10)
    assert open(os.path.join(run, "git.txt")).read().startswith("commit ")
    assert "rewards:" in open(os.path.join(run, "config.yaml")).read()


def test_resume_continues_from_last_checkpoint(trained):
    root, run = trained
    r = train(root, "--task", "papl", "--max_iterations", "1", "--resume", *SMALL)
    assert f"resumed from {os.path.join(run, 'model_2.pt')} at iteration 3" in r.stdout
    runs = sorted(glob.glob(os.path.join(root, "papl", "*")))
    assert len(runs) == 2 and os.path.exists(os.path.join(runs[-1], "model_3.pt"))


def test_checkpoint_of_another_network_is_a_clear_error(trained):
    root, run = trained
    r = train(root, "--task", "papl", "--max_iterations", "1", "--resume", "--num_envs", "2",
              "--set", "runner.num_steps_per_env=6", check=False)        # default (larger) networks
    assert r.returncode != 0
    assert "does not match the network" in r.stderr and "shape mismatch" in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_flags_and_keys_are_clear_errors(tmp_path):
    r = train(tmp_path, "--task", "papl_typo", check=False)
    assert r.returncode != 0 and "valid tasks" in r.stderr and "Traceback" not in r.stderr
    r = train(tmp_path, "--set", "runner.num_step=3", check=False)
    assert r.returncode != 0 and "unknown config key 'runner.num_step'" in r.stderr and "Traceback" not in r.stderr
    r = train(tmp_path, "--resume", "--load_run", "nope", check=False)
    assert r.returncode != 0 and "run 'nope' not found" in r.stderr


def test_atomic_save_keeps_the_last_good_checkpoint(tmp_path, monkeypatch):
    from papl.runners import papl_runner
    from papl.runners.papl_runner import PaplRunner

    class Dummy(PaplRunner):
        def __init__(self):
            pass
    r = Dummy()
    r.alg = type("A", (), {"save": lambda self: {"w": torch.ones(3)}})()
    r.current_learning_iteration = 5
    r.env = object()
    r.logger = type("L", (), {"save_model": lambda self, p, i: None})()
    path = str(tmp_path / "model_5.pt")
    r.save(path)
    good = torch.load(path, weights_only=False)
    real_save = torch.save

    def crash(obj, f, *a, **k):                                   # killed mid-write
        with open(f, "wb") as fh:
            fh.write(b"partial")
        raise KeyboardInterrupt
    monkeypatch.setattr(papl_runner.torch, "save", crash)
    with pytest.raises(KeyboardInterrupt):
        r.save(path)
    monkeypatch.setattr(papl_runner.torch, "save", real_save)
    assert torch.equal(torch.load(path, weights_only=False)["w"], good["w"])


def test_play_exports_a_torchscript_policy_that_rides(trained):
    root, run = trained
    r = run_script("play.py", "--task", "papl", "--log_root",
                   str(root), "--load_run", os.path.basename(run), "--steps", "20", "--num_envs", "2")
    assert r.returncode == 0, r.stderr[-3000:]
    import json
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["export_max_abs_diff"] < 1e-5 and out["input_dim"] == 45 + 182 + 35 + 14
    policy = torch.jit.load(out["exported"])
    assert policy(torch.zeros(3, out["input_dim"])).shape == (3, 12)


def test_compare_runs_reads_the_runs(trained):
    root, run = trained
    import json
    r = run_script("compare_runs.py", f"a={run}", f"b={run}", "--tags", "Loss/value,Perf/total_fps")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["common_iterations"] == 3 and out["runs"]["a"] == out["runs"]["b"]
    r = run_script("compare_runs.py", f"a={run}", "--tags", "Loss/nope")
    assert r.returncode != 0 and "has no scalar 'Loss/nope'" in r.stderr
    r = run_script("compare_runs.py", f"a={root}")
    assert r.returncode != 0 and "no tensorboard event file" in r.stderr and "Traceback" not in r.stderr


def test_training_logs_the_learner_wait(trained):
    root, run = trained
    s = scalars(run)
    for tag in ("Perf/learner_wait_fraction", "Perf/rollout_time", "Perf/policy_lag"):
        assert tag in s, tag
    assert all(0.0 <= v <= 1.0 for v in s["Perf/learner_wait_fraction"])
    # train.py's default here is one simulator worker (2 cores) and overlapped collection: the
    # first update learns from a rollout of its own parameters, every later one from the previous
    assert s["Perf/policy_lag"] == [0.0] + [1.0] * (len(s["Perf/policy_lag"]) - 1)


def test_benchmark_train_runs_both_modes():
    import json
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "benchmark_train.py"), "--num_envs", "2",
                        "--iterations", "2", "--repeats", "1", "--set", "runner.num_steps_per_env=4",
                        "--set", "runner.actor.hidden_dims=[32,32]", "--set", "runner.critic.hidden_dims=[32,32]"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout)
    for mode in ("sequential", "overlapped"):
        assert out[mode]["timed_iterations"] == 1 and 0.0 <= out[mode]["wait_fraction"] <= 1.0
    assert out["speedup"] > 0


def test_profile_step_reports_its_figures():
    import json
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "profile_step.py"), "--num_envs", "2",
                        "--steps", "150"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout)
    assert out["pipe_round_trip_us"] > 0 and out["main_merge_us"] > 0 and out["main_obs_us"] > 0
    assert out["reset_step"]["plain_step_ms"] > 0


def test_cuda_without_cuda_is_a_one_line_error_and_leaves_no_run_folder(tmp_path):
    if torch.cuda.is_available():
        pytest.skip("this machine has CUDA")
    r = train(tmp_path, "--task", "papl", "--max_iterations", "1", "--device", "cuda", *SMALL, check=False)
    assert r.returncode != 0 and "no CUDA" in r.stderr and "Traceback" not in r.stderr
    assert not os.path.exists(os.path.join(tmp_path, "papl"))
    r = run_script("play.py", "--log_root", str(tmp_path), "--device", "cuda:0")
    assert r.returncode != 0 and "no CUDA" in r.stderr and "Traceback" not in r.stderr


def test_resume_with_a_fixed_schedule_takes_the_configured_learning_rate(trained):
    """rsl-rl restores the checkpoint's (adapted) rate with the optimizer; a fixed schedule means
    the rate of the config the run is resumed with."""
    from papl.config import load_config
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import PaplRunner, find_checkpoint
    from papl.tasks import train_cfg
    root, run = trained
    path = find_checkpoint(str(root), "papl", os.path.basename(run))
    over = {"env": {"num_envs": 2}, "runner": {"actor": {"hidden_dims": [64, 32]}, "critic": {"hidden_dims": [64, 32]},
                                                "algorithm": {"schedule": "fixed", "learning_rate": 3.0e-4}}}
    cfg = load_config("papl", over)
    env = SkateEnv(cfg)
    r = PaplRunner(env, train_cfg(cfg), log_dir=None)
    for g in r.alg.optimizer.param_groups:
        g["lr"] = 1.0                                                     # anything: load must replace it
    r.load(path)
    assert r.alg.learning_rate == 3.0e-4
    assert all(g["lr"] == 3.0e-4 for g in r.alg.optimizer.param_groups)
    env.close()


def test_ship_policy_then_resume_from_it_and_play_it(trained, tmp_path):
    root, run = trained
    r = run_script("ship_policy.py", "--checkpoint",
                   os.path.join(run, "model_2.pt"), "--name", "p", "--dest", str(tmp_path), "--command", "train")
    assert r.returncode == 0, r.stderr[-2000:]
    shipped = tmp_path / "p"
    assert sorted(os.listdir(shipped)) == ["config.yaml", "model.pt", "policy.pt", "training.json"]
    info = json.load(open(shipped / "training.json"))
    assert info["iteration"] == 2 and info["runs"][0]["num_iterations"] == 3
    assert info["env_steps_total"] == 3 * 2 * 6 and info["commands"] == ["train"]
    r = train(root, "--task", "papl", "--max_iterations", "1", "--resume_from", str(shipped), *SMALL)
    assert "at iteration 3" in r.stdout
    r = train(root, "--task", "papl_moe", "--max_iterations", "1", "--resume_from", str(shipped), *SMALL, check=False)
    assert r.returncode != 0 and "was trained as task 'papl'" in r.stderr
    resumed = sorted(glob.glob(os.path.join(root, "papl", "*")))[-1]          # the run that continued it
    r = run_script("ship_policy.py", "--checkpoint",
                   os.path.join(resumed, "model_3.pt"), "--name", "p2", "--dest", str(tmp_path), "--history",
                   str(shipped / "training.json"), "--command", "resume")
    assert r.returncode == 0, r.stderr[-2000:]
    info2 = json.load(open(tmp_path / "p2" / "training.json"))
    assert info2["commands"] == ["train", "resume"] and len(info2["runs"]) == 2
    assert info2["env_steps_total"] == (3 + 1) * 2 * 6
    r = run_script("ship_policy.py", "--checkpoint", os.path.join(run, "model_2.pt"), "--name", "p3", "--dest",
                   str(tmp_path), "--no_optimizer")                # optimizer state optional: exported and resumable
    assert r.returncode == 0, r.stderr[-2000:]
    assert "optimizer_state_dict" not in torch.load(tmp_path / "p3" / "model.pt", weights_only=False)
    assert json.load(open(tmp_path / "p3" / "training.json"))["optimizer_state"] is False
    r = train(root, "--task", "papl", "--max_iterations", "1", "--resume_from", str(tmp_path / "p3"), *SMALL)
    assert "at iteration 3" in r.stdout
    gif = tmp_path / "ride.gif"
    p = run_script("play.py", "--policy", str(shipped),
                   "--steps", "5", "--num_envs", "1", "--video", str(gif), "--video_every", "1",
                   "--video_size", "160x120", "--protocol", "test")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert p.returncode == 0 and out["export_max_abs_diff"] <= 1e-5 and out["video_frames"] == 5
    assert out["protocol"] == "test" and out["means"]["carving"] == out["means"]["pushing"] == 0.0   # phi0 = pi
    from PIL import Image
    with Image.open(gif) as im:                                      # an animated GIF of the asked size
        assert im.format == "GIF" and im.size == (160, 120) and im.n_frames == 5
    p = run_script("play.py", "--policy", str(shipped), "--steps", "1", "--video_size", "160")
    assert p.returncode != 0 and "--video_size" in p.stderr and "Traceback" not in p.stderr


def test_window_means_reads_a_run(trained):
    _, run = trained
    r = run_script("window_means.py", run, "--tags", "Loss/value,No/such_tag", "--window", "2")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[0].startswith("value 0:") and " 2:" in lines[0] and lines[1] == "No/such_tag (no events)"


def test_resuming_with_other_observation_scales_is_refused_unless_asked(trained, tmp_path):
    import shutil
    import yaml
    root, run = trained
    ck = tmp_path / "ck"
    ck.mkdir()
    shutil.copy(os.path.join(run, "model_2.pt"), ck / "model_2.pt")
    cfg = yaml.safe_load(open(os.path.join(run, "config.yaml")))
    cfg["normalization"]["command_scale"] = [2.0, 1.0]          # as if it had been trained with this input scale
    yaml.safe_dump(cfg, open(ck / "config.yaml", "w"))
    r = train(tmp_path, "--task", "papl", "--max_iterations", "1", "--resume_from", str(ck / "model_2.pt"), *SMALL,
              check=False)
    assert r.returncode != 0 and "normalization.command_scale: checkpoint [2.0, 1.0], this run None" in r.stderr
    assert "Traceback" not in r.stderr and not os.path.isdir(tmp_path / "papl")     # refused before a run folder
    r = train(tmp_path, "--task", "papl", "--max_iterations", "1", "--resume_from", str(ck / "model_2.pt"), *SMALL,
              "--set", "normalization.command_scale=[2.0, 1.0]")
    assert "at iteration 3" in r.stdout


def test_policy_config_and_loaded_runner_take_the_runs_own_config_and_weights(trained, tmp_path):
    from papl.config import ConfigError
    from papl.envs.skate_env import SkateEnv
    from papl.runners.papl_runner import CheckpointError, loaded_runner, policy_config
    from papl.tasks import get_task_config
    root, run = trained
    ckpt, task, cfg = policy_config(run, {"env.num_envs": 1, "env.num_workers": 0})
    assert task == "papl" and os.path.basename(ckpt) == "model_2.pt" and cfg.env.num_envs == 1
    assert list(cfg.runner.actor.hidden_dims) == [64, 32]         # the run's networks, not the task's default
    env = SkateEnv(cfg)
    try:
        runner = loaded_runner(env, cfg, ckpt)
        stored = torch.load(ckpt, weights_only=False)["actor_state_dict"]
        live = runner.alg._raw_actor.state_dict()
        assert stored.keys() == live.keys() and all(torch.equal(stored[k], live[k]) for k in stored)
        assert runner.current_learning_iteration == 3
        with pytest.raises(CheckpointError, match="does not match the network"):   # the task's default networks
            loaded_runner(env, get_task_config("papl", {"env": {"num_envs": 1}}), ckpt)
    finally:
        env.close()
    with pytest.raises(ConfigError, match="env.typo"):
        policy_config(run, {"env.typo": 1})
    with pytest.raises(CheckpointError, match="not found"):
        policy_config(str(tmp_path / "none"))
