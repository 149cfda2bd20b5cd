"""scripts/evaluate.py and papl/eval/tracking.py: the paper's command-tracking protocol (Sec. V-B)."""
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from papl.config import load_config
from papl.envs.skate_env import CARVING, PUSHING, TRANSITION
from conftest import run_script, script_module, untrained_policy
from papl.eval.tracking import (Protocol, TrialAccumulator, area, check_commands, command_records, grid_commands,
                                parse_commands, protocol_config, run_trials)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def policy_dir(tmp_path_factory):
    """An untrained papl policy saved like a run folder: model_0.pt and config.yaml (with its task)."""
    return _untrained("papl", tmp_path_factory.mktemp("run"))


def evaluate_cli(*args, check=True):
    r = run_script("evaluate.py", *args)                          # main(argv) in this process (conftest)
    if check and r.returncode != 0:
        raise AssertionError(r.stdout[-2000:] + r.stderr[-3000:])
    return r


# ------------------------------------------------------------------ the error formula, by hand
def test_error_is_the_time_average_over_pushing_and_carving_steps():
    cmds = np.array([[1.0, 0.3], [0.5, -0.2]])
    acc = TrialAccumulator(cmds, dt=0.02)
    modes = [TRANSITION, PUSHING, PUSHING, CARVING, CARVING, CARVING]
    vx = [[9.0, 9.0], [0.8, 0.5], [0.6, 0.0], [5.0, 5.0], [5.0, 5.0], [5.0, 5.0]]
    wz = [[9.0, 9.0], [7.0, 7.0], [7.0, 7.0], [0.3, 0.0], [0.1, -0.2], [0.5, 0.4]]
    no_feet = np.zeros((2, 4), bool)
    for m, v, w in zip(modes, vx, wz):
        acc.update(np.full(2, m), np.array(v), np.array(w), no_feet, no_feet, np.zeros((2, 2)))
    rec = acc.trial_records()
    # trial 0: |1-0.8|, |1-0.6| in PUSHING; |0.3-0.3|, |0.3-0.1|, |0.3-0.5| in CARVING
    e0 = (0.2 + 0.4 + 0.0 + 0.2 + 0.2) / 5
    # trial 1: |0.5-0.5|, |0.5-0| ; |-0.2-0|, 0, |-0.2-0.4|
    e1 = (0.0 + 0.5 + 0.2 + 0.0 + 0.6) / 5
    np.testing.assert_allclose(rec["error"], [e0, e1])
    np.testing.assert_allclose(rec["error_v"], [0.3, 0.25])
    np.testing.assert_allclose(rec["error_w"], [0.4 / 3, 0.8 / 3])
    np.testing.assert_allclose(rec["pushing_s"], [0.04, 0.04])
    np.testing.assert_allclose(rec["mean_speed_pushing"], [0.7, 0.25])
    np.testing.assert_allclose(rec["mean_speed_carving"], [5.0, 5.0])          # the board's speed in CARVING


def test_cycles_count_pushing_then_carving_segments_and_stop_at_a_violation():
    acc = TrialAccumulator(np.zeros((2, 2)), dt=0.02)
    feet_deck = np.ones((2, 4), bool)
    left_ground = np.zeros((2, 4), bool); left_ground[:, [1, 3]] = True       # FL, RL (robot.LEGS order)
    seq = [TRANSITION, PUSHING, PUSHING, TRANSITION, CARVING, CARVING, TRANSITION] * 3
    for t, m in enumerate(seq):
        if t == 9:
            acc.violate(np.array([False, True]))
        acc.update(np.full(2, m), np.zeros(2), np.zeros(2), feet_deck if m == CARVING else feet_deck & False,
                   left_ground if m == PUSHING else left_ground & False, np.zeros((2, 2)))
    rec = acc.trial_records()
    assert rec["cycles"].tolist() == [3.0, 1.0]
    assert rec["cycles_ridden"].tolist() == [3.0, 1.0]
    assert rec["violated"].tolist() == [False, True]


def test_mount_speeds_are_the_deck_speed_leaving_pushing_and_entering_carving():
    """speed_mount_start: v at the last PUSHING step of each push; speed_mount_end: v at the first CARVING step
    after a push (a CARVING not reached from a push, as at the trial's start, does not count)."""
    acc = TrialAccumulator(np.zeros((1, 2)), dt=0.02)
    no_feet = np.zeros((1, 4), bool)
    seq = [(CARVING, 9.0), (TRANSITION, 9.0), (PUSHING, 0.2), (PUSHING, 0.6), (TRANSITION, 0.1), (CARVING, 0.3),
           (CARVING, 0.5), (TRANSITION, 0.0), (PUSHING, 1.0), (TRANSITION, 0.0), (CARVING, 0.1)]
    for k, (m, v) in enumerate(seq):
        feet = np.ones((1, 4), bool) if k == 5 else no_feet               # the first mount on the deck, the second not
        acc.update(np.full(1, m), np.array([v]), np.zeros(1), feet, no_feet, np.zeros((1, 2)))
    rec = acc.trial_records()
    np.testing.assert_allclose(rec["speed_mount_start"], [(0.6 + 1.0) / 2])
    np.testing.assert_allclose(rec["speed_mount_end"], [(0.3 + 0.1) / 2])
    np.testing.assert_allclose(rec["mounted_share"], [0.5])
    fresh = TrialAccumulator(np.zeros((1, 2)), dt=0.02).trial_records()
    assert np.isnan(fresh["speed_mount_start"][0]) and np.isnan(fresh["mounted_share"][0])   # no mount: NaN


def test_calf_shares_count_pushing_and_carving_steps_with_a_calf_on_the_board():
    """calf_board_pushing / _carving: the share of a mode's steps in which any calf touches the board (up to a
    violation); NaN where the steps never said which calves touch (calf_board not given)."""
    acc = TrialAccumulator(np.zeros((2, 2)), dt=0.02)
    no_feet = np.zeros((2, 4), bool)
    seq = [(PUSHING, [1, 0]), (PUSHING, [0, 0]), (PUSHING, [1, 1]), (TRANSITION, [1, 1]), (CARVING, [0, 1]), (CARVING, [1, 1])]
    for k, (m, touch) in enumerate(seq):
        if k == 5:
            acc.violate(np.array([False, True]))                      # trial 1's last CARVING step is not counted
        calf = np.zeros((2, 4), bool); calf[:, 1] = touch             # the FL calf
        calf[0, 3] = m == TRANSITION                                  # a TRANSITION step counts in neither
        acc.update(np.full(2, m), np.zeros(2), np.zeros(2), no_feet, no_feet, np.zeros((2, 2)), calf_board=calf)
    rec = acc.trial_records()
    np.testing.assert_allclose(rec["calf_board_pushing"], [2 / 3, 1 / 3])
    np.testing.assert_allclose(rec["calf_board_carving"], [1 / 2, 1.0])
    old = TrialAccumulator(np.zeros((1, 2)), dt=0.02)
    old.update(np.full(1, PUSHING), np.zeros(1), np.zeros(1), no_feet[:1], no_feet[:1], np.zeros((1, 2)))
    assert np.isnan(old.trial_records()["calf_board_pushing"][0])


def test_violation_window_names_the_phase_windows_of_sec_iv_a():
    from papl.eval.tracking import violation_window
    phases = np.array([0.0, 0.19, 0.2, 0.5, 0.79, 0.8, 1.0, 1.19, 1.2, 1.5, 1.79, 1.8, 1.99]) * math.pi
    names = list(violation_window(phases))
    assert names == ["mount", "mount", "carving", "carving", "carving", "dismount", "dismount", "dismount",
                     "pushing", "pushing", "pushing", "mount", "mount"]
    assert list(violation_window([float("nan"), 2 * math.pi + 0.5 * math.pi])) == ["", "carving"]


def test_area_counts_commands_without_violation_below_the_threshold():
    recs = [{"error": 0.1, "violations": 0}, {"error": 0.25, "violations": 1}, {"error": 0.4, "violations": 0},
            {"error": float("nan"), "violations": 10}]
    assert area(recs, 0.3) == 0.25 and area(recs, 0.5) == 0.5


def test_commands_parse_grids_and_range_errors():
    cfg = load_config("papl")
    np.testing.assert_allclose(parse_commands("0.5,0.3; 1.0,-0.3"), [[0.5, 0.3], [1.0, -0.3]])
    for bad in ("0.5", "0.5,x", ";", "1,2,3"):
        with pytest.raises(ValueError):
            parse_commands(bad)
    c, vs, ws = grid_commands("coarse", cfg)
    assert (len(vs), len(ws), len(c)) == (7, 11, 77)
    c, vs, ws = grid_commands("full", cfg)
    assert (len(vs), len(ws), len(c)) == (31, 21, 651)
    with pytest.raises(ValueError, match="outside the task's ranges"):
        check_commands(np.array([[2.0, 0.0]]), cfg)
    with pytest.raises(ValueError, match="--grid"):
        grid_commands("fine", cfg)


# ------------------------------------------------------------------ trials in the simulator
def _small_protocol(**kw):
    base = dict(trials=2, duration_s=1.0, seed=3)
    base.update(kw)
    return Protocol(**base)


def _run(policy_dir, protocol, commands, hook=None, first_command=0, total_commands=None):
    task, cfg = protocol_config(yaml.safe_load(open(policy_dir / "config.yaml")), None, protocol)
    total = (total_commands or len(commands)) * protocol.trials
    return run_trials(cfg.to_dict(), str(policy_dir / "model_0.pt"), np.array(commands), first_command,
                      protocol.trials, protocol.hold_phase, total, protocol.duration_s, hook=hook,
                      stochastic=protocol.stochastic, noise_seed=protocol.seed)


