"""Recorded start states (env.snapshot_start, papl/envs/snapshots.py; scripts/record_starts.py)."""
import json
import math
import os

import numpy as np
import pytest
import torch

from conftest import run_script, untrained_policy
from papl.config import load_config
from papl.envs.domain_rand import DomainRandomizer
from papl.envs.skate_env import O_LAST_ACTION, SkateEnv
from papl.envs.snapshots import SNAPSHOT_SHAPES, load_snapshots, save_snapshots

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _pose_states(env):
    """The snapshot pose arrays (SNAPSHOT_SHAPES) of every environment of ``env`` now."""
    f = env.frames
    states = {"body_pos_S": f["body_pos_S"], "body_rpy_S": f["body_rpy_S"], "body_vel_S": f["body_vel_S"],
              "q": env.world.q, "board_speed": f["board_vel_S"][:, 0], "phase": env.phase}
    return {k: np.array(v, float) for k, v in states.items()}


def _recorded(tmp_path, n=4):
    """States of n environments 0.4 s after a pushing start on a rolling board, zero actions."""
    cfg = load_config("papl", {"env": {"seed": 3, "init_phase": [4.5, 4.9], "pushing_start": {"enabled": True,
                                       "board_speed": [0.4, 0.8]}}})
    env = SkateEnv(cfg, num_envs=n)
    for _ in range(20):
        env.step(torch.zeros(n, 12))
    states = _pose_states(env)
    env.close()
    path = str(tmp_path / "starts.npz")
    save_snapshots(path, states, {"test": True})
    return path, states


def test_a_snapshot_start_is_the_recorded_state(tmp_path):
    path, states = _recorded(tmp_path)
    assert states["board_speed"].min() > 0.1 and not np.allclose(states["q"], states["q"][0])
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": path}}})
    env = SkateEnv(cfg, num_envs=6)
    try:
        f = env.frames
        assert env.started_snapshot.all() and not env.started_pushing.any() and not env.started_transition.any()
        for i in range(6):
            j = int(np.argmin(np.abs(states["phase"] - env.phase[i])))     # which state it drew
            assert env.phase[i] == pytest.approx(states["phase"][j] % (2 * math.pi))
            np.testing.assert_allclose(f["body_pos_S"][i], states["body_pos_S"][j], atol=1e-6)
            np.testing.assert_allclose(f["body_rpy_S"][i], states["body_rpy_S"][j], atol=1e-6)
            np.testing.assert_allclose(f["body_vel_S"][i], states["body_vel_S"][j], atol=1e-6)
            np.testing.assert_allclose(env.world.q[i], states["q"][j], atol=1e-9)
            assert f["board_vel_S"][i, 0] == pytest.approx(states["board_speed"][j], abs=1e-6)
        # and it goes on from there: a few steps later every environment is still alive and finite
        for _ in range(5):
            obs, rew, done, _ = env.step(torch.zeros(6, 12))
        assert torch.isfinite(obs["o"]).all() and torch.isfinite(rew).all()
    finally:
        env.close()


def test_snapshot_probability_and_clear_errors(tmp_path):
    path, states = _recorded(tmp_path)
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": path, "probability": 0.0}}})
    env = SkateEnv(cfg, num_envs=3)
    assert not env.started_snapshot.any()
    env.close()
    for bad, msg in (({"file": ""}, "is empty"), ({"file": str(tmp_path / "none.npz")}, "not found"),
                     ({"file": path, "probability": 1.5}, "probability must be in")):
        cfg = load_config("papl", {"env": {"snapshot_start": {"enabled": True, **bad}}})
        with pytest.raises(ValueError, match=msg):
            SkateEnv(cfg, num_envs=1)
    short = dict(states, q=states["q"][:, :6])
    with pytest.raises(ValueError, match="q has shape"):
        save_snapshots(str(tmp_path / "bad.npz"), short)
    np.savez(str(tmp_path / "nan.npz"), **dict(states, phase=np.full(len(states["phase"]), np.nan)))
    with pytest.raises(ValueError, match="NaN"):
        load_snapshots(str(tmp_path / "nan.npz"))
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(ValueError, match="cannot be read"):
        load_snapshots(str(tmp_path / "junk.npz"))
    assert set(load_snapshots(path)) == set(SNAPSHOT_SHAPES)


