"""PPO with a behaviour-cloning term toward the composed teacher (papl/runners/kickstart.py)."""
import glob
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from conftest import SMALL_NETS
from papl.runners.merge_runner import WINDOW_NAMES

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PI = math.pi


def _cfg(a, b, n=4, **kick):
    from papl.tasks import get_task_config
    over = {**SMALL_NETS, "env": {"num_envs": n, "num_workers": 0}}
    over["runner"] = {**over["runner"], "num_steps_per_env": 6,
                      "kickstart": {"experts": [f"pushing,dismount={a}", f"carving,mount={b}"], **kick}}
    return get_task_config("papl", over)


def _runner(cfg, tmp_path=None):
    from papl.envs.skate_env import SkateEnv
    from papl.runners.kickstart import KickstartRunner, build_teacher
    from papl.tasks import train_cfg
    env = SkateEnv(cfg)
    teacher = build_teacher(env, cfg)
    return env, KickstartRunner(env, train_cfg(cfg), log_dir=None if tmp_path is None else str(tmp_path), teacher=teacher)


def test_kickstart_config_errors_name_the_key(experts):
    from papl.runners.kickstart import check_kickstart_cfg
    _, a, b = experts
    good = _cfg(a, b).runner.kickstart.to_dict()
    check_kickstart_cfg(good)
    for key, value, msg in (("handoff", "zero", "handoff"), ("coef", -1.0, "coef"), ("num_epochs", 0, "num_epochs"),
                            ("decay_iterations", 1.5, "decay_iterations"), ("learning_rate", 0.0, "learning_rate"),
                            ("windows", [0.8, 1.2], "window edges"), ("experts", [f"pushing,dismount={a}"], "without an expert"),
                            ("phase_weights", [[1.8, 1.6, 0.0]], "phase_weights"), ("phase_weights", [[1.6, 1.8]], "phase_weights"),
                            ("phase_weights", [[1.6, 2.5, 0.0]], "phase_weights"), ("phase_weights", [[1.6, 1.8, -1.0]], "phase_weights"),
                            ("command_offsets", [[1.6, 1.2, -0.2]], "command_offsets"),
                            ("command_offsets", [[1.2, 1.6, float("nan")]], "command_offsets"),
                            ("command_offsets", [[1.2, 1.6]], "command_offsets"),
                            ("command_offsets_ramp", [1.0, 0.5], "command_offsets_ramp"),
                            ("command_offsets_ramp", [0.5], "command_offsets_ramp"),
                            ("command_offsets_ramp", [-0.1, 1.0], "command_offsets_ramp"),
                            ("command_offsets_ramp", [0.5, float("inf")], "command_offsets_ramp")):
        with pytest.raises(ValueError, match=msg):
            check_kickstart_cfg({**good, key: value})


def test_the_rollout_is_labelled_in_order_with_the_fresh_hand_off(experts):
    """label() finds the take-overs along the rollout's time axis, as evaluate.py --expert does step by step."""
    from papl.envs.skate_env import O_LAST_ACTION
    from papl.runners.merge_runner import PhaseExperts
    _, a, b = experts
    cfg = _cfg(a, b, n=2)
    env, runner = _runner(cfg)
    try:
        obs = env.get_observations()
        phases = np.array([[1.7, 1.7], [1.9, 1.7], [1.9, 1.9]]) * PI        # (T, N): env 0 hands over at t=1, env 1 at t=2
        steps = []
        for t in range(3):
            o = obs.clone()
            o["o"][:, 7], o["o"][:, 8] = torch.tensor(np.cos(phases[t])), torch.tensor(np.sin(phases[t]))
            o["o"][:, O_LAST_ACTION] = 0.3                                     # a_{t-1}: the pushing expert's
            steps.append(o)
        rollout = torch.stack(steps)
        targets, windows = runner.label(rollout)
        assert targets.shape == (3, 2, 12)
        pushing, mount = WINDOW_NAMES.index("pushing"), WINDOW_NAMES.index("mount")
        assert windows.tolist() == [[pushing, pushing], [mount, pushing], [mount, mount]]
        ref = PhaseExperts(env, cfg, {"pushing": str(a), "dismount": str(a), "carving": str(b), "mount": str(b)},
                           handoff="fresh", edges=cfg.runner.kickstart.windows)
        for t in range(3):
            w, fresh = ref.step_inputs(phases[t])
            assert torch.allclose(targets[t], ref(steps[t], w, fresh), atol=1e-6)
        assert not torch.allclose(targets[1, 0], ref(steps[1], windows[1])[0], atol=1e-5)   # fresh differs from shared
    finally:
        env.close()