def test_error_of_a_simulated_trial_equals_the_hand_computation(policy_dir):
    """Deck velocities recorded from the simulator, the error recomputed by hand, step by step."""
    seen = []

    def hook(env, t):
        seen.append((env.mode.copy(), env.frames["deck_vel_S"][:, 0].copy(), env.frames["deck_angvel_S"][:, 2].copy(),
                     env.terminated.copy()))

    # start in PUSHING (phi0 = 1.3 pi) with the board rolling, so both modes are seen in 4 s at T = 4 s
    p = _small_protocol(duration_s=4.0, phase_period=4.0, phase0=1.3 * math.pi, board_speed=0.8, perturb_every_s=0)
    cmd = np.array([[0.6, 0.2]])
    rec = _run(policy_dir, p, cmd, hook)
    for j in range(p.trials):
        errs, alive = [], True
        for mode, vx, wz, term in seen:
            if term[j]:
                alive = False
            if not alive:
                break
            if mode[j] == PUSHING:
                errs.append(abs(0.6 - vx[j]))
            elif mode[j] == CARVING:
                errs.append(abs(0.2 - wz[j]))
        expect = np.mean(errs) if errs else float("nan")
        if np.isfinite(expect):
            assert rec["error"][j] == pytest.approx(expect, rel=1e-9)
        else:
            assert not np.isfinite(rec["error"][j])


def test_a_forced_overturn_is_a_violation_left_out_of_error_and_area(policy_dir):
    from papl.utils.rotations import euler_to_quat

    seen = {}

    def hook(env, t):
        if t == 5:                              # turn trial 0 of command 0 upside down
            seen["phase"] = float(env.phase[0])  # the clock when the next step finds it overturned
            pos = env.state["body_pos"][0] + [0.0, 0.0, 0.1]
            env.world.reset_robot(0, pos, euler_to_quat([math.pi, 0.0, 0.0]), [0.0, 0.0, 0.0], env.q0)

    p = _small_protocol(trials=2, duration_s=1.0, perturb_every_s=0)
    cmds = np.array([[0.5, 0.0], [1.0, 0.1]])
    tr = _run(policy_dir, p, cmds, hook)
    assert tr["violated"][0] and tr["violation_cause"][0] == "overturn"
    assert tr["violation_time_s"][0] == pytest.approx(0.14, abs=0.021)
    assert tr["violation_phase"][0] == pytest.approx(seen["phase"])
    recs = command_records(cmds, tr, p.trials)
    assert recs[0]["violations"] >= 1
    assert sum(recs[0]["violation_windows"].values()) == recs[0]["violations"]
    assert recs[0]["violation_windows"]["dismount"] >= 1     # 0.12 s into a 10 s clock that starts at pi
    ok = ~tr["violated"][:2]
    expect = np.mean(tr["error"][:2][ok]) if ok.any() else float("nan")
    assert (recs[0]["error"] == pytest.approx(expect)) if ok.any() else not np.isfinite(recs[0]["error"])
    recs[0]["error"] = 0.0                       # even a perfect error does not count with a violation
    assert area(recs[:1], 0.3) == 0.0


def test_hold_phase_keeps_the_mode_for_the_whole_trial(policy_dir):
    modes = []
    p = _small_protocol(duration_s=1.0, hold_phase=0.5 * math.pi, board_speed=1.0, perturb_every_s=0)
    tr = _run(policy_dir, p, [[1.0, 0.3]], hook=lambda env, t: modes.append(env.mode[~env.terminated].copy()))
    assert all((m == CARVING).all() for m in modes)
    assert np.all(tr["pushing_s"] == 0.0)
    alive = ~tr["violated"]
    assert np.allclose(tr["carving_s"][alive], 1.0)


class _FixedActor:
    """An actor whose distribution is N(1, 2^2) in each of 3 dimensions, whatever it observes."""
    def __call__(self, obs, stochastic_output=False):
        import torch
        self.output_mean = torch.ones(len(obs), 3)
        self.output_std = torch.full((3,), 2.0)
        return self.output_mean


def test_noisy_policy_draws_the_actors_noise_from_each_trials_own_stream():
    import torch
    from papl.eval.tracking import NoisyPolicy
    a = NoisyPolicy(_FixedActor(), 3, np.arange(400))(np.zeros(400))
    assert abs(a.mean().item() - 1.0) < 0.15 and abs(a.std().item() - 2.0) < 0.15
    pair = NoisyPolicy(_FixedActor(), 3, np.array([4, 5]))
    single = NoisyPolicy(_FixedActor(), 3, np.array([5]))
    for _ in range(3):                                      # trial 5's stream, batched with 4 or alone
        assert torch.equal(pair(np.zeros(2))[1], single(np.zeros(1))[0])
    assert not torch.equal(NoisyPolicy(_FixedActor(), 4, np.array([5]))(np.zeros(1)),
                           NoisyPolicy(_FixedActor(), 3, np.array([5]))(np.zeros(1)))


def test_stochastic_trials_are_reproducible_batch_independent_and_not_the_mean(policy_dir):
    p = _small_protocol(duration_s=0.6, stochastic=True, perturb_every_s=0)
    both = _run(policy_dir, p, [[0.5, 0.0], [1.0, 0.3]])
    alone = _run(policy_dir, p, [[1.0, 0.3]], first_command=1, total_commands=2)
    # the same noise; the network's float sums differ in the last bits between batch sizes, and the
    # physics carries that on (measured: up to ~1e-6 relative in 0.6 s).  The violation flag is not
    # compared: a trial at its threshold can flip on those bits.  Another trial's noise moves the
    # distance by ~10 %.
    assert np.allclose(both["distance_m"][2:], alone["distance_m"], rtol=1e-4, atol=1e-6)
    again = _run(policy_dir, p, [[0.5, 0.0], [1.0, 0.3]])
    assert np.array_equal(again["distance_m"], both["distance_m"])
    mean = _run(policy_dir, _small_protocol(duration_s=0.6, perturb_every_s=0), [[0.5, 0.0], [1.0, 0.3]])
    assert not np.array_equal(mean["distance_m"], both["distance_m"])


def test_protocol_restores_the_papers_task():
    saved = {"task": "papl", "domain_rand": {"bushing_kp_scale": 3.0, "bushing_curriculum": {"enabled": True}},
             "env": {"init_phase": [0.0, 6.2832]}}
    task, cfg = protocol_config(saved, None, Protocol())
    assert task == "papl"
    assert cfg.domain_rand.bushing_kp_scale == 1.0 and cfg.domain_rand.mode == "test"
    assert not cfg.domain_rand.bushing_curriculum.enabled
    assert cfg.env.init_phase == [math.pi, math.pi] and cfg.phase.period_range == [10.0, 10.0]
    assert cfg.domain_rand.push_interval_s == 4.0 and not cfg.commands.curriculum.enabled
    with pytest.raises(Exception, match="no_such"):
        protocol_config(saved, None, Protocol(overrides=["env.no_such=1"]))


# ------------------------------------------------------------------ the script
def test_script_writes_parsable_outputs_and_is_reproducible(policy_dir, tmp_path):
    args = ["--checkpoint", str(policy_dir), "--grid", "0.75", "--trials", "2", "--duration_s", "0.5",
            "--seed", "4"]
    r1 = evaluate_cli(*args, "--out", str(tmp_path / "a"))
    evaluate_cli(*args, "--out", str(tmp_path / "b"))
    evaluate_cli(*args, "--out", str(tmp_path / "c"), "--num_workers", "2")
    s1 = json.loads(r1.stdout.strip().splitlines()[-1])
    assert s1["num_commands"] == 6 and s1["trials"] == 12 and "area_0.3" in s1
    full = [json.load(open(tmp_path / d / "summary.json")) for d in ("a", "b", "c")]
    assert full[0]["commands"] == full[1]["commands"]              # same seed, same summary
    # batched differently across processes (one batch of 12 trials; three of 4): the same trials to the
    # last bit (each trial's random streams and grid place are its own; the policy runs in fixed blocks)
    assert full[0]["commands"] == full[2]["commands"]
    for d in ("a", "c"):
        for f in ("heatmap.png", "command_area.png"):
            assert (tmp_path / d / f).stat().st_size > 1000
        rows = list(csv.DictReader(open(tmp_path / d / "commands.csv")))
        assert len(rows) == 6 and {"c_v", "error", "violations", "cycles"} <= set(rows[0])


def test_save_trials_writes_each_trials_draw_and_x_int_violations_reads_it(policy_dir, tmp_path):
    out = tmp_path / "t"
    r = evaluate_cli("--checkpoint", str(policy_dir), "--commands", "0.5,0.0;1.0,0.1;0.5,-0.2", "--trials", "3",
                     "--duration_s", "1.0", "--num_workers", "2", "--save_trials", "--out", str(out))
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    f = np.load(out / "trials.npz")
    assert f["x_int"].shape == (9, 35) and f["command"].shape == (9, 2)
    assert np.allclose(f["command"][3], [1.0, 0.1])                # trial j of command i at row 3 i + j
    assert np.all(f["x_int"] >= f["test_low"] - 1e-9) and np.all(f["x_int"] <= f["test_high"] + 1e-9)
    assert int(f["violated"].sum()) == summary["violations"]
    assert len(set(map(tuple, f["x_int"].round(6)))) == 9           # every trial its own draw
    r = run_script("x_int_violations.py", str(out / "trials.npz"))
    assert r.returncode == 0, r.stderr[-2000:]
    table = json.loads(r.stdout.strip().splitlines()[-1])
    assert table["trials"] == 9 and table["evaluations"] == 1
    assert {"payload_mass", "bushing_kp", "joint_kp", "com_shift[2]"} <= {row["parameter"] for row in table["rows"]}
    bad = run_script("x_int_violations.py", str(out / "summary.json"))
    assert bad.returncode != 0 and "save_trials" in bad.stderr and "Traceback" not in bad.stderr