def test_record_starts_writes_states_at_the_phase(tmp_path):
    pol = untrained_policy("papl", tmp_path / "pol")
    out = tmp_path / "rec.npz"
    r = run_script("record_starts.py", "--checkpoint", str(pol),
                   "--at", "4.8", "--count", "3", "--num_envs", "3", "--max_steps", "200", "--out", str(out),
                   "--set", "env.init_phase=[4.6, 4.7]", "--set", "phase.period_range=[10.0, 10.0]")
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    s = load_snapshots(str(out))
    assert summary["states"] == len(s["phase"]) >= 1
    assert np.all(np.abs(s["phase"] - 4.8) < 2 * math.pi * 0.02 / 10.0 + 1e-9)   # within one step of --at
    assert s["x_int"].shape == (len(s["phase"]), 35)         # the domain parameters the states were reached under
    c = load_config("papl").domain_rand
    d = DomainRandomizer(c.params, c.mode)
    assert np.all((s["x_int"] >= d.test_low) & (s["x_int"] <= d.test_high)) and np.ptp(s["x_int"], 0).max() > 0
    r = run_script("record_starts.py", "--checkpoint", str(tmp_path / "none"), "--at", "1", "--out", str(out))
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr


def test_record_starts_under_the_protocol_starts_at_pi(tmp_path):
    pol = untrained_policy("papl", tmp_path / "pol")
    out = tmp_path / "rec.npz"
    # the protocol's clock starts at pi with T_phi = 10 s: 3.3 rad is crossed in the 13th step (0.26 s)
    r = run_script("record_starts.py", "--checkpoint", str(pol),
                   "--protocol", "--at", "3.3", "--count", "2", "--num_envs", "2", "--max_steps", "40",
                   "--out", str(out))
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["steps"] == math.ceil((3.3 - math.pi) / (2 * math.pi) * 10.0 / 0.02)     # the first crossing
    s = np.load(out)
    assert json.loads(str(s["meta"]))["protocol"] is True and len(s["phase"]) == 2
    # --max_feet_on_deck: at 0.26 s the robot still crouches in rho_0 with four feet on the deck, so a filter of
    # riders beside the board keeps none of the crossings and says so; a bad value is a usage error
    r = run_script("record_starts.py", "--checkpoint", str(pol), "--protocol", "--at", "3.3", "--count", "2",
                   "--num_envs", "2", "--max_steps", "20", "--max_feet_on_deck", "2", "--out", str(tmp_path / "f.npz"))
    assert r.returncode != 0 and "at most 2 feet on the deck" in r.stderr and "(2 crossings)" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "f.npz").exists()
    r = run_script("record_starts.py", "--checkpoint", str(pol), "--at", "3.3", "--max_feet_on_deck", "5",
                   "--out", str(tmp_path / "f.npz"))
    assert r.returncode == 2 and "--max_feet_on_deck must be 0-4" in r.stderr


def test_the_protocol_starts_in_rho_0_whatever_start_training_used(tmp_path):
    from papl.eval.tracking import Protocol, protocol_config
    path, _ = _recorded(tmp_path, n=2)
    saved = {"task": "papl", "env": {"snapshot_start": {"enabled": True, "file": path},
                                     "transition_start": {"enabled": True}, "pushing_start": {"enabled": True}}}
    _, cfg = protocol_config(saved, None, Protocol(trials=1, duration_s=1.0))
    assert not (cfg.env.snapshot_start.enabled or cfg.env.transition_start.enabled or cfg.env.pushing_start.enabled)


def test_probe_mount_starts_a_policy_in_recorded_states(tmp_path):
    path, _ = _recorded(tmp_path, n=2)
    pol = untrained_policy("papl", tmp_path / "pol")
    cmd = ["probe_mount.py", "--snapshots", path, "--steps", "25", "--num_envs", "2"]
    r = run_script(*cmd, "--checkpoint", str(pol))
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["snapshots"] == path and out["ends"] + out["survivors"] >= 2
    r = run_script(*cmd)                                                                 # the script cannot
    assert r.returncode != 0 and "--snapshots needs --checkpoint" in r.stderr
    r = run_script(*cmd, "--checkpoint", str(pol), "--without", "qdd")
    assert r.returncode != 0 and "not parts of the dynamic state" in r.stderr and "Traceback" not in r.stderr
    r = run_script(*cmd, "--checkpoint", str(pol), "--without", "last_action,qd")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["snapshots"] == path and out["without"] == "last_action,qd"