def test_the_bc_term_pulls_the_policy_to_the_teacher(experts, tmp_path):
    """Started from expert a, kickstarting with a large weight brings the actor's mean action toward the
    composed teacher on the states it visits; with weight 0 the error is measured and nothing moves but PPO."""
    _, a, b = experts
    cfg = _cfg(a, b, n=8, coef=1.0, num_epochs=8, learning_rate=3e-3)
    env, runner = _runner(cfg, tmp_path)
    try:
        runner.load(str(a / "model_0.pt"))
        runner.learn(6)
        import glob as g
        from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
        ev = EventAccumulator(g.glob(str(tmp_path / "events.*"))[0])
        ev.Reload()
        bc = [s.value for s in ev.Scalars("Loss/bc")]
        assert len(bc) == 6 and all(np.isfinite(bc))
        assert bc[-1] < 0.5 * bc[0], bc
        assert [s.value for s in ev.Scalars("Loss/bc_coef")] == [1.0] * 6
    finally:
        env.close()
    cfg0 = _cfg(a, b, n=4, coef=0.0)
    env, runner = _runner(cfg0)
    try:
        obs = runner.alg.storage.observations
        before = {k: v.clone() for k, v in runner.alg._raw_actor.state_dict().items()}
        targets, windows = runner.label(obs)
        out = runner.behaviour_cloning(obs, targets, windows, 0.0)
        assert out["bc_coef"] == 0.0 and out["bc"] > 0
        assert all(torch.equal(v, runner.alg._raw_actor.state_dict()[k]) for k, v in before.items())
        runner.behaviour_cloning(obs, targets, windows, 0.25)          # the weight is the BC steps' rate
        assert runner.bc_optimizer.param_groups[0]["lr"] == pytest.approx(0.25 * cfg0.runner.kickstart.learning_rate)
        assert not all(torch.equal(v, runner.alg._raw_actor.state_dict()[k]) for k, v in before.items())
    finally:
        env.close()


def test_window_weights_leave_a_window_to_ppo(experts):
    """With only CARVING cloned, a rollout entirely in PUSHING moves nothing; one sample in CARVING moves the
    actor.  Negative or all-zero weights and a window that does not exist are errors naming the key."""
    from papl.runners.kickstart import check_kickstart_cfg
    _, a, b = experts
    only_carving = {"carving": 1.0, "dismount": 0.0, "pushing": 0.0, "mount": 0.0}
    cfg = _cfg(a, b, n=4, window_weights=only_carving)
    env, runner = _runner(cfg)
    try:
        obs = runner.alg.storage.observations
        targets, windows = runner.label(obs)
        targets = targets + 0.5                                        # a large error everywhere
        actor = runner.alg._raw_actor
        before = {k: v.clone() for k, v in actor.state_dict().items()}
        pushing = np.full_like(windows, WINDOW_NAMES.index("pushing"))
        out = runner.behaviour_cloning(obs, targets, pushing, 1.0)
        assert out["bc"] > 0.2                                         # measured, unweighted
        assert all(torch.equal(v, actor.state_dict()[k]) for k, v in before.items())
        pushing[0, 0] = WINDOW_NAMES.index("carving")
        runner.behaviour_cloning(obs, targets, pushing, 1.0)
        assert not all(torch.equal(v, actor.state_dict()[k]) for k, v in before.items())
    finally:
        env.close()
    good = cfg.runner.kickstart.to_dict()
    for weights in ({**only_carving, "carving": -1.0}, {k: 0.0 for k in only_carving}):
        with pytest.raises(ValueError, match="window_weights"):
            check_kickstart_cfg({**good, "window_weights": weights})
    from papl.config import ConfigError
    with pytest.raises(ConfigError, match="unknown config key 'runner.kickstart.window_weights.glide'"):
        _cfg(a, b, window_weights={"glide": 1.0})