def test_x_int_violations_finds_the_parameter_that_decides(tmp_path):
    """Synthetic trials violated exactly when the payload exceeds 2 kg: payload ranks first, its upper third
    of the test range is all violated and its lower third none."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import x_int_violations
    from papl.envs.domain_rand import DomainRandomizer
    cfg = load_config("papl")
    d = DomainRandomizer(cfg.domain_rand.params, "test")
    rng = np.random.default_rng(0)
    x = rng.uniform(d.test_low, d.test_high, size=(200, 35))
    names = [str(i) for i in range(35)]
    names[0] = "payload_mass"
    for i in range(1, 35):
        names[i] = f"other[{i}]"
    np.savez(tmp_path / "s.npz", x_int=x, violated=x[:, 0] > 2.0, x_int_names=np.array(names),
             train_low=d.train_low, train_high=d.train_high, test_low=d.test_low, test_high=d.test_high)
    table, n = x_int_violations.rows([str(tmp_path / "s.npz")], shuffles=5000)
    assert n["draws"] == 200 and n["evaluations"] == 1 and n["violated"] == int((x[:, 0] > 2.0).sum())
    top = table[0]
    assert top["parameter"] == "payload_mass" and top["corr"] > 0.7
    assert top["rate_high"] == 1.0 and top["rate_low"] == 0.0
    assert top["rate_inside"] == 0.0 and top["rate_outside"] > 0.4     # training range 0-1.5 kg; 2/3 expected
    assert top["p"] < 0.001 and top["p_adj"] < 0.01                  # the smallest p of 5000 shuffles: 1/5001
    assert sum(r["p_adj"] < 0.05 for r in table if r["p_adj"] is not None) == 1     # the others are noise
    # a second evaluation of the same draws (half the payload falls kept) pools by draw: 200 draws, not 400
    half = (x[:, 0] > 2.0) & (np.arange(200) % 2 == 0)
    np.savez(tmp_path / "t.npz", x_int=x, violated=half, x_int_names=np.array(names),
             train_low=d.train_low, train_high=d.train_high, test_low=d.test_low, test_high=d.test_high)
    table2, n2 = x_int_violations.rows([str(tmp_path / "s.npz"), str(tmp_path / "t.npz")], shuffles=500)
    assert n2["draws"] == 200 and n2["evaluations"] == 2
    assert n2["violated"] == (n["violated"] + half.sum()) / 2 and table2[0]["parameter"] == "payload_mass"
    np.savez(tmp_path / "u.npz", x_int=x[:50] + 0.01, violated=half[:50], x_int_names=np.array(names),
             train_low=d.train_low, train_high=d.train_high, test_low=d.test_low, test_high=d.test_high)
    _, n3 = x_int_violations.rows([str(tmp_path / "s.npz"), str(tmp_path / "u.npz")], shuffles=500)
    assert n3["draws"] == 250                                          # other draws add theirs


def test_x_int_violations_tests_another_outcome_and_leaves_its_nans_out(tmp_path):
    """--outcome: a continuous per-trial field (mounted_share) that falls with the lateral CoM shift; the trials
    where it is NaN (no CARVING reached) are left out, a second evaluation of the same draws averages with the
    first where both measured it, and an unknown field is an error that names the fields there are."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import x_int_violations
    from papl.envs.domain_rand import DomainRandomizer
    cfg = load_config("papl")
    d = DomainRandomizer(cfg.domain_rand.params, "test")
    x = np.random.default_rng(1).uniform(d.test_low, d.test_high, size=(120, 35))
    names = ["com_shift[1]"] + [f"other[{i}]" for i in range(1, 35)]
    share = (d.test_high[0] - x[:, 0]) / (d.test_high[0] - d.test_low[0])   # 1 at the low end, 0 at the high
    share[:20] = np.nan                                                 # never reached CARVING
    cols = dict(x_int=x, x_int_names=np.array(names), violated=np.zeros(120, bool),
                train_low=d.train_low, train_high=d.train_high, test_low=d.test_low, test_high=d.test_high)
    np.savez(tmp_path / "a.npz", mounted_share=share, **cols)
    table, n = x_int_violations.rows([str(tmp_path / "a.npz")], shuffles=500, outcome="mounted_share")
    assert n["draws"] == 100 and n["left_out"] == 20 and n["outcome"] == "mounted_share" and n["violated"] is None
    assert n["mean"] == pytest.approx(float(np.nanmean(share)), abs=1e-4)
    assert table[0]["parameter"] == "com_shift[1]" and table[0]["corr"] < -0.9
    assert table[0]["rate_low"] > table[0]["rate_high"]
    other = share.copy()
    other[:10] = 0.25                                                   # measured by the second evaluation only
    np.savez(tmp_path / "b.npz", mounted_share=other, **cols)
    _, n2 = x_int_violations.rows([str(tmp_path / "a.npz"), str(tmp_path / "b.npz")], shuffles=100,
                                  outcome="mounted_share")
    assert n2["draws"] == 110 and n2["left_out"] == 10 and n2["evaluations"] == 2
    with pytest.raises(ValueError, match="no per-trial field 'nope'.*mounted_share"):
        x_int_violations.rows([str(tmp_path / "a.npz")], shuffles=10, outcome="nope")