def test_blend_moves_the_start_from_the_references_toward_the_recorded_state(tmp_path):
    """alpha 0: the transition references' pose at the recorded phase and the references' board speed;
    0.5: half way, joints, trunk and board speed alike."""
    path, states = _recorded(tmp_path)
    for alpha in (0.0, 0.5):
        cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": path,
                                                                            "blend": [alpha, alpha]},
                                           "transition_start": {"board_speed": [1.0, 1.0]}}})
        env = SkateEnv(cfg, num_envs=4)
        try:
            f = env.frames
            body_t, q_t = env._transition_pose(env.phase)
            for i in range(4):
                j = int(np.argmin(np.abs(states["phase"] - env.phase[i])))
                np.testing.assert_allclose(env.world.q[i], q_t[i] + alpha * (states["q"][j] - q_t[i]), atol=1e-9)
                np.testing.assert_allclose(f["body_pos_S"][i], body_t[i] + alpha * (states["body_pos_S"][j] - body_t[i]),
                                           atol=1e-6)
                assert f["board_vel_S"][i, 0] == pytest.approx(1.0 + alpha * (states["board_speed"][j] - 1.0), abs=1e-6)
        finally:
            env.close()
    cfg = load_config("papl", {"env": {"snapshot_start": {"enabled": True, "file": path, "blend": [0.6, 0.2]}}})
    with pytest.raises(ValueError, match="blend must be"):
        SkateEnv(cfg, num_envs=1)


def test_compare_starts_finds_the_references_in_states_that_start_on_them(tmp_path):
    cfg = load_config("papl", {"env": {"seed": 3, "init_phase": [5.655, 5.655], "transition_start": {
        "enabled": True, "windows": ["mount"], "progress": [0.0, 0.0]}}})
    env = SkateEnv(cfg, num_envs=4)
    states = _pose_states(env)
    env.close()
    for shift, name in ((0.0, "on.npz"), (0.05, "off.npz")):
        s = {k: v.copy() for k, v in states.items()}
        s["body_pos_S"][:, 1] += shift
        save_snapshots(str(tmp_path / name), s)
        r = run_script("compare_starts.py", str(tmp_path / name))
        assert r.returncode == 0, r.stderr[-2000:]
        out = json.loads(r.stdout.strip().splitlines()[-1])
        pos = out["body_pos_S"]
        gap = np.abs(np.array(pos["recorded_mean"]) - pos["reference_mean"])
        assert gap[0] < 0.01 and gap[2] < 0.01 and abs(gap[1] - shift) < 0.01, (shift, pos)
        for j in out["joints"].values():                   # the reset's joint noise only
            assert abs(j["recorded_mean"][0] - j["reference_mean"][0]) < 0.1


def test_a_snapshot_start_restores_the_recorded_dynamics(tmp_path):
    """qd, a_{t-1}, the deck's roll and the axles (snapshots.DYNAMIC_SHAPES): as recorded at alpha 1, a
    share alpha of them at a blend, 0 where the file lacks them."""
    path, states = _recorded(tmp_path, n=2)
    dyn = dict(states, qd=np.full((2, 12), 0.5), last_action=np.full((2, 12), -0.7),
               board_q=np.array([[0.12, 0.03, -0.03]] * 2), board_qd=np.array([[0.2, 0.0, 0.0]] * 2))
    save_snapshots(str(tmp_path / "dyn.npz"), dyn)
    for file, alpha, share in ((str(tmp_path / "dyn.npz"), 1.0, 1.0), (str(tmp_path / "dyn.npz"), 0.5, 0.5),
                               (path, 1.0, 0.0)):
        cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": file,
                                                                          "blend": [alpha, alpha]}}})
        env = SkateEnv(cfg, num_envs=3)
        try:
            assert np.allclose(env.world.board_q[:, 0], 0.12 * share, atol=1e-6)
            assert np.allclose(env.world.board_q[:, 1:3], np.array([0.03, -0.03]) * share, atol=1e-6)
            assert np.allclose(env.world.qd, 0.5 * share, atol=1e-6)
            obs = env.get_observations()["o"].numpy()
            assert np.allclose(obs[:, O_LAST_ACTION], -0.7 * share, atol=1e-6)              # a_{t-1}, the actor's input
        finally:
            env.close()
    # env.snapshot_start.without: those parts start at 0, the rest as recorded (a "fresh" hand-off's state)
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": str(tmp_path / "dyn.npz"),
                                                                      "without": ["last_action"]}}})
    env = SkateEnv(cfg, num_envs=3)
    try:
        assert np.allclose(env.world.qd, 0.5, atol=1e-6) and np.allclose(env.world.board_q[:, 0], 0.12, atol=1e-6)
        assert np.all(env.get_observations()["o"].numpy()[:, O_LAST_ACTION] == 0.0)
    finally:
        env.close()
    cfg = load_config("papl", {"env": {"snapshot_start": {"enabled": True, "file": path, "without": ["qdd"]}}})
    with pytest.raises(ValueError, match=r"snapshot_start.without \['qdd'\]"):
        SkateEnv(cfg, num_envs=1)
    with pytest.raises(ValueError, match="unknown arrays"):
        save_snapshots(str(tmp_path / "bad.npz"), dict(states, qdd=np.zeros((2, 12))))