def test_the_weight_decays_linearly(experts):
    _, a, b = experts
    env, runner = _runner(_cfg(a, b, n=1, coef=1.0, coef_end=0.2, decay_iterations=4))
    env.close()
    assert [round(runner.coef(it), 6) for it in range(10, 16)] == [1.0, 0.8, 0.6, 0.4, 0.2, 0.2]


def test_train_py_kickstarts_and_bad_experts_are_one_line_errors(experts, tmp_path):
    _, a, b = experts

    def train(*extra):
        return subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "train.py"), "--task", "papl",
                               "--resume_from", str(a), "--max_iterations", "2", "--num_envs", "2", "--num_workers", "0",
                               "--log_root", str(tmp_path), "--set", "runner.num_steps_per_env=4",
                               "--set", "runner.actor.hidden_dims=[32,32]", "--set", "runner.critic.hidden_dims=[32,32]",
                               *extra], capture_output=True, text=True, cwd=ROOT, timeout=300)
    r = train("--set", f"runner.kickstart.experts=[\"pushing,dismount={a}\", \"carving,mount={b}\"]")
    assert r.returncode == 0, r.stderr[-3000:]
    run_dir = max(glob.glob(str(tmp_path / "papl" / "*")))
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    ev = EventAccumulator(glob.glob(os.path.join(run_dir, "events.*"))[0])
    ev.Reload()
    assert "Loss/bc" in ev.Tags()["scalars"] and "Loss/bc_coef" in ev.Tags()["scalars"]
    runs = set(glob.glob(str(tmp_path / "papl" / "*")))
    r = train("--set", f"runner.kickstart.experts=[\"pushing,dismount={a}\", \"carving,mount={tmp_path / 'none'}\"]")
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr
    assert set(glob.glob(str(tmp_path / "papl" / "*"))) == runs            # refused before a run folder is made
    r = train("--set", f"runner.kickstart.experts=[\"pushing,dismount={a}\"]")
    assert r.returncode != 0 and "without an expert" in r.stderr and "Traceback" not in r.stderr


# ------------------------------------------------------------------ com_correction (session 19)
def test_the_com_correction_is_the_moved_references_joint_change_to_first_order():
    """ComCorrection.delta_actions against SkateEnv's moved references (rewards.com_references) for a 3 cm
    shift: CARVING's change at phi 0.5 pi, PUSHING's at 1.5 pi, half of each in the middle of the dismount,
    zero without a shift; the CoM shift read back from the normalised x_int."""
    from papl.config import load_config
    from papl.envs.skate_env import SkateEnv
    from papl.runners.com_correction import ComCorrection
    cfg = load_config("papl", {"rewards": {"com_references": {"enabled": True}},
                               "domain_rand": {"mode": "nominal"}, "env": {"num_envs": 1}})
    env = SkateEnv(cfg, num_envs=1)
    try:
        c = np.array([0.02, -0.03, 0.01])
        env.x_int[0, env.domain.slices["com_shift"]] = c
        env._apply_domain(np.array([0]))
        x_n = env.domain.normalise(env.x_int)
        corr = ComCorrection(cfg)
        np.testing.assert_allclose(corr.com_shift(x_n)[0], c, atol=1e-12)
        scale = cfg.robot.action_scale
        want_c = (env.q_ref_carving[0] - env.refs.q_carving) / scale
        want_p = (env.q_ref_pushing[0] - env.refs.q_pushing) / scale
        x3 = np.repeat(x_n, 3, 0)
        got = corr.delta_actions(x3, np.array([0.5, 1.5, 1.0]) * PI)
        for g, w in ((got[0], want_c), (got[1], want_p), (got[2], 0.5 * (want_c + want_p))):
            assert np.abs(g - w).max() < 0.08 * np.abs(w).max()            # linear in the offset, to 8 %
        assert np.abs(want_c).max() > 0.2                                  # 1.5 cm: 0.07 rad at a hip
        zero = env.domain.normalise(np.tile(0.5 * (env.domain.train_low + env.domain.train_high), (1, 1)))
        np.testing.assert_allclose(corr.delta_actions(zero, np.array([0.5 * PI])), 0.0, atol=1e-12)
    finally:
        env.close()