def test_compare_evals_pairs_trials_and_tests_the_discordant_ones(tmp_path):
    """Two synthetic evaluations of the same draws: B keeps 9 trials A loses and loses 1 A keeps; the sign
    test on 9 against 1 (p = 2 * 11 / 1024) and the Wilson intervals are the textbook values."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    import compare_evals
    cmd = np.repeat([[0.5, 0.0], [1.0, 0.3]], 10, axis=0)
    x = np.random.default_rng(0).uniform(size=(20, 35))
    va = np.zeros(20, bool); va[:9] = True                           # A loses trials 0-8 (command 0)
    vb = np.zeros(20, bool); vb[12] = True                           # B loses trial 12 (command 1)
    for name, v in (("a", va), ("b", vb)):
        (tmp_path / name).mkdir()
        np.savez(tmp_path / name / "trials.npz", command=cmd, violated=v, x_int=x)
    res = compare_evals.compare(compare_evals.load(str(tmp_path / "a")), compare_evals.load(str(tmp_path / "b")))
    t = res["total"]
    assert (t["kept_a"], t["kept_b"], t["a_only"], t["b_only"]) == (11, 19, 1, 9)
    assert t["p_sign"] == round(2 * 11 / 1024, 4)
    assert [(r["c_v"], r["kept_a"], r["kept_b"]) for r in res["commands"]] == [(0.5, 1, 10), (1.0, 10, 9)]
    lo, hi = compare_evals.wilson(11, 20)                           # 0.55 of 20: 0.342-0.742
    assert abs(lo - 0.342) < 0.001 and abs(hi - 0.742) < 0.001
    assert compare_evals.sign_test(0, 0) == 1.0 and compare_evals.sign_test(5, 5) == 1.0
    assert res["fields"] == []                                      # the synthetic files hold no behaviour field
    shift = np.linspace(0.1, 0.3, 20)                               # B mounts more in every trial
    share = np.full(20, 0.2); share[3] = np.nan                     # trial 3: no mount in A
    np.savez(tmp_path / "a" / "trials.npz", command=cmd, violated=va, x_int=x, mounted_share=share, cycles=np.ones(20))
    np.savez(tmp_path / "b" / "trials.npz", command=cmd, violated=vb, x_int=x, mounted_share=0.2 + shift,
             cycles=np.ones(20) + np.where(np.arange(20) % 2, 1.0, -1.0))
    fields = {f["field"]: f for f in compare_evals.compare(compare_evals.load(str(tmp_path / "a")),
                                                           compare_evals.load(str(tmp_path / "b")))["fields"]}
    m = fields["mounted_share"]
    assert m["trials"] == 19 and m["mean_a"] == 0.2 and m["p_permutation"] < 0.001   # 19 positive differences
    assert fields["cycles"]["mean_b"] == 1.0 and fields["cycles"]["p_permutation"] > 0.5   # +-1 alternating
    assert compare_evals.permutation_p(np.array([])) != compare_evals.permutation_p(np.array([]))   # NaN
    # the windows the trials fell in: A falls in the dismount (phase pi) in trials 0-8, B once in PUSHING
    phase_a = np.where(va, math.pi, np.nan)
    phase_b = np.where(vb, 1.5 * math.pi, np.nan)
    np.savez(tmp_path / "a" / "trials.npz", command=cmd, violated=va, x_int=x, violation_phase=phase_a)
    np.savez(tmp_path / "b" / "trials.npz", command=cmd, violated=vb, x_int=x, violation_phase=phase_b)
    w = {r["window"]: r for r in compare_evals.compare(compare_evals.load(str(tmp_path / "a")),
                                                       compare_evals.load(str(tmp_path / "b")))["windows"]}
    assert list(w) == ["carving", "dismount", "pushing", "mount"]
    assert (w["dismount"]["fell_a"], w["dismount"]["fell_b"], w["dismount"]["a_only"]) == (9, 0, 9)
    assert w["dismount"]["p_sign"] == round(2 / 512, 4)             # 9 against 0
    assert (w["pushing"]["fell_b"], w["pushing"]["b_only"], w["carving"]["fell_a"]) == (1, 1, 0)
    np.savez(tmp_path / "b" / "trials.npz", command=cmd, violated=vb, x_int=x + 0.1)   # other draws
    r = run_script("compare_evals.py", str(tmp_path / "a"), str(tmp_path / "b"))
    assert r.returncode != 0 and "not paired" in r.stderr and "Traceback" not in r.stderr
    r = run_script("compare_evals.py", str(tmp_path / "a"), str(tmp_path))
    assert r.returncode != 0 and "save_trials" in r.stderr and "Traceback" not in r.stderr
    # --ignore: an intervention on one parameter (its column fixed in B) pairs on the other draws only
    from papl.envs.domain_rand import X_INT_NAMES
    names = np.array(X_INT_NAMES)
    fixed = x.copy()
    fixed[:, list(names).index("restitution")] = 0.15
    np.savez(tmp_path / "a" / "trials.npz", command=cmd, violated=va, x_int=x, x_int_names=names)
    np.savez(tmp_path / "b" / "trials.npz", command=cmd, violated=vb, x_int=fixed, x_int_names=names)
    with pytest.raises(ValueError, match="not paired"):
        compare_evals.compare(compare_evals.load(str(tmp_path / "a")), compare_evals.load(str(tmp_path / "b")))
    res = compare_evals.compare(compare_evals.load(str(tmp_path / "a")), compare_evals.load(str(tmp_path / "b")),
                                ["restitution"])
    assert (res["total"]["a_only"], res["total"]["b_only"]) == (1, 9)
    with pytest.raises(ValueError, match="not paired"):         # com_shift is not ignored: other draws there
        fixed[:, list(names).index("com_shift[1]")] += 0.01
        np.savez(tmp_path / "b" / "trials.npz", command=cmd, violated=vb, x_int=fixed, x_int_names=names)
        compare_evals.compare(compare_evals.load(str(tmp_path / "a")), compare_evals.load(str(tmp_path / "b")), ["restitution"])
    r = run_script("compare_evals.py", str(tmp_path / "a"), str(tmp_path / "b"), "--ignore", "bounce")
    assert r.returncode != 0 and "unknown parameter 'bounce'" in r.stderr


@pytest.mark.parametrize("args, message", [
    (["--checkpoint", "/nonexistent/run"], "checkpoint not found"),
    (["--commands", "0.5;1"], "--commands"),
    (["--commands", "3.0,0.0"], "outside the task's ranges"),
    (["--task", "papl_no_film", "--commands", "0.5,0.0"], "does not match the network"),
    (["--device", "cuda", "--commands", "0.5,0.0"], "CUDA"),
])
def test_bad_input_is_a_one_line_error(policy_dir, args, message):
    if "--checkpoint" not in args:
        args = ["--checkpoint", str(policy_dir), *args]
    r = evaluate_cli(*args, "--trials", "1", "--duration_s", "0.1", check=False)
    if "CUDA" == message:
        import torch
        if torch.cuda.is_available():
            pytest.skip("this machine has CUDA")
    assert r.returncode != 0
    assert message in r.stderr and "Traceback" not in r.stderr, r.stderr[-2000:]


def _untrained(task, d):
    return untrained_policy(task, d)


def test_ablate_writes_one_table_and_an_overlay(policy_dir, tmp_path):
    other = _untrained("papl_no_film", tmp_path / "nofilm")
    r = run_script("ablate.py", "--runs", f"papl={policy_dir}",
                   f"papl_no_film={other}", "--commands", "0.5,0.0;1.0,0.3", "--trials", "1", "--duration_s",
                   "0.3", "--out", str(tmp_path / "abl"))
    assert r.returncode == 0, r.stderr[-3000:]
    table = json.loads(r.stdout.strip().splitlines()[-1])
    assert [row["task"] for row in table["rows"]] == ["papl", "papl_no_film"]
    assert json.load(open(tmp_path / "abl" / "table.json")) == table
    md = open(tmp_path / "abl" / "table.md").read()
    assert "papl_no_film" in md and "area_0.3" in md
    assert (tmp_path / "abl" / "command_area.png").stat().st_size > 1000
    assert (tmp_path / "abl" / "papl_no_film" / "summary.json").is_file()
    bad = run_script("ablate.py", "--runs", f"papl_x={other}")
    assert bad.returncode != 0 and "unknown task 'papl_x'" in bad.stderr and "Traceback" not in bad.stderr


def test_analyze_modes_writes_the_figure_and_the_arrays(policy_dir, tmp_path):
    r = run_script("analyze_modes.py", "--checkpoint",
                   str(policy_dir), "--duration_s", "2", "--num_envs", "2", "--max_points", "60", "--out",
                   str(tmp_path / "m"))
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["steps_recorded"] == 200 and s["points_embedded"] == 60
    z = np.load(tmp_path / "m" / "modes.npz")
    assert z["actions"].shape == (200, 12) and z["o_prop"].shape == (200, 29) and z["tsne_actions"].shape == (60, 2)
    assert set(np.unique(z["modes"])) <= {CARVING, PUSHING, TRANSITION}
    assert (tmp_path / "m" / "tsne.png").stat().st_size > 1000


def test_criteria_summary_reads_the_three_folders(tmp_path):
    """scripts/criteria_summary.py: one JSON line per prefix from eval_criteria.sh's folders."""
    head = ("c_v,c_omega,trials,violations,error,mean_speed_pushing,mean_yaw_rate_carving,feet_on_deck_carving,"
            "left_feet_ground_pushing,cycles\n")
    (tmp_path / "x_criteria").mkdir(); (tmp_path / "x_carving").mkdir()
    (tmp_path / "x_criteria" / "commands.csv").write_text(head + "0.5,0.3,10,2,0.25,0.4,0.2,3.9,0.5,3.2\n"
                                                          + "1.0,0.0,10,10,,,,,,0.0\n")
    (tmp_path / "x_carving" / "commands.csv").write_text(head + "1.0,0.3,10,1,0.1,,0.25,4.0,,0.0\n")
    r = run_script("criteria_summary.py", str(tmp_path / "x"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["ok_total"] == 8 and out["of_total"] == 20
    assert out["criteria"][0]["left_feet_ground_pushing"] == 0.5 and out["criteria"][1]["error"] is None
    assert out["carving"][0]["mean_yaw_rate_carving"] == 0.25 and "pushing" not in out
    (tmp_path / "ev").mkdir()                                           # an evaluate.py folder itself
    (tmp_path / "ev" / "commands.csv").write_text(head + "0.5,-0.3,10,3,0.18,0.6,-0.13,3.8,0.6,3.1\n")
    r = run_script("criteria_summary.py", str(tmp_path / "ev"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["ok_total"] == 7 and out["criteria"][0]["yaw_rate_carving"] == -0.13 and "carving" not in out
    # --issue: issue 11's criteria counted over the command-seeds of every folder (x_criteria's two, ev's one)
    r = run_script("criteria_summary.py", str(tmp_path / "x"), str(tmp_path / "ev"), "--issue")
    assert r.returncode == 0, r.stderr
    issue = json.loads(r.stdout.strip().splitlines()[-1])["issue11"]
    assert issue["command_seeds"] == 3 and issue["kept_8_of_10"] == 1 and issue["kept_range"] == [0.0, 8.0]
    assert issue["error_below_0.3"] == 2 and issue["cycles_3"] == 2 and issue["feet_on_deck_carving_3.5"] == 2
    assert issue["left_feet_ground_pushing_0.3"] == 2 and issue["yaw_sign"] == [2, 2]     # +0.3 turns +, -0.3 turns -
    r = run_script("criteria_summary.py", str(tmp_path / "typo"))
    assert r.returncode == 2 and "no evaluation under" in r.stderr
    r = subprocess.run(["bash", "scripts/eval_criteria.sh"], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 2 and "usage" in r.stderr


def test_eval_paired_names_its_bad_input(tmp_path):
    """scripts/eval_paired.sh stops before any evaluation on a missing argument, checkpoint or malformed REFS."""

    def sh(*args, **env):
        return subprocess.run(["bash", "scripts/eval_paired.sh", *args], capture_output=True, text=True, cwd=ROOT,
                              timeout=60, env={**os.environ, "TMPDIR": str(tmp_path), **env})
    r = sh()
    assert r.returncode == 2 and "usage" in r.stderr
    r = sh(str(tmp_path / "model_1.pt"), "x")
    assert r.returncode == 2 and "no checkpoint at" in r.stderr
    (tmp_path / "model_1.pt").write_bytes(b"")
    r = sh(str(tmp_path / "model_1.pt"), "x", "0", REFS="docs/results/session27_hop50_5400_test")
    assert r.returncode == 2 and "is not NAME=DIR" in r.stderr
    for jobs in ("0", "two", "-1"):
        r = sh(str(tmp_path / "model_1.pt"), "x", "0", JOBS=jobs)
        assert r.returncode == 2 and "JOBS must be a positive integer" in r.stderr


def test_in_blocks_makes_each_row_independent_of_its_batch():
    import torch
    from papl.eval.tracking import in_blocks
    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(48, 256), torch.nn.ELU(), torch.nn.Linear(256, 12))
    x = torch.randn(37, 48)
    whole = in_blocks(net, x, block=8)
    assert whole.shape == (37, 12)
    assert torch.allclose(whole, net(x), atol=1e-5)                   # the same function
    for idx in (torch.arange(5), torch.arange(13, 37), torch.randperm(37)[:11]):
        assert torch.equal(in_blocks(net, x[idx], block=8), whole[idx])  # to the bit, whatever the batch
    tag = np.arange(37) % 3                                            # row arguments split alongside
    mean, std = in_blocks(lambda o, t: (net(o), torch.as_tensor(t)[:, None] * 1.0), x, tag, block=8)
    assert torch.equal(mean, whole) and torch.equal(std[:, 0], torch.as_tensor(tag) * 1.0)


# ------------------------------------------------------------------ scripts/trace_ride.py
def test_mount_events_pair_each_push_end_with_the_next_carving_start():
    """TrialAccumulator.mount_events (trace_ride.py's mounts): the last push's end before a CARVING start,
    with the deck speeds at both and the feet on the deck there; none once the trial is violated."""
    T, P, C = TRANSITION, PUSHING, CARVING
    mode = [P, P, T, C, C, T, P, T, T]
    speed = [0.1, 0.7, 0.5, 0.6, 0.6, 0.0, 0.9, 0.2, 0.0]
    feet = [2, 2, 3, 4, 4, 2, 2, 2, 2]

    def ride(violate_at=None):
        acc = TrialAccumulator(np.array([[1.0, 0.0]]), dt=0.02)
        for k, (m, v, f) in enumerate(zip(mode, speed, feet)):
            if k == violate_at:
                acc.violate(np.array([True]))
            on = np.zeros((1, 4), bool); on[0, :f] = True
            acc.update(np.array([m]), np.array([v]), np.zeros(1), on, ~on, np.zeros((1, 2)))
        return acc.mount_events
    m = ride()
    assert len(m) == 1                                               # the second push never reaches CARVING
    assert (m[0]["trial"], m[0]["push_end_step"], m[0]["carving_start_step"], m[0]["feet_on_deck"]) == (0, 1, 3, 4)
    assert (m[0]["speed_push_end"], m[0]["speed_carving_start"]) == (0.7, 0.6)
    assert ride(violate_at=2) == []                                  # violated before CARVING: no mount


def test_trace_ride_cli_prints_the_timeline_and_names_a_bad_command(policy_dir, tmp_path):
    r = run_script("trace_ride.py", "--checkpoint", str(policy_dir), "--trials", "2", "--duration_s", "1",
                   "--out", str(tmp_path / "t.npz"))
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["trials"] == 2 and summary["command"] == [1.0, 0.0]
    arrays = np.load(tmp_path / "t.npz")
    steps, trials = arrays["deck_speed"].shape                      # 1 s = 50 steps, fewer if both trials fell
    assert trials == 2 and arrays["violated"].dtype == bool
    assert steps == 50 or (steps < 50 and arrays["violated"][-1].all())
    bad = run_script("trace_ride.py", "--checkpoint", str(policy_dir), "--command", "0.5,0.0;1.0,0.0")
    assert bad.returncode == 2 and "one command" in bad.stderr and "Traceback" not in bad.stderr


def test_trace_ride_feet_prints_each_trials_draw_and_its_feet(policy_dir):
    """--feet START,END: a block per trial headed by its draw (the protocol's Table I draw of that trial, as
    evaluate.py's trials.npz has it), one row per --feet_every_s with a D/g/. code per foot; a bad span is an error."""
    r = run_script("trace_ride.py", "--checkpoint", str(policy_dir), "--trials", "2", "--duration_s", "0.6",
                   "--feet", "0.1,0.5", "--feet_every_s", "0.2")
    assert r.returncode == 0, r.stderr[-3000:]
    lines = r.stdout.splitlines()
    heads = [ln for ln in lines if ln.startswith("feet: trial ")]
    assert len(heads) == 2 and all("com_shift[1]" in h and "friction" in h for h in heads)
    rows = [ln for ln in lines if ln.startswith("  t ") and "feet " in ln]
    assert 2 <= len(rows) <= 6                                       # 0.1 .. 0.5 s every 0.2 s, per living trial
    assert all(len(ln.split("feet ")[1].split()[0]) == 4 and set(ln.split("feet ")[1].split()[0]) <= set("Dg.")
               for ln in rows)
    assert all(len(ln.split("calf ")[1].split()[0]) == 4 and set(ln.split("calf ")[1].split()[0]) <= set("C.")
               for ln in rows)                                          # which calves touch the board
    bad = run_script("trace_ride.py", "--checkpoint", str(policy_dir), "--feet", "2,1")
    assert bad.returncode == 2 and "--feet takes START,END" in bad.stderr and "Traceback" not in bad.stderr


def test_trace_ride_window_speeds_read_each_complete_pass_of_a_living_trial():
    """trace_ride.window_speeds: the deck speed at the first and the last step of each complete pass through
    a window; a pass cut by the ride's start or end, or ending after the trial violated, is not counted."""
    window_speeds = script_module("trace_ride").window_speeds
    # trial 0: the ride starts inside the dismount (0.9 pi, cut), then PUSHING once, then the mount (cut at the end)
    ph = np.array([0.9, 1.0, 1.3, 1.5, 1.7, 1.9]) * np.pi
    phase = np.stack([ph, ph], 1)
    speed = np.stack([np.arange(6) * 0.1, np.arange(6) * 0.2], 1)
    violated = np.zeros((6, 2), bool)
    violated[4:, 1] = True                                            # trial 1 violates in PUSHING's last step
    speed[3, 0] = -0.1                                                # the board stopped mid-pass
    w = window_speeds(phase, speed, violated)
    assert w["pushing"] == {"passes": 1, "start": pytest.approx(0.2), "lowest": pytest.approx(-0.1), "end": pytest.approx(0.4)}
    assert w["dismount"]["passes"] == 0 and w["mount"]["passes"] == 0 and w["dismount"]["start"] is None


# ------------------------------------------------------------------ scripts/trace_falls.py
def _falls_module():
    return script_module("trace_falls")


def test_fall_records_read_the_last_step_before_each_violation_and_its_side():
    tf = _falls_module()
    steps, n, dt = 120, 4, 0.02
    trace = {k: np.zeros((steps, n)) for k in tf.TRACE_KEYS}
    trace["ended"] = np.zeros((steps, n), bool)
    trace["phase"][:] = 1.5 * math.pi                     # PUSHING's window
    trace["trunk_roll"][:, 0] = np.linspace(0.0, 0.8, steps)          # trial 0 tips to its right (left side up)
    trace["trunk_roll"][:, 2] = -0.6                                   # trial 2 to its left
    trace["ended"][100, 0] = trace["ended"][110, 0] = True            # only the first end counts
    trace["ended"][80, 2] = True
    trace["ended"][0, 3] = True                                        # ended on its first step: no step before it
    trace["trunk_roll"][100, 0] = -1.0                                 # the reset's frame, not read
    trace["deck_roll"][:, 0] = np.arange(steps) * 0.001
    falls = tf.fall_records(trace, dt, np.array([-0.09, 0.0, 0.08, 0.0]), np.array(["overturn", "", "board_flip", "x"]))
    assert [r["trial"] for r in falls] == [0, 2]                       # trial 1 never ends
    r0, r2 = falls
    assert r0["side"] == "right" and r2["side"] == "left"
    assert r0["step"] == 100 and r0["window"] == "pushing" and r0["cause"] == "overturn"
    assert r0["last"]["trunk_roll"] == pytest.approx(0.8 * 99 / 119)
    assert r0["last"]["deck_roll"] == pytest.approx(0.099)
    assert r0["1s"]["deck_roll"] == pytest.approx(0.049)               # 50 steps before the last
    assert r0["0.5s"]["deck_roll"] == pytest.approx(0.074)
    s = tf.summarize_falls(falls, np.array([-0.09, 0.0, 0.08, 0.0]), -0.1, 0.1)
    assert s["violations"] == 2 and s["trials_by_third"] == {"right": 1, "middle": 2, "left": 1}
    assert s["by_side_window"]["right"]["pushing"] == 1 and s["by_side_window"]["left"]["pushing"] == 1
    assert s["by_side_third"]["right"]["right"] == 1 and s["by_side_third"]["left"]["left"] == 1
    assert s["means"]["left"]["trunk_roll@last"] == pytest.approx(-0.6)


def test_trunk_roll_is_positive_when_the_robot_tips_to_its_right():
    """trace_falls' side: the body's left axis (y) rising, i.e. the trunk tipping to the robot's right."""
    from papl.utils.rotations import matrix_to_euler
    a = 0.3
    R = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])   # +a about x
    assert matrix_to_euler(R)[0] == pytest.approx(a) and (R @ [0, 1, 0])[2] > 0


def test_trace_falls_cli_tables_every_violation_and_names_a_bad_command(policy_dir, tmp_path):
    r = run_script("trace_falls.py", "--checkpoint", str(policy_dir), "--commands", "1.0,0.0", "--trials", "3",
                   "--duration_s", "2", "--out", str(tmp_path / "f.npz"), "--trace_out", str(tmp_path / "t.npz"))
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["trials"] == 3 and summary["com_y_range"] == [-0.1, 0.1]
    counted = sum(sum(w.values()) for w in summary["by_side_window"].values())
    assert counted == summary["violations"] == len(json.loads(str(np.load(tmp_path / "f.npz")["falls"])))
    trace = np.load(tmp_path / "t.npz")                   # every trial's steps (up to 2 s of dt steps), 3 trials
    n, steps = trace["phase"].shape[0], int(round(2.0 / float(trace["dt"])))
    assert 0 < n <= steps
    for key in ("deck_roll", "trunk_roll", "feet_on_deck", "ended"):
        assert trace[key].shape == (n, 3)
    assert trace["x_int"].shape == (3, len(trace["x_int_names"]))
    ended = trace["ended"].astype(bool).any(0)
    assert int(ended.sum()) == summary["violations"]       # a trial that ended is a violation
    assert n == steps or ended.all()                       # the ride stops early only once every trial has ended
    assert sum(summary["trials_by_third"].values()) == 3
    bad = run_script("trace_falls.py", "--checkpoint", str(policy_dir), "--commands", "9.0,0.0")
    assert bad.returncode == 2 and "outside" in bad.stderr and "Traceback" not in bad.stderr


# ------------------------------------------------------------------ scripts/hop_timing.py
def _synthetic_hops():
    """Three trials, 100 steps a cycle from phi_0 = pi for 2.5 cycles: 0 hops at 1.6 pi every cycle and never
    falls; 1 never hops and ends at 1.9 pi of cycle 0; 2 hops at 1.65 pi and ends at 0.3 pi after it (2.3 pi)."""
    steps = 250
    cum = 1.0 + 2.0 * np.arange(steps) / 100.0             # units of pi, from pi
    phase = np.repeat((np.mod(cum, 2.0) * math.pi)[:, None], 3, 1)
    feet = np.full((steps, 3), 2)
    ended = np.zeros((steps, 3), bool)
    u = np.mod(cum - 0.2, 2.0) + 0.2                       # in [0.2, 2.2): hop windows at 1.6-2.2 and 0.2
    feet[(u >= 1.6) | (u < 0.8), 0] = 4
    ended[int(np.searchsorted(cum, 1.9)), 1] = True
    k = int(np.searchsorted(cum, 1.65)); feet[k:, 2] = 4
    ended[int(np.searchsorted(cum, 2.3)), 2] = True
    return phase, feet, ended


def test_hop_timing_reads_each_cycles_hop_and_fall():
    m = script_module("hop_timing")
    recs = m.hop_cycles(*_synthetic_hops())
    t0 = [r for r in recs if r["trial"] == 0]
    assert [r["cycle"] for r in t0] == [0, 1] and not any(r["fell"] for r in t0)   # cycle 2's 2.6 pi is not reached
    assert all(r["hop"] == pytest.approx(1.6, abs=0.021) for r in t0)
    (t1,) = [r for r in recs if r["trial"] == 1]
    assert math.isnan(t1["hop"]) and t1["fell"] and t1["cycle"] == 0
    (t2,) = [r for r in recs if r["trial"] == 2]
    assert t2["hop"] == pytest.approx(1.65, abs=0.021) and t2["fell"]
    s = m.summarize(recs)
    assert s["cycles"] == 4 and s["fell"] == 2 and s["by_hop_phase_pi"]["none"] == {"cycles": 1, "fell": 1}
    assert s["by_hop_phase_pi"]["1.6"] == {"cycles": 3, "fell": 1} and s["by_cycle"]["1"] == {"cycles": 1, "fell": 0}
    with pytest.raises(ValueError, match="one shape"):
        m.hop_cycles(np.zeros((5, 2)), np.zeros((5, 3)), np.zeros((5, 2)))


def test_hop_timing_precursors_average_each_field_over_the_cycles_window():
    """--precursors: a field's mean over [lo, hi) pi of each record's own cycle, set apart for the fallen cycles."""
    m = script_module("hop_timing")
    phase, feet, ended = _synthetic_hops()
    cum = 1.0 + 2.0 * np.arange(len(phase)) / 100.0
    roll = np.zeros(phase.shape)
    roll[:, 1] = 0.3                                       # trial 1 (falls in cycle 0) leans throughout
    roll[(cum >= 3.3) & (cum < 3.6), 0] = 0.1              # trial 0 leans in cycle 1's window only
    roll[(cum >= 1.3) & (cum < 1.45), 2] = 0.2             # trial 2: half of cycle 0's window
    recs = m.hop_cycles(phase, feet, ended, 3, {"deck_roll": roll}, (1.3, 1.6))
    by = {(r["trial"], r["cycle"]): r["deck_roll"] for r in recs}
    assert by[(0, 0)] == 0.0 and by[(0, 1)] == pytest.approx(0.1) and by[(1, 0)] == pytest.approx(0.3)
    assert by[(2, 0)] == pytest.approx(0.1, abs=0.01)
    pre = m.precursors(recs, ["deck_roll"])["deck_roll"]
    assert pre["fell_mean"] == pytest.approx(0.2, abs=0.01) and pre["kept_mean"] == pytest.approx(0.05)
    assert sum(q["cycles"] for q in pre["by_quartile"]) == 4 and sum(q["fell"] for q in pre["by_quartile"]) == 2
    assert pre["by_quartile"][3] == {"cycles": 1, "fell": 1}          # the largest roll: trial 1's fall


def test_hop_timing_profile_averages_each_group_in_each_bin():
    """--profile: a field's mean per phase bin over the kept cycles, those fallen after a hop and those fallen
    without one; a group's bins after its cycles ended are NaN."""
    m = script_module("hop_timing")
    phase, feet, ended = _synthetic_hops()
    cum = 1.0 + 2.0 * np.arange(len(phase)) / 100.0
    roll = np.zeros(phase.shape)
    roll[:, 1] = 0.3                                       # trial 1 falls without a hop (at 1.9 pi)
    roll[cum >= 1.7, 2] = -0.2                             # trial 2 falls after its hop (at 1.65 pi)
    trace = {"phase": phase, "feet_on_deck": feet, "ended": ended, "deck_roll": roll}
    pr = m.profile([trace], 3, 1.4, 2.2, 0.2)
    assert pr["bins"] == [1.4, 1.6, 1.8, 2.0]
    assert pr["kept"]["cycles"] == 2 and pr["fell_after_hop"]["cycles"] == 1 and pr["fell_no_hop"]["cycles"] == 1
    assert pr["kept"]["deck_roll"] == [0.0, 0.0, 0.0, 0.0]
    assert pr["fell_no_hop"]["deck_roll"][:3] == [pytest.approx(0.3)] * 3 and math.isnan(pr["fell_no_hop"]["deck_roll"][3])
    after = pr["fell_after_hop"]["deck_roll"]
    assert after[0] == 0.0 and after[1] == pytest.approx(-0.1) and after[2] == after[3] == pytest.approx(-0.2)


def test_hop_timing_cli_names_a_file_that_is_not_a_trace(tmp_path):
    phase, feet, ended = _synthetic_hops()
    np.savez(tmp_path / "t.npz", phase=phase, feet_on_deck=feet, ended=ended)
    r = run_script("hop_timing.py", str(tmp_path / "t.npz"))
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout.strip().splitlines()[-1])["fell"] == 2
    np.savez(tmp_path / "x.npz", phase=phase)
    bad = run_script("hop_timing.py", str(tmp_path / "x.npz"))
    assert bad.returncode == 2 and "trace_falls.py --trace_out" in bad.stderr and "Traceback" not in bad.stderr
    pre = run_script("hop_timing.py", str(tmp_path / "t.npz"), "--precursors", "1.3,1.6")
    assert pre.returncode == 0 and json.loads(pre.stdout.strip().splitlines()[-1])["precursor_window_pi"] == [1.3, 1.6]
    for w in ("1.6,1.3", "1.3", "0.1,1.0", "a,b"):
        bad = run_script("hop_timing.py", str(tmp_path / "t.npz"), "--precursors", w)
        assert bad.returncode == 2 and "--precursors must be LO,HI" in bad.stderr and "Traceback" not in bad.stderr
    prof = run_script("hop_timing.py", str(tmp_path / "t.npz"), "--profile", "1.4,2.2,0.2")
    assert prof.returncode == 0 and json.loads(prof.stdout.strip().splitlines()[-1])["profile"]["bins"] == [1.4, 1.6, 1.8, 2.0]
    for w in ("1.4,2.2", "1.4,2.2,0", "1.4,2.2,1.0", "2.2,1.4,0.1"):
        bad = run_script("hop_timing.py", str(tmp_path / "t.npz"), "--profile", w)
        assert bad.returncode == 2 and "--profile must be LO,HI,STEP" in bad.stderr and "Traceback" not in bad.stderr


# ------------------------------------------------------------------ scripts/reward_by_stance.py
def _stance_module():
    return script_module("reward_by_stance")


def test_discounted_returns_stop_at_each_trials_first_fall():
    rs = _stance_module()
    reward = np.array([[1.0, 1.0], [1.0, 1.0], [-5.0, 1.0], [7.0, 1.0]])
    ended = np.zeros((4, 2), bool)
    ended[2, 0] = ended[3, 0] = True                       # trial 0 falls at step 2 (step 3 is its reset's life)
    G, alive = rs.discounted_returns(reward, ended, 0.5)
    assert alive[:, 0].tolist() == [True, True, True, False] and alive[:, 1].all()
    assert G[2, 0] == pytest.approx(-5.0) and G[1, 0] == pytest.approx(1 - 2.5) and G[0, 0] == pytest.approx(1 + 0.5 * (1 - 2.5))
    assert G[3, 0] == 0.0
    assert G[0, 1] == pytest.approx(1 + 0.5 + 0.25 + 0.125)


def test_split_by_stance_groups_the_steps_by_window_and_feet_on_the_deck():
    rs = _stance_module()
    T, N, dt = 10, 2, 0.02
    rec = {"reward": np.ones((T, N)), "feet_on_deck": np.zeros((T, N)), "phase": np.full((T, N), 0.5 * math.pi),
           "term/a": np.zeros((T, N))}
    rec["feet_on_deck"][:, 1] = 4                           # trial 1 on the deck, trial 0 beside it; both CARVING
    rec["reward"][:, 1] = 2.0
    rec["term/a"][:, 1] = 0.5
    ended = np.zeros((T, N), bool)
    ended[4, 0] = True                                      # trial 0's first life: steps 0-4
    out = rs.split_by_stance(rec, ended, dt, 0.0, 2 * dt)
    c = out["carving"]
    assert c["0-1"]["steps"] == 5 and c["3-4"]["steps"] == 10 and c["2"]["steps"] == 0
    assert c["3-4"]["share"] == pytest.approx(10 / 15) and c["3-4"]["reward"] == pytest.approx(2.0)
    assert c["0-1"]["falls_per_s"] == pytest.approx(1 / (5 * dt)) and c["3-4"]["falls_per_s"] == 0.0
    assert c["3-4"]["terms"]["a"] == pytest.approx(0.5) and c["3-4"]["G"] == pytest.approx(2.0)   # gamma 0: G = r
    assert c["3-4"]["G_steps"] == 8                         # the last 2 steps lack the horizon
    assert out["pushing"]["0-1"]["steps"] == 0


def test_reward_by_stance_cli_counts_each_trial_s_steps_once_and_names_a_bad_horizon(policy_dir):
    r = run_script("reward_by_stance.py", "--checkpoint", str(policy_dir), "--commands", "1.0,0.0", "--trials", "2",
                   "--duration_s", "1", "--horizon_s", "0.2")
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["trials"] == 2 and summary["gamma"] == pytest.approx(0.99)
    counted = sum(row["steps"] for rows in summary["windows"].values() for row in rows.values())
    steps = int(round(1.0 / summary["dt"]))
    assert 0 < counted <= 2 * steps                         # each trial's steps up to its first fall, once
    assert counted == 2 * steps or summary["first_lives_ended"] > 0
    bad = run_script("reward_by_stance.py", "--checkpoint", str(policy_dir), "--duration_s", "2", "--horizon_s", "3")
    assert bad.returncode == 2 and "horizon_s" in bad.stderr and "Traceback" not in bad.stderr


def test_reward_recorder_keeps_the_terms_that_sum_to_the_env_s_reward():
    """Unclipped, the reward is the sum of the scaled terms: the recorder's terms must add up to what step()
    returned, per environment, the feet and phase those of the same step."""
    import torch
    from papl.config import load_config
    from papl.envs.skate_env import SkateEnv
    rs = _stance_module()
    env = SkateEnv(load_config("papl", {"rewards": {"only_positive_rewards": False}}), num_envs=3)
    try:
        rec = rs.RewardRecorder(env)
        env.reset()
        returned = []
        for _ in range(5):
            _, rew, _, _ = env.step(torch.zeros(3, 12))
            returned.append(np.asarray(rew, float))
        a = rec.arrays()
        assert a["reward"].shape == (5, 3)
        np.testing.assert_allclose(a["reward"], np.stack(returned), rtol=1e-6, atol=1e-6)
        terms = sum(a[k] for k in a if k.startswith("term/"))
        np.testing.assert_allclose(terms, a["reward"], rtol=1e-6, atol=1e-6)
        assert a["feet_on_deck"].max() <= 4 and np.isfinite(a["phase"]).all()
    finally:
        env.close()


# ------------------------------------------------------------------ scripts/fall_phases.py
def test_fall_phases_bins_the_violations_of_saved_trials(tmp_path):
    d = tmp_path / "ev"
    d.mkdir()
    np.savez(d / "trials.npz", violated=np.array([True, False, True, True]),
             violation_phase=np.array([1.75, np.nan, 3.75, 0.05]) * np.pi, violation_time_s=np.array([3.7, np.nan, 13.8, 20.1]))
    (d / "summary.json").write_text(json.dumps({"protocol": {"phase_period": 10.0}}))
    r = run_script("fall_phases.py", d, "--bin", "0.5")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["violations"] == 3 and s["trials"] == 4
    assert s["by_cycle"] == {"0": 1, "1": 1, "2": 1}                     # t 3.7, 13.8, 20.1 s of T_phi = 10 s
    assert [b["violations"] for b in s["bins"]] == [1, 0, 0, 2]         # 0.05 pi; 1.75 pi and 3.75 pi = 1.75 pi
    assert [b["window"] for b in s["bins"]] == ["carving", "carving", "pushing", "pushing"]   # of each middle
    assert s["by_occurrence"]["pushing"] == {"-1": 2}                  # no phase0 in summary.json: unknown
    assert run_script("fall_phases.py", d, "--bin", "0.3").returncode == 1
    # the protocol's phi_0 = pi (in the dismount window): a fall at 1.74 pi (t 3.7 s) is the first push's, at
    # 1.76 pi (13.8 s) the second's, at 1.02 pi (t 20.1 s) the second dismount from a rolling deck (the first at
    # ~9 s; the one the clock started in is occurrence 0), and at 1.1 pi (t 0.5 s) that start's own
    np.savez(d / "trials.npz", violated=np.array([True, True, True, True]),
             violation_phase=np.array([1.74, 1.76, 1.02, 1.1]) * np.pi, violation_time_s=np.array([3.7, 13.8, 20.1, 0.5]))
    (d / "summary.json").write_text(json.dumps({"protocol": {"phase_period": 10.0, "phase0": np.pi, "hold_phase": None}}))
    r = run_script("fall_phases.py", d)
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["by_occurrence"]["pushing"] == {"1": 1, "2": 1} and s["by_occurrence"]["dismount"] == {"0": 1, "2": 1}
    assert s["by_occurrence"]["carving"] == {} and s["by_occurrence"]["mount"] == {}
    # a fall recorded at 1.801 pi (the mount window) whose time says 1.799 pi (t 3.995 s) is the first mount's
    np.savez(d / "trials.npz", violated=np.array([True]), violation_phase=np.array([1.801]) * np.pi,
             violation_time_s=np.array([3.995]))
    s = json.loads(run_script("fall_phases.py", d).stdout.strip().splitlines()[-1])
    assert s["by_occurrence"]["mount"] == {"1": 1}
    # a held clock (evaluate.py --hold_phase): its cycles by time as before, no occurrences
    (d / "summary.json").write_text(json.dumps({"protocol": {"phase_period": 10.0, "phase0": np.pi, "hold_phase": 4.712}}))
    s = json.loads(run_script("fall_phases.py", d).stdout.strip().splitlines()[-1])
    assert s["by_cycle"] == {"0": 1} and s["by_occurrence"]["mount"] == {"-1": 1}
    missing = run_script("fall_phases.py", tmp_path / "none")
    assert missing.returncode == 1 and "trials.npz" in missing.stderr


# ------------------------------------------------------------------ scripts/falls_by_x_int.py
def test_falls_by_x_int_bins_the_trials_by_a_domain_parameter_and_phase(tmp_path):
    from papl.envs.domain_rand import X_INT_NAMES
    col = X_INT_NAMES.index("com_shift[1]")
    for k, (cy, v, ph) in enumerate((([-0.09, -0.02, 0.07], [True, False, True], [1.7, np.nan, 1.9]),
                                     ([0.08, 0.2, 0.01], [True, True, False], [0.1, 1.65, np.nan]))):
        d = tmp_path / f"ev{k}"
        d.mkdir()
        x = np.zeros((3, len(X_INT_NAMES)))
        x[:, col] = cy
        np.savez(d / "trials.npz", x_int=x, x_int_names=np.array(X_INT_NAMES), violated=np.array(v),
                 violation_phase=np.array(ph) * np.pi, command=np.array([[0.5, 0.0], [1.0, 0.3], [1.0, -0.3]]))
    r = run_script("falls_by_x_int.py", tmp_path / "ev0", tmp_path / "ev1", "--edges=-0.1,0,0.05,0.1",
                   "--phases", "1.6,1.8;1.8,0.2")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["trials"] == 6 and s["violations"] == 4
    b = s["bins"]
    assert [x["trials"] for x in b] == [2, 1, 3]                       # 0.2 beyond the last edge: the end bin
    assert [x["violations"] for x in b] == [1, 0, 3] and b[2]["rate"] == 1.0 and b[1]["rate"] == 0.0
    assert b[0]["by_phase"] == [1, 0] and b[2]["by_phase"] == [1, 2]  # 1.9 pi and 0.1 pi in the wrapped [1.8, 0.2]
    r = run_script("falls_by_x_int.py", tmp_path / "ev0", tmp_path / "ev1", "--edges=-0.1,0,0.05,0.1", "--c_v", "1.0")
    s = json.loads(r.stdout.strip().splitlines()[-1])                  # c_y -0.02, 0.07, 0.2, 0.01 commanded 1.0
    assert s["c_v"] == 1.0 and s["trials"] == 4 and [x["trials"] for x in s["bins"]] == [1, 1, 2]
    assert [x["violations"] for x in s["bins"]] == [0, 0, 2]
    r = run_script("falls_by_x_int.py", tmp_path / "ev0", "--c_v", "0.7")
    assert r.returncode == 1 and "--c_v 0.7: no trial" in r.stderr
    for bad, msg in ((["--column", "nope"], "no x_int column 'nope'"), (["--edges", "0.1,0"], "increasing"),
                     (["--phases", "1,1"], "LO != HI"), (["--edges", "a,b"], "numbers")):
        r = run_script("falls_by_x_int.py", tmp_path / "ev0", *bad)
        assert r.returncode == 1 and msg in r.stderr and "Traceback" not in r.stderr, (bad, r.stderr)
    r = run_script("falls_by_x_int.py", tmp_path / "none")
    assert r.returncode == 1 and "trials.npz" in r.stderr


# ------------------------------------------------------------------ scripts/trial_fields.py
def test_trial_fields_relates_two_per_trial_fields_and_names_a_missing_one(tmp_path):
    """y's means by thirds of x over the pooled trials (NaN trials left out), the correlation's sign and a
    permutation p; a field the file lacks is an error that lists the fields it has."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, 90)
    y = (x < 0.5).astype(float)                                        # y falls with x
    y[:3] = np.nan
    for k in (0, 1):
        np.savez(tmp_path / f"t{k}.npz", calf_board_pushing=x[45 * k:45 * (k + 1)], mounted_share=y[45 * k:45 * (k + 1)],
                 violated=np.zeros(45, bool), test_low=np.zeros(35))
    files = [str(tmp_path / "t0.npz"), str(tmp_path / "t1.npz")]
    r = run_script("trial_fields.py", *files, "--x", "calf_board_pushing", "--y", "mounted_share")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["trials"] == 87 and out["corr"] < -0.5 and out["p"] < 0.01
    lo, mid, hi = out["y_by_x_third"]
    assert lo == 1.0 and hi == 0.0 and sum(out["n_by_x_third"]) == 87
    bad = run_script("trial_fields.py", files[0], "--x", "calf_board", "--y", "mounted_share")
    assert bad.returncode == 2 and "no per-trial field 'calf_board'" in bad.stderr and "test_low" not in bad.stderr
    assert "Traceback" not in bad.stderr


def test_trial_fields_reads_an_x_int_column_and_bins_it_by_edges(tmp_path):
    """x_int:NAME is that column of the draws; --edges bins x (the last bin closed, x outside in none); an unknown
    column and bad edges are errors that name them."""
    cy = np.array([-0.09, -0.08, -0.03, 0.0, 0.04, 0.1, 0.2])
    violated = np.array([1, 1, 0, 0, 1, 1, 1], bool)
    x_int = np.stack([np.zeros(7), cy], axis=1)
    np.savez(tmp_path / "t.npz", violated=violated, x_int=x_int, x_int_names=np.array(["payload_mass", "com_shift[1]"]))
    f = str(tmp_path / "t.npz")
    r = run_script("trial_fields.py", f, "--x", "x_int:com_shift[1]", "--y", "violated", "--edges=-0.1,-0.05,0.05,0.1")
    assert r.returncode == 0, r.stderr[-2000:]
    bins = json.loads(r.stdout.strip().splitlines()[-1])["bins"]
    assert [b["trials"] for b in bins] == [2, 3, 1]                      # 0.1 in the closed last bin, 0.2 in none
    assert [b["y_sum"] for b in bins] == [2.0, 1.0, 1.0] and bins[1]["y_mean"] == 1 / 3
    bad = run_script("trial_fields.py", f, "--x", "x_int:com_shift[9]", "--y", "violated")
    assert bad.returncode == 2 and "no x_int column 'com_shift[9]'" in bad.stderr and "payload_mass" in bad.stderr
    bad = run_script("trial_fields.py", f, "--x", "x_int:com_shift[1]", "--y", "violated", "--edges", "0.1,0")
    assert bad.returncode == 2 and "--edges must be two or more increasing numbers" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_trial_fields_c_v_keeps_one_speeds_trials(tmp_path):
    """--c_v: only the trials of that c_v (at c_v 1.0 y follows x exactly, at 0.5 it is noise); a c_v no trial has
    is an error that lists the file's."""
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, 120)
    cv = np.repeat([0.5, 1.0], 60)
    y = np.where(cv == 1.0, (x > 0.5).astype(float), rng.uniform(0, 1, 120))
    np.savez(tmp_path / "t.npz", mean_speed_pushing=x, violated=y, command=np.stack([cv, np.zeros(120)], 1))
    fast = run_script("trial_fields.py", str(tmp_path / "t.npz"), "--x", "mean_speed_pushing", "--y", "violated",
                      "--c_v", "1.0")
    assert fast.returncode == 0, fast.stderr[-2000:]
    out = json.loads(fast.stdout.strip().splitlines()[-1])
    assert out["trials"] == 60 and out["c_v"] == 1.0 and out["corr"] > 0.7
    assert out["y_by_x_third"][0] == 0.0 and out["y_by_x_third"][2] == 1.0
    allc = json.loads(run_script("trial_fields.py", str(tmp_path / "t.npz"), "--x", "mean_speed_pushing", "--y",
                                 "violated").stdout.strip().splitlines()[-1])
    assert allc["trials"] == 120
    bad = run_script("trial_fields.py", str(tmp_path / "t.npz"), "--x", "mean_speed_pushing", "--y", "violated",
                     "--c_v", "0.7")
    assert bad.returncode == 2 and "no trial with c_v = 0.7" in bad.stderr and "0.5, 1" in bad.stderr
    assert "Traceback" not in bad.stderr