def test_restore_x_int_starts_under_the_recorded_domain_parameters(tmp_path):
    """env.snapshot_start.restore_x_int: a snapshot start takes the file's x_int (the conditions its state was
    reached under) into the simulator, the CoM shift and the bushings included; off, the episode's own draw."""
    path, states = _recorded(tmp_path, n=2)
    base = SkateEnv(load_config("papl", {"env": {"seed": 5}}), num_envs=2)
    x = base.x_int[:2].copy()
    d = base.domain
    base.close()
    x[:, d.slices["com_shift"]] = [[0.01, 0.08, -0.02], [-0.03, 0.06, 0.04]]       # a left shift, outside training
    x[:, d.slices["bushing_kp"]] = [[26.0], [27.5]]
    save_snapshots(str(tmp_path / "x.npz"), dict(states, x_int=x))
    for restore in (True, False):
        cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": str(tmp_path / "x.npz"),
                                                                          "restore_x_int": restore}}})
        env = SkateEnv(cfg, num_envs=4)
        try:
            rows = [int(np.argmin(np.abs(states["phase"] - p))) for p in env.phase]      # which state each drew
            if restore:
                np.testing.assert_array_equal(env.x_int, x[rows])
                np.testing.assert_allclose(env.world.com_shift, x[rows][:, d.slices["com_shift"]])
                np.testing.assert_allclose(env.world.board_params.bushing_kp, x[rows][:, d.slices["bushing_kp"]][:, 0]
                                           * env.bushing_scale)
                for _ in range(5):                                                          # a reset keeps doing it
                    env.step(torch.zeros(4, 12))
                env.reset_idx(np.array([1, 2]))
                rows = [int(np.argmin(np.abs(states["phase"] - p))) for p in env.phase]
                np.testing.assert_array_equal(env.x_int[[1, 2]], x[rows][[1, 2]])
            else:                                   # the training column's draw: the CoM shift within +-0.05 m
                assert not any(np.allclose(env.x_int[i], x[j]) for i, j in enumerate(rows))
                assert np.abs(env.world.com_shift[:, 1]).max() <= 0.05 + 1e-12
        finally:
            env.close()
    cfg = load_config("papl", {"env": {"snapshot_start": {"enabled": True, "file": path, "restore_x_int": True}}})
    with pytest.raises(ValueError, match="restore_x_int: .* holds no x_int"):
        SkateEnv(cfg, num_envs=1)
    with pytest.raises(ValueError, match=r"x_int has shape \(2, 3\)"):
        save_snapshots(str(tmp_path / "bad.npz"), dict(states, x_int=np.zeros((2, 3))))