def test_the_kickstart_labels_carry_the_com_correction(experts):
    from papl.runners.com_correction import ComCorrection
    from papl.runners.kickstart import KickstartRunner, build_teacher
    from papl.envs.skate_env import SkateEnv
    from papl.tasks import train_cfg
    _, a, b = experts
    cfg = _cfg(a, b, n=2, com_correction=True)
    env = SkateEnv(cfg)
    try:
        teacher = build_teacher(env, cfg)
        with pytest.raises(ValueError, match="com_correction"):
            KickstartRunner(env, train_cfg(cfg), teacher=teacher)          # the flag without the correction
        runner = KickstartRunner(env, train_cfg(cfg), teacher=teacher, correction=ComCorrection(cfg))
        obs = env.get_observations().clone()
        obs["x_int"][:, runner.correction.cols] = torch.tensor([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
        o = obs.unsqueeze(0)
        targets, _ = runner.label(o)
        phase = np.arctan2(o["o"][0, :, 8].numpy(), o["o"][0, :, 7].numpy())
        window, fresh = teacher.step_inputs(phase)
        plain = teacher(obs, window, fresh)
        delta = runner.correction.delta_actions(obs["x_int"].numpy(), phase)
        np.testing.assert_allclose(targets[0].numpy(), (plain + torch.as_tensor(delta, dtype=plain.dtype)).numpy(),
                                   atol=1e-6)
        assert np.abs(delta[0]).max() > 0.1 and np.abs(delta[1]).max() == 0.0
    finally:
        env.close()


def test_the_com_correction_keeps_to_its_windows_and_axes():
    """runner.kickstart.com_correction_windows / _axes (session 42): a lateral-only correction in PUSHING's window
    moves no label for a shift along x alone, moves PUSHING's samples for a shift along y exactly as the
    unrestricted correction does, and leaves the other windows' samples alone; a bad name is a clear error."""
    from papl.config import load_config
    from papl.runners.com_correction import ComCorrection
    from papl.runners.merge_runner import WINDOW_NAMES
    full = ComCorrection(load_config("papl"))
    part = ComCorrection(load_config("papl", {"runner": {"kickstart": {"com_correction_windows": ["pushing"],
                                                                       "com_correction_axes": ["y"]}}}))
    cols = full.cols.start
    x = np.zeros((4, 35))
    x[:, cols] = 1.5                                          # c_x 0.075 m
    x[2:, cols + 1] = -2.0                                    # c_y -0.1 m in the last two
    phase = np.array([1.5, 1.5, 1.5, 0.5]) * PI
    window = np.array([WINDOW_NAMES.index(w) for w in ("pushing", "carving", "pushing", "carving")])
    d = part.delta_actions(x, phase, window)
    assert np.abs(d[:2]).max() == 0.0                         # no lateral shift, or not PUSHING's window
    assert np.abs(d[3]).max() == 0.0                          # CARVING's window
    y_only = x[2:3].copy()
    y_only[:, cols] = 0.0
    np.testing.assert_allclose(d[2], full.delta_actions(y_only, phase[2:3])[0], atol=1e-12)
    assert np.abs(d[2]).max() > 0.2
    carving_y = part.delta_actions(x, phase)[3]               # no window given: every sample corrected
    np.testing.assert_allclose(carving_y, full.delta_actions(y_only, phase[3:])[0], atol=1e-12)
    for key, value in (("com_correction_windows", ["hop"]), ("com_correction_windows", []),
                       ("com_correction_axes", ["z"]), ("com_correction_axes", ["y", "y"])):
        with pytest.raises(ValueError, match=key):
            ComCorrection(load_config("papl", {"runner": {"kickstart": {key: value}}}))


def test_a_one_sided_com_correction_moves_only_the_draws_shifted_to_that_side():
    """runner.kickstart.com_correction_sides [right] (session 42): a right shift (c_y < 0) is corrected as with
    both sides, a left one not at all; c_x keeps its correction whatever the side."""
    from papl.config import load_config
    from papl.runners.com_correction import ComCorrection
    both = ComCorrection(load_config("papl", {"runner": {"kickstart": {"com_correction_axes": ["y"]}}}))
    right = ComCorrection(load_config("papl", {"runner": {"kickstart": {"com_correction_axes": ["y"],
                                                                        "com_correction_sides": ["right"]}}}))
    cols = both.cols.start
    x = np.zeros((2, 35))
    x[0, cols + 1], x[1, cols + 1] = -2.0, 2.0               # c_y -0.1 (right), +0.1 (left)
    phase = np.full(2, 1.5 * PI)
    d_both, d_right = both.delta_actions(x, phase), right.delta_actions(x, phase)
    np.testing.assert_allclose(d_right[0], d_both[0], atol=1e-12)
    assert np.abs(d_both[1]).max() > 0.2 and np.abs(d_right[1]).max() == 0.0
    xy = ComCorrection(load_config("papl", {"runner": {"kickstart": {"com_correction_sides": ["right"]}}}))
    x[:, cols] = 1.0                                           # c_x 0.05 on both
    d = xy.delta_actions(x, phase)
    x_only = x.copy()
    x_only[:, cols + 1] = 0.0
    np.testing.assert_allclose(d[1], xy.delta_actions(x_only, phase)[1], atol=1e-12)
    with pytest.raises(ValueError, match="com_correction_sides"):
        ComCorrection(load_config("papl", {"runner": {"kickstart": {"com_correction_sides": ["up"]}}}))


def test_phase_weights_leave_part_of_a_window_to_ppo(experts):
    """runner.kickstart.phase_weights [[1.6, 1.8, 0]] (session 42): every sample of PUSHING's window cloned at its
    window's weight except those in 1.6-1.8 pi; a rollout there alone moves nothing, one sample at 1.3 pi moves
    the actor; sample_weights gives the window's weight outside the interval, wrapping the phase."""
    from papl.runners.kickstart import sample_weights
    _, a, b = experts
    cfg = _cfg(a, b, n=4, phase_weights=[[1.6, 1.8, 0.0]])
    env, runner = _runner(cfg)
    try:
        obs = runner.alg.storage.observations
        targets, windows = runner.label(obs)
        targets = targets + 0.5
        actor = runner.alg._raw_actor
        before = {k: v.clone() for k, v in actor.state_dict().items()}
        pushing = np.full_like(windows, WINDOW_NAMES.index("pushing"))
        phase = np.full(windows.shape, 1.7 * PI)
        out = runner.behaviour_cloning(obs, targets, pushing, 1.0, phase=phase)
        assert out["bc"] > 0.2
        assert all(torch.equal(v, actor.state_dict()[k]) for k, v in before.items())
        phase[0, 0] = 1.3 * PI
        runner.behaviour_cloning(obs, targets, pushing, 1.0, phase=phase)
        assert not all(torch.equal(v, actor.state_dict()[k]) for k, v in before.items())
    finally:
        env.close()
    kc = cfg.runner.kickstart.to_dict()
    w = sample_weights(kc, np.array([2, 2, 2, 3]), np.array([1.3, 1.75, -0.3, 1.8]) * PI)
    np.testing.assert_allclose(w, [1.0, 0.0, 0.0, 1.0])                # -0.3 pi is 1.7 pi


def test_command_offsets_label_as_if_commanded_another_c_v(experts):
    """runner.kickstart.command_offsets [[1.2, 1.6, -0.2]] (session 50): a sample in 1.2-1.6 pi is labelled with the
    teacher's action for c_v - 0.2 (o's c_v column moved by -0.2 x its scale, kept >= 0), one outside it with the
    teacher's action for the command ridden; the rollout itself is left as it was."""
    from papl.envs.skate_env import O_COMMAND_V, c_v_scale
    _, a, b = experts
    cfg = _cfg(a, b, n=3, command_offsets=[[1.2, 1.6, -0.2]], handoff="shared")
    plain_cfg = _cfg(a, b, n=3, handoff="shared")
    env, runner = _runner(cfg)
    try:
        from papl.runners.kickstart import KickstartRunner, build_teacher
        from papl.tasks import train_cfg
        plain = KickstartRunner(env, train_cfg(plain_cfg), teacher=build_teacher(env, plain_cfg))
        scale = c_v_scale(cfg)
        obs = env.get_observations().clone()
        phases = np.array([1.4, 1.7, 1.4]) * PI                 # in, out of, in the stretch
        obs["o"][:, 7], obs["o"][:, 8] = torch.tensor(np.cos(phases)), torch.tensor(np.sin(phases))
        obs["o"][:, O_COMMAND_V] = torch.tensor([1.0, 1.0, 0.1]) * scale        # c_v 1.0, 1.0, 0.1 m/s
        rollout = obs.unsqueeze(0)
        kept = rollout["o"].clone()
        got, _ = runner.label(rollout)
        assert torch.equal(rollout["o"], kept)                  # the student's input unchanged
        moved = obs.clone()
        moved["o"][:, O_COMMAND_V] = torch.tensor([0.8, 1.0, 0.0]) * scale       # -0.2; outside; clamped at 0
        want, _ = plain.label(moved.unsqueeze(0))
        torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
        ridden, _ = plain.label(rollout)
        torch.testing.assert_close(got[0, 1], ridden[0, 1], atol=1e-6, rtol=0)
        assert (got[0, 0] - ridden[0, 0]).abs().max() > 1e-4  # the expert does read c_v
        ramp_cfg = _cfg(a, b, n=3, command_offsets=[[1.2, 1.6, -0.2]], command_offsets_ramp=[0.5, 1.0],
                        handoff="shared")                         # session 51: dv by the commanded c_v
        ramped = KickstartRunner(env, train_cfg(ramp_cfg), teacher=build_teacher(env, ramp_cfg))
        got, _ = ramped.label(rollout)
        moved["o"][:, O_COMMAND_V] = torch.tensor([0.8, 1.0, 0.1]) * scale       # all of dv; outside; c_v < 0.5
        want, _ = plain.label(moved.unsqueeze(0))
        torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
    finally:
        env.close()


def test_command_offsets_ramp_scales_dv_with_the_commanded_c_v():
    """runner.kickstart.command_offsets_ramp [0.5, 1.0] (session 51): dv -0.3 moves c_v 0.5 by nothing, 0.75 by
    -0.15, 1.0 and 1.5 by all of -0.3; outside the stretch nothing; the other columns and the input untouched."""
    from papl.envs.skate_env import O_COMMAND_V
    from papl.runners.kickstart import offset_commands
    from tensordict import TensorDict
    scale = 2.0
    o = torch.rand(5, 40)
    o[:, O_COMMAND_V] = torch.tensor([0.5, 0.75, 1.0, 1.5, 1.0]) * scale
    obs = TensorDict({"o": o}, batch_size=[5])
    kept = o.clone()
    phase = np.array([1.4, 1.4, 1.4, 1.4, 1.7]) * PI
    got = offset_commands(obs, [(1.2, 1.6, -0.3)], phase, scale, ramp=(0.5, 1.0))
    torch.testing.assert_close(got["o"][:, O_COMMAND_V] / scale, torch.tensor([0.5, 0.6, 0.7, 1.2, 1.0]))
    others = [i for i in range(40) if i != O_COMMAND_V]
    assert torch.equal(got["o"][:, others], kept[:, others])
    assert torch.equal(obs["o"], kept)
    flat = offset_commands(obs, [(1.2, 1.6, -0.3)], phase, scale)          # no ramp: all of dv at every c_v
    torch.testing.assert_close(flat["o"][:, O_COMMAND_V] / scale, torch.tensor([0.2, 0.45, 0.7, 1.2, 1.0]))
