"""go1_walk, the control task of issue 11: the plain Go1 on flat ground with legged_gym's recipe,
on the same world, PD, model class and runner as papl."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from papl.config import ConfigError
from papl.envs.registry import env_class
from papl.envs.walk_env import WalkEnv
from papl.tasks import get_task_config, train_cfg

from conftest import run_script

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _env(n=4, **over):
    cfg = get_task_config("go1_walk", {"env": {"seed": 3, **over}})
    assert env_class(cfg) is WalkEnv
    return WalkEnv(cfg, num_envs=n)


def test_the_world_has_no_board_and_the_observation_is_legged_gyms_48():
    env = _env()
    assert env.world.boards == [] and env.obs["o"].shape == (4, 48) and list(env.obs.keys()) == ["o"]
    q = env.q0
    np.testing.assert_allclose(q[[0, 3, 6, 9]], [-0.1, 0.1, -0.1, 0.1])          # hips out
    np.testing.assert_allclose(q[[1, 4, 7, 10]], [0.8, 0.8, 1.0, 1.0])          # thighs front, rear
    # projected gravity of an upright robot, without the noise: (0, 0, -1)
    env.cfg.walk.noise_level = 0.0
    env._noise[:] = 0.0
    o = env.refresh_observations()["o"].numpy()
    np.testing.assert_allclose(o[:, 6:9], np.tile([0.0, 0.0, -1.0], (4, 1)), atol=0.02)
    np.testing.assert_allclose(o[:, 9:12], env.commands * [2.0, 2.0, 0.25], atol=1e-6)


def test_holding_the_default_posture_stands_and_a_fall_ends_the_episode():
    env = _env()
    zero = torch.zeros(4, 12)
    for _ in range(100):                                                # 2 s
        _, _, done, _ = env.step(zero)
        assert not done.any()
    assert np.all(np.abs(env.state["body_pos"][:, 2] - 0.30) < 0.04)
    assert np.all(env.frames["foot_contact"])                           # four feet on the ground
    w = env.world                                                       # tip robot 0 over: the episode ends
    from papl.utils.rotations import euler_to_quat
    w.reset_robot(0, w.origins[0] + [0, 0, 0.3], euler_to_quat([2.0, 0.0, 0.0]), [0, 0, 0], env.q0)
    env.state = w.read_full_state()
    _, _, done, _ = env.step(zero)
    assert done[0] and not done[1:].any()


def test_tracking_reward_is_legged_gyms_exponential_of_the_simulated_velocity():
    env = _env(n=2)
    env.commands[:] = [[1.0, 0.0, 0.0], [0.0, 0.5, 0.5]]
    for k in range(2):                                                  # a kick: the body moves
        env.world.add_body_velocity(k, [0.8, 0.0])
    env.step(torch.zeros(2, 12))
    v, om = env.frames["body_vel_B"], env.frames["body_angvel_B"]
    expect_lin = np.exp(-np.sum((env.commands[:, :2] - v[:, :2]) ** 2, 1) / 0.25)
    expect_ang = np.exp(-(env.commands[:, 2] - om[:, 2]) ** 2 / 0.25)
    np.testing.assert_allclose(env._reward_tracking_lin_vel(), expect_lin, rtol=1e-9)
    np.testing.assert_allclose(env._reward_tracking_ang_vel(), expect_ang, rtol=1e-9)
    assert np.linalg.norm(v[0, :2]) > 0.1                              # the kick is in the velocity it reads


def test_feet_air_time_pays_touchdowns_after_long_swings_only_while_walking():
    env = _env(n=2)
    env.commands[:] = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    env.frames = {"foot_contact": np.array([[True, False, True, False], [True, False, True, False]])}
    env._last_contact = np.zeros((2, 4), bool)
    env._air_time = np.array([[0.7, 0.2, 0.3, 0.0], [0.7, 0.0, 0.0, 0.0]])
    # touchdowns of feet 0 and 2 of env 0: (0.7 + dt - 0.5) + (0.3 + dt - 0.5); env 1 stands still: 0
    np.testing.assert_allclose(env._reward_feet_air_time(), [0.0 + 2 * env.dt, 0.0], atol=1e-12)


def test_the_runner_model_is_a_plain_mlp_without_phase_and_film_needs_one():
    from papl.modules.papl_model import PaplModel
    env = _env(n=2)
    tc = train_cfg(env.cfg)
    actor_cfg = {k: v for k, v in tc["actor"].items() if k != "class_name"}
    m = PaplModel(env.obs, tc["obs_groups"], "actor", 12, **actor_cfg)
    assert m.latent_dim == 48 and not m.has_phase
    jit = torch.jit.script(m.as_jit())
    x = env.obs["o"]
    torch.testing.assert_close(jit(x), m(env.obs), atol=1e-6, rtol=0)
    with pytest.raises(ValueError, match="needs a phase_group"):
        PaplModel(env.obs, tc["obs_groups"], "actor", 12, **{**actor_cfg, "backbone": "film"})


def test_a_bad_env_class_name_is_a_config_error():
    cfg = get_task_config("go1_walk", {"env": {"class_name": "papl.envs.walk_env:NoSuchEnv"}})
    with pytest.raises(ConfigError, match="class_name"):
        env_class(cfg)
    cfg = get_task_config("go1_walk", {"env": {"class_name": "papl.config:Config"}})
    with pytest.raises(ConfigError, match="not a SkateEnv subclass"):
        env_class(cfg)


def test_train_with_a_worker_then_play_exports_and_reports_walking_figures(tmp_path):
    cmd = [sys.executable, "scripts/train.py", "--task", "go1_walk", "--log_root", str(tmp_path), "--num_envs", "4",
           "--max_iterations", "2", "--set", "runner.num_steps_per_env=8", "--set", "env.num_workers=1",
           "--set", "runner.actor.hidden_dims=[32,32]", "--set", "runner.critic.hidden_dims=[32,32]"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    run = os.path.join(tmp_path, "go1_walk", os.listdir(os.path.join(tmp_path, "go1_walk"))[0])
    assert os.path.isfile(os.path.join(run, "model_1.pt"))
    r = run_script("play.py", "--policy", os.path.join(run, "model_1.pt"), "--steps", "20",
                   "--num_envs", "2", "--command", "1.0,0.0,0.0")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["task"] == "go1_walk" and out["input_dim"] == 48 and out["export_max_abs_diff"] < 1e-5
    assert out["means"]["command_vx"] == 1.0 and math.isfinite(out["means"]["body_speed_x"])
    assert out["stochastic"] is False
    # --stochastic: the training-time policy (mean plus its std-1 noise) moves otherwise than the mean
    r = run_script("play.py", "--policy", os.path.join(run, "model_1.pt"), "--steps", "20",
                   "--num_envs", "2", "--command", "1.0,0.0,0.0", "--stochastic")
    assert r.returncode == 0, r.stderr[-3000:]
    noisy = json.loads(r.stdout.strip().splitlines()[-1])
    assert noisy["stochastic"] is True and noisy["means"]["body_speed_x"] != out["means"]["body_speed_x"]
    r = run_script("play.py", "--student", "--stochastic", "--steps", "1")
    assert r.returncode != 0 and "a student has none" in r.stderr
    r = run_script("play.py", "--policy", os.path.join(run, "model_1.pt"), "--steps", "1", "--command", "1.0,0.0")
    assert r.returncode != 0 and "wants 3 values" in r.stderr


def test_evaluate_refuses_a_walking_policy_with_one_line(tmp_path):
    from tests.conftest import untrained_policy
    d = untrained_policy("go1_walk", tmp_path / "walk")
    r = run_script("evaluate.py", "--checkpoint", str(d / "model_0.pt"), "--commands", "1.0,0.0", "--trials", "1")
    assert r.returncode != 0 and "has no skateboard" in r.stderr and "Traceback" not in r.stderr


def test_observation_noise_does_not_depend_on_how_the_environments_are_split():
    cfg = get_task_config("go1_walk", {"env": {"seed": 4, "num_envs": 4}})
    whole = WalkEnv(cfg)
    parts = [WalkEnv(get_task_config("go1_walk", {"env": {"seed": 4, "num_envs": 4}}), env_ids=ids) for ids in ([0, 1], [2, 3])]
    for _ in range(3):
        o = whole.step(torch.zeros(4, 12))[0]["o"]
        op = torch.cat([p.step(torch.zeros(2, 12))[0]["o"] for p in parts])
        torch.testing.assert_close(o, op, atol=1e-5, rtol=0)
    assert whole._noise.any()                                  # the noise is on