def test_the_log_counts_how_the_episodes_begun_in_a_recorded_state_end(tmp_path):
    """Episode_Falls/snapshot_fell and snapshot_time_out (scripts/episode_ends.py's snapshot_fall_share)."""
    path, _ = _recorded(tmp_path)
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": path, "probability": 0.5}}})
    env = SkateEnv(cfg, num_envs=6)
    try:
        env.snapshot_row[:] = [0, 2, 1, -1, -1, 3]           # started_snapshot: True, True, True, False, False, True
        env.terminated[:] = [True, False, False, True, False, False]
        env.time_outs[:] = [False, True, True, False, True, False]
        for k in env.term_causes:
            env.term_causes[k][:] = False
        env.term_causes["overturn"][:] = env.terminated
        log = env._episode_log(np.arange(6))
        assert log["Episode_Falls/snapshot_fell"] == 1.0 and log["Episode_Falls/snapshot_time_out"] == 2.0
        env.term_causes["overturn"][0] = False; env.term_causes["blowup"][0] = True     # a blow-up is not a fall
        assert env._episode_log(np.arange(6))["Episode_Falls/snapshot_fell"] == 0.0
    finally:
        env.close()
    env = SkateEnv(load_config("papl", {"env": {"seed": 11}}), num_envs=2)
    try:
        assert not any(k.startswith("Episode_Falls/snapshot") for k in env._episode_log(np.arange(2)))
    finally:
        env.close()


def test_select_snapshots_starts_every_reset_in_the_chosen_rows(tmp_path):
    """SkateEnv.select_snapshots: the next snapshot starts take the chosen rows of the file alone (a probe's copies
    of one state), a later call picks from the whole file again; bad rows are a named error."""
    path, states = _recorded(tmp_path)
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": path, "probability": 1.0}}})
    env = SkateEnv(cfg, num_envs=5)
    try:
        for row in (2, 0):
            env.select_snapshots([row])
            env.reset_idx(np.arange(5))
            np.testing.assert_allclose(env.phase, np.mod(states["phase"][row], 2 * math.pi))
            np.testing.assert_allclose(env.world.q, np.repeat(states["q"][row][None], 5, 0), atol=1e-6)
        with pytest.raises(ValueError, match=r"rows must be integers in \[0, 4\)"):
            env.select_snapshots([4])
        with pytest.raises(ValueError, match="rows must be integers"):
            env.select_snapshots([])
    finally:
        env.close()
    env = SkateEnv(load_config("papl", {"env": {"seed": 11}}), num_envs=1)
    try:
        with pytest.raises(ValueError, match="snapshot_start is not enabled"):
            env.select_snapshots([0])
    finally:
        env.close()


def test_probe_hop_noise_rides_copies_of_each_state(tmp_path):
    """scripts/probe_hop_noise.py: every state ridden by copies (the mean action's and sampled ones) under its
    recorded x_int; one row per c_y bin and a JSON line; bad flags are named errors."""
    path, states = _recorded(tmp_path, n=3)
    base = SkateEnv(load_config("papl", {"env": {"seed": 5}}), num_envs=3)
    x = base.x_int[:3].copy()
    base.close()
    save_snapshots(str(tmp_path / "x.npz"), dict(states, x_int=x))
    untrained_policy("papl", tmp_path / "run")
    r = run_script("probe_hop_noise.py", "--checkpoint", str(tmp_path / "run"), "--starts", str(tmp_path / "x.npz"),
                   "--states", "3", "--copies", "3", "--steps", "10", "--edges=-1,0,1")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["states"] == 3 and len(out["mean_fell"]) == 3 and all(0 <= k <= 2 for k in out["noisy_fell"])
    assert [b["low"] for b in out["bins"]] == [-1.0, 0.0] and sum(b["states"] for b in out["bins"]) == 3
    assert len(out["fall_phase_over_pi"][0]) == 3
    import importlib.util                                 # the copies differ by the sampled noise alone:
    spec = importlib.util.spec_from_file_location("probe_hop_noise", os.path.join(ROOT, "scripts", "probe_hop_noise.py"))
    probe = importlib.util.module_from_spec(spec); spec.loader.exec_module(probe)
    from papl.runners.papl_runner import loaded_runner, policy_config
    ckpt, _, cfg = policy_config(str(tmp_path / "run"), probe.probe_overrides(str(tmp_path / "x.npz"), 3, 0))
    env = SkateEnv(cfg)
    try:
        mean = loaded_runner(env, cfg, ckpt).alg.get_policy()
        for row in (0, 2, 1):                             # the first state after others: no stale observation
            fell, at = probe.state_outcomes(env, mean, mean, row, (1.0, 0.3), 15)
            assert len(set(fell.tolist())) == 1 and np.allclose(at, at[0], equal_nan=True)
            fell, _ = probe.state_outcomes(env, mean, mean, row, (1.0, 0.3), 3)
            assert not fell.any()
            np.testing.assert_allclose(env.world.q, np.repeat(env.world.q[:1], 3, 0), atol=1e-5)
            np.testing.assert_allclose(env.commands, [[1.0, 0.3]] * 3)
    finally:
        env.close()
    r = run_script("probe_hop_noise.py", "--checkpoint", str(tmp_path / "run"), "--starts", str(tmp_path / "x.npz"),
                   "--states", "9")
    assert r.returncode == 1 and "holds 3 states" in r.stderr
    r = run_script("probe_hop_noise.py", "--checkpoint", str(tmp_path / "run"), "--starts", str(tmp_path / "x.npz"),
                   "--copies", "1")
    assert r.returncode == 2 and "--copies >= 2" in r.stderr
    for bad, msg in (("--edges=a,b", "comma-separated numbers"), ("--edges=0.1,0", "increasing")):
        r = run_script("probe_hop_noise.py", "--checkpoint", str(tmp_path / "run"), "--starts", str(tmp_path / "x.npz"), bad)
        assert r.returncode == 2 and msg in r.stderr, r.stderr
    r = run_script("probe_hop_noise.py", "--checkpoint", str(tmp_path / "run"), "--starts", path)
    assert r.returncode == 1 and "holds no x_int" in r.stderr