# ------------------------------------------------------------------ scripts/draw_consistency.py
def _same_draws(path, violated, x_int=None):
    n = len(violated)
    command = np.stack([np.repeat([0.5, 1.0], n // 2), np.zeros(n)], 1)
    names = np.array(["payload_mass", "bushing_kp"])
    x = np.stack([np.linspace(0, 3, n), np.linspace(25, 40, n)], 1) if x_int is None else x_int
    np.savez(path, violated=np.asarray(violated, bool), command=command, x_int=x, x_int_names=names)


def test_draw_consistency_counts_each_draws_violations_over_evaluations(tmp_path):
    """Trial 0 violated in all three evaluations is hard, trial 1 in one of three is not; the histogram, the per-
    command counts and the expected kept follow from the table; evaluations on other draws are an error."""
    table = [[1, 1, 0, 0], [1, 0, 0, 1], [1, 0, 0, 0]]                 # evaluations x trials
    files = []
    for k, v in enumerate(table):
        _same_draws(tmp_path / f"e{k}.npz", v)
        files.append(str(tmp_path / f"e{k}.npz"))
    r = run_script("draw_consistency.py", *files, "--params", "bushing_kp")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["histogram"] == [1, 2, 0, 1]                            # trial 2 never; trials 1, 3 once; trial 0 thrice
    # chance alone: rates 1/2, 1/2, 1/4 -> P(k) = (3/16, 7/16, 5/16, 1/16), times 4 trials; variance 1/4 + 1/4 + 3/16
    assert out["independent"] == [0.75, 1.75, 1.25, 0.25]
    assert out["dispersion"] == round(np.var([3, 1, 0, 1]) / (11 / 16), 2)
    assert out["hard_total"] == 1 and out["hard_draws"][0]["trial"] == 0 and out["hard_draws"][0]["bushing_kp"] == 25.0
    slow, fast = out["commands"]
    assert (slow["c_v"], slow["hard"], slow["never"], slow["expected_kept"]) == (0.5, 1, 0, round(2 / 3, 2))
    assert (fast["c_v"], fast["hard"], fast["never"], fast["expected_kept"]) == (1.0, 0, 1, round(1 + 2 / 3, 2))
    _same_draws(tmp_path / "new.npz", [0, 1, 1, 0])
    scored = run_script("draw_consistency.py", *files, "--params", "bushing_kp", "--score", str(tmp_path / "new.npz"))
    assert scored.returncode == 0, scored.stderr[-2000:]
    s = json.loads(scored.stdout.strip().splitlines()[-1])["scored"][0]
    assert (s["hard_violated"], s["hard"], s["other_violated"], s["other"]) == (0, 1, 2, 3)   # trial 0 hard, kept
    assert json.loads(scored.stdout.strip().splitlines()[-1])["histogram"] == [1, 2, 0, 1]   # not pooled
    _same_draws(tmp_path / "other.npz", [0, 0, 0, 0], x_int=np.ones((4, 2)))
    bad = run_script("draw_consistency.py", files[0], str(tmp_path / "other.npz"))
    assert bad.returncode == 2 and "not on the same draws" in bad.stderr and "Traceback" not in bad.stderr
    unknown = run_script("draw_consistency.py", *files, "--params", "deck_roll")
    assert unknown.returncode == 2 and "no parameter deck_roll" in unknown.stderr
    one = run_script("draw_consistency.py", files[0])
    assert one.returncode == 2 and "at least two" in one.stderr
    one_pooled = run_script("draw_consistency.py", files[0], "--score", files[1])
    assert one_pooled.returncode == 2 and "at least two" in one_pooled.stderr


# ------------------------------------------------------------------ scripts/first_mount.py
def test_first_push_and_mount_reads_the_first_push_and_the_check_step():
    """first_mount.first_push_and_mount: the calf share over the first PUSHING's steps only (not a later push's),
    and four feet on the deck at 6.5 s; NaN for a trial that ended before the check."""
    fm = script_module("first_mount")
    dt, steps = 0.02, 400
    t = dt * np.arange(1, steps + 1)
    phase = np.mod(1.0 + 0.2 * t, 2.0) * np.pi                          # phi from pi at T_phi = 10 s
    phase = np.stack([phase] * 3, 1)
    calf = np.zeros((steps, 3), bool)
    calf[(t > 1.0) & (t < 2.5), 0] = True                               # trial 0: half of its first push (1-4 s)
    calf[t > 4.2, 1] = True                                             # trial 1: only after the push
    on = np.full((steps, 3), 2); on[:, 1] = 4
    ended = np.zeros((steps, 3), bool); ended[200, 2] = True            # trial 2 ends at 4 s
    share, mounted = fm.first_push_and_mount(phase, calf, on, ended, dt)
    assert share[0] == pytest.approx(0.5, abs=0.02) and share[1] == 0.0
    assert mounted[0] == 0.0 and mounted[1] == 1.0 and np.isnan(mounted[2])


def test_first_mount_cli_runs_a_short_protocol_and_names_a_bad_checkpoint(policy_dir, tmp_path):
    r = run_script("first_mount.py", "--checkpoint", str(policy_dir), "--commands", "1.0,0.0", "--trials", "2")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["trials"] == 2 and 0 <= out["counted"] <= 2
    bad = run_script("first_mount.py", "--checkpoint", str(tmp_path / "none"))
    assert bad.returncode == 2 and "first_mount.py: error" in bad.stderr and "Traceback" not in bad.stderr


def test_eval_table_rows_come_from_the_compare_files(tmp_path):
    """scripts/eval_table.py: RESULTS' rows read from compare_evals.py's JSON summaries, the hard protocol's
    cells blank where its files are missing, and a file that is not a summary named in the error."""
    def summary(kept, p, pushing_falls, speed, error, pooled=None):
        total = {"kept_b": kept, "p_sign": p}
        if pooled:                                   # kept_a, a_only, b_only (compare_evals.py writes them)
            total.update(zip(("kept_a", "a_only", "b_only"), pooled))
        return {"total": total,
                "fields": [{"field": "mean_speed_pushing", "mean_b": speed}, {"field": "error", "mean_b": error}],
                "windows": [{"window": "pushing", "fell_b": pushing_falls}, {"window": "mount", "fell_b": 9}]}

    def write(name, s):
        (tmp_path / name).write_text("a table compare_evals.py prints first\n" + json.dumps(s) + "\n")

    write("s9_compare_ref_vs_a_100_seed0.txt", summary(40, 0.5, 3, 0.61, 0.2))
    write("s9_compare_ref_vs_a_100_seed1.txt", summary(45, 0.00001, 5, 0.7, 0.25))
    write("s9_compare_hr_vs_hardp_a_100_seed0.txt", summary(20, 0.01, 1, 0.5, 0.3))
    write("s9_compare_hr_vs_hardp_a_100_seed1.txt", summary(25, 1.0, 1, 0.5, 0.3))
    write("s9_compare_ref_vs_b_seed0.txt", summary(30, 0.2, 7, 0.8, 0.3, pooled=(33, 4, 1)))
    write("s9_compare_ref_vs_b_seed1.txt", summary(31, 0.3, 8, 0.9, 0.31, pooled=(35, 5, 1)))
    write("s9_compare_ref_vs_c_seed0.txt", summary(1, 1.0, 0, 0.0, 0.0))      # no seed 1: left out
    mod = script_module("eval_table")
    got = mod.rows(str(tmp_path), "s9", "ref", "hr", [0, 1])
    assert got == ["| a_100 | 40 / 45 (85) | 0.5 / < 0.0001 | 20 / 25 (45) | 0.01 / 1 | 3 / 5 | 0.61 / 0.70 | 0.20 / 0.25 |  |",
                   "| b | 30 / 31 (61) | 0.2 / 0.3 |  |  | 7 / 8 | 0.80 / 0.90 | 0.30 / 0.31 "
                   "| 68 / 61 (9 / 2, p 0.065) |"]                     # the sign test on 9 / 2 pooled
    (tmp_path / "s9_compare_ref_vs_b_seed1.txt").write_text("not json\n")
    with pytest.raises(ValueError, match="s9_compare_ref_vs_b_seed1.txt"):
        mod.rows(str(tmp_path), "s9", "ref", "hr", [0, 1])
    (tmp_path / "s9_compare_ref_vs_b_seed1.txt").write_text('{"commands": []}\n')
    with pytest.raises(ValueError, match="no 'total'"):
        mod.rows(str(tmp_path), "s9", "ref", "hr", [0, 1])
    r = run_script("eval_table.py", "--prefix", "s8", "--results", str(tmp_path))
    assert r.returncode == 1 and "no s8_compare_hop50_5400_vs_<name>" in r.stderr


def test_eval_table_pools_a_paired_field_by_its_trials(tmp_path):
    """scripts/eval_table.py --fields: a paired field's means over the seeds weighted by each seed's paired trials
    (not the mean of the seeds' means), and a field a summary lacks named in the error, with the file."""
    def write(seed, trials, mean_a, mean_b):
        s = {"total": {"kept_b": 50, "p_sign": 1.0},
             "fields": [{"field": "speed_mount_start", "trials": trials, "mean_a": mean_a, "mean_b": mean_b}]}
        (tmp_path / f"s9_compare_ref_vs_x_seed{seed}.txt").write_text("table\n" + json.dumps(s) + "\n")

    write(0, 10, 1.0, 0.5)
    write(1, 30, 0.6, 0.9)
    mod = script_module("eval_table")
    row = mod.rows(str(tmp_path), "s9", "ref", "hr", [0, 1], ("speed_mount_start",))[0]
    assert row.endswith(" 0.700 / 0.800 (40) |")          # (10 x 1.0 + 30 x 0.6) / 40, (10 x 0.5 + 30 x 0.9) / 40
    with pytest.raises(ValueError, match=r"s9_compare_ref_vs_x_seed0.txt has no paired field 'cycles'"):
        mod.rows(str(tmp_path), "s9", "ref", "hr", [0, 1], ("cycles",))
    r = run_script("eval_table.py", "--prefix", "s9", "--ref", "ref", "--seeds", "0", "1", "--results", str(tmp_path),
                   "--fields", "cycles")
    assert r.returncode == 1 and "no paired field 'cycles'" in r.stderr and "Traceback" not in r.stderr