def test_probe_label_command_rides_the_same_starts_three_ways(tmp_path):
    """scripts/probe_label_command.py (session 50): the rider's, the expert's and the expert's at c_v + dv rides start
    in the same recorded states (a policy as its own expert rides exactly as the rider, its labels at distance 0);
    a c_v offset moves the expert's labels; a file without commands and a bad --tail are named errors."""
    path, states = _recorded(tmp_path, n=3)
    base = SkateEnv(load_config("papl", {"env": {"seed": 5}}), num_envs=3)
    x = base.x_int[:3].copy()
    base.close()
    save_snapshots(str(tmp_path / "x.npz"), dict(states, x_int=x, command=np.array([[1.0, 0.0], [0.5, 0.3], [1.2, -0.3]])))
    untrained_policy("papl", tmp_path / "run")
    args = ("--checkpoint", str(tmp_path / "run"), "--expert", str(tmp_path / "run"), "--num_envs", "3", "--steps", "4")
    r = run_script("probe_label_command.py", *args, "--starts", str(tmp_path / "x.npz"), "--dv", "-0.5")
    assert r.returncode == 0, r.stderr
    rides = json.loads(r.stdout.strip().splitlines()[-1])["rides"]
    assert rides["rider"]["speed"] == rides["expert"]["speed"] and rides["rider"]["rms_rider_vs_expert"] == 0.0
    assert rides["rider"]["rms_expert_dv_vs_expert"] > 0.0
    assert rides["rider"]["rms_rider_vs_expert_dv"] == rides["rider"]["rms_expert_dv_vs_expert"]
    r = run_script("probe_label_command.py", *args, "--starts", path)
    assert r.returncode == 1 and "holds no command or no x_int" in r.stderr
    r = run_script("probe_label_command.py", *args, "--starts", str(tmp_path / "x.npz"), "--tail", "5")
    assert r.returncode == 2 and "--tail in [1, --steps]" in r.stderr


def test_restore_command_starts_under_the_recorded_command(tmp_path):
    """env.snapshot_start.restore_command: a snapshot start rides the command its state was recorded under (the
    file's ``command``, written by record_starts.py), at the first start and after a reset, until the next resample;
    the other starts draw theirs; a file without commands is a named error."""
    path, states = _recorded(tmp_path)
    cmd = np.array([[1.4, -0.2], [0.3, 0.4], [0.9, 0.0], [1.1, 0.25]])
    save_snapshots(str(tmp_path / "c.npz"), dict(states, command=cmd))
    cfg = load_config("papl", {"env": {"seed": 11, "snapshot_start": {"enabled": True, "file": str(tmp_path / "c.npz"),
                                                                      "probability": 0.5, "restore_command": True}},
                               "commands": {"curriculum": {"enabled": False}}})
    env = SkateEnv(cfg, num_envs=8)
    try:
        for _ in range(2):
            snap = env.started_snapshot
            assert snap.any() and (~snap).any()
            np.testing.assert_array_equal(env.commands[snap], cmd[env.snapshot_row[snap]])
            assert (env.snapshot_row[~snap] == -1).all()
            assert not any(np.allclose(env.commands[i], c) for i in np.flatnonzero(~snap) for c in cmd)
            rows = [int(np.argmin(np.abs(states["phase"] - p))) for p in env.phase[snap]]   # the row's own state
            np.testing.assert_array_equal(env.snapshot_row[snap], rows)
            env.reset_idx(np.arange(8))
    finally:
        env.close()
    cfg = load_config("papl", {"env": {"snapshot_start": {"enabled": True, "file": path, "restore_command": True}}})
    with pytest.raises(ValueError, match="restore_command: .* holds no command"):
        SkateEnv(cfg, num_envs=1)


def test_record_starts_stores_the_command(tmp_path):
    """record_starts.py writes each state's command beside its x_int (snapshots.CONDITION_SHAPES)."""
    untrained_policy("papl", tmp_path / "run")
    out = str(tmp_path / "s.npz")
    r = run_script("record_starts.py", "--checkpoint", str(tmp_path / "run"), "--at", "0.3", "--count", "3",
                   "--num_envs", "4", "--out", out, "--set", "env.init_phase=[0.0, 0.2]",
                   "--set", "commands.curriculum.enabled=false")
    assert r.returncode == 0, r.stderr
    s = load_snapshots(out)
    assert s["command"].shape == (3, 2) and (s["command"][:, 0] >= 0).all() and np.ptp(s["command"][:, 0]) > 0


def _synthetic_states(n, seed, with_command=True):
    """n rows of every snapshot array (random values of the right shapes), for file-level tests."""
    from papl.envs.snapshots import OPTIONAL_SHAPES
    rng = np.random.default_rng(seed)
    shapes = SNAPSHOT_SHAPES | {k: d for k, d in OPTIONAL_SHAPES.items() if with_command or k != "command"}
    return {k: rng.normal(size=(n, d) if d else (n,)) for k, d in shapes.items()}


def test_merge_starts_joins_the_rows_in_order(tmp_path):
    a, b = _synthetic_states(3, 0), _synthetic_states(2, 1)
    pa, pb, out = str(tmp_path / "a.npz"), str(tmp_path / "b.npz"), str(tmp_path / "ab.npz")
    save_snapshots(pa, a, {"name": "a"})
    save_snapshots(pb, b, {"name": "b"})
    r = run_script("merge_starts.py", pa, pb, "--out", out)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout.strip().splitlines()[-1])["rows"] == [3, 2]
    s = load_snapshots(out)
    assert set(s) == set(a)
    for k in a:                                   # a's rows first, then b's, unchanged
        np.testing.assert_array_equal(s[k], np.concatenate([a[k], b[k]]))
    with np.load(out) as z:
        meta = json.loads(str(z["meta"]))
    assert [m["meta"]["name"] for m in meta["merged"]] == ["a", "b"]


def test_merge_starts_refuses_files_with_different_arrays(tmp_path):
    pa, pb = str(tmp_path / "a.npz"), str(tmp_path / "b.npz")
    save_snapshots(pa, _synthetic_states(3, 0), {})
    save_snapshots(pb, _synthetic_states(2, 1, with_command=False), {})
    r = run_script("merge_starts.py", pa, pb, "--out", str(tmp_path / "ab.npz"))
    assert r.returncode == 2 and "command" in r.stderr
    assert not os.path.exists(tmp_path / "ab.npz")
    r = run_script("merge_starts.py", pa, "--out", str(tmp_path / "one.npz"))
    assert r.returncode == 2 and "at least two" in r.stderr


def test_merge_starts_names_a_file_whose_meta_is_not_json(tmp_path):
    pa, pb = str(tmp_path / "a.npz"), str(tmp_path / "b.npz")
    save_snapshots(pa, _synthetic_states(3, 0), {})
    np.savez(pb, meta=np.array("not json {"), **_synthetic_states(2, 1))
    r = run_script("merge_starts.py", pa, pb, "--out", str(tmp_path / "ab.npz"))
    assert r.returncode == 2 and "b.npz" in r.stderr and "not JSON" in r.stderr
