"""Merging experts by phase window (papl/runners/merge_runner.py, scripts/merge_experts.py)."""
import glob
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from papl.runners.merge_runner import WINDOW_NAMES, parse_assignment, parse_edges, phase_window

from conftest import run_script

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PI = math.pi


def test_phase_windows_are_sec_iv_a_and_wrap_through_zero():
    phases = np.array([0.0, 0.19, 0.2, 0.79, 0.8, 1.19, 1.2, 1.79, 1.8, 1.99, 2.0, 2.1, -0.1]) * PI
    names = [WINDOW_NAMES[i] for i in phase_window(phases)]
    assert names == ["mount", "mount", "carving", "carving", "dismount", "dismount", "pushing", "pushing",
                     "mount", "mount", "mount", "mount", "mount"]


def test_window_edges_move_the_boundaries_and_are_checked():
    e = parse_edges("0.8,1.2,1.6,2.3")
    phases = np.array([0.25, 0.3, 1.59, 1.6, 1.79, 2.29]) * PI
    assert [WINDOW_NAMES[i] for i in phase_window(phases, e)] == ["mount", "carving", "pushing", "mount", "mount",
                                                                    "mount"]
    assert parse_edges([0.8, 1.2, 1.8, 2.2]) == (0.8, 1.2, 1.8, 2.2)
    for bad in ("0.8,1.2,1.8", "0.8,1.8,1.2,2.2", "0.8,1.2,1.8,1.9", "0.8,1.2,1.8,2.9", "a,b,c,d", "0,1.2,1.8,2.0"):
        with pytest.raises(ValueError, match="window edges"):
            parse_edges(bad)


def test_assignment_names_every_window_once():
    a = parse_assignment(["pushing,dismount=A", "carving,mount=B"])
    assert a == {"pushing": "A", "dismount": "A", "carving": "B", "mount": "B"}
    for specs, msg in ((["pushing,dismount=A"], "without an expert"), (["pushing=A", "pushing,carving,mount,dismount=B"],
                       "two experts"), (["push=A"], "unknown phase window"), (["A"], "WINDOW")):
        with pytest.raises(ValueError, match=msg):
            parse_assignment(specs)


def _env(expert, n=4, phase=(0.0, 2 * PI)):
    from papl.runners.papl_runner import policy_config
    from papl.envs.skate_env import SkateEnv
    _, _, cfg = policy_config(str(expert), {"env.num_envs": n, "env.num_workers": 0, "env.init_phase": list(phase)})
    return cfg, SkateEnv(cfg)


def test_the_composed_teacher_acts_with_each_windows_expert(experts):
    from papl.runners.merge_runner import PhaseExperts
    from papl.runners.papl_runner import loaded_runner
    _, a, b = experts
    cfg, env = _env(a)
    try:
        teacher = PhaseExperts(env, cfg, {"pushing": str(a), "dismount": str(a), "carving": str(b), "mount": str(b)})
        obs = env.get_observations()
        act_a = loaded_runner(env, cfg, str(a / "model_0.pt")).alg.get_policy()(obs)
        act_b = loaded_runner(env, cfg, str(b / "model_0.pt")).alg.get_policy()(obs)
        assert not torch.allclose(act_a, act_b)
        window = np.array([WINDOW_NAMES.index(w) for w in ("pushing", "carving", "dismount", "mount")])
        got = teacher(obs, window)
        for i, want in enumerate((act_a, act_b, act_a, act_b)):
            assert torch.allclose(got[i], want[i]), i
    finally:
        env.close()


def test_a_fresh_hand_off_shows_the_taking_expert_a_zero_last_action(experts):
    """handoff="fresh": on the step an expert takes an environment over it sees a_{t-1} = 0, afterwards the
    environment's own; "shared" always sees the environment's.  Only the take-over rows change."""
    from papl.envs.skate_env import O_LAST_ACTION
    from papl.runners.merge_runner import PhaseExperts
    from papl.runners.papl_runner import loaded_runner
    _, a, b = experts
    cfg, env = _env(a)
    assign = {"pushing": str(a), "dismount": str(a), "carving": str(b), "mount": str(b)}
    try:
        fresh_t = PhaseExperts(env, cfg, assign, handoff="fresh")
        shared_t = PhaseExperts(env, cfg, assign)
        actor_b = loaded_runner(env, cfg, str(b / "model_0.pt")).alg.get_policy()
        pushing, mount = WINDOW_NAMES.index("pushing"), WINDOW_NAMES.index("mount")
        obs = env.get_observations()
        obs["o"][:, O_LAST_ACTION] = torch.linspace(-1, 1, 12)            # the pushing expert's last action
        last = obs["o"][:, O_LAST_ACTION].clone()
        phases = lambda ws: np.array([{pushing: 1.7, mount: 1.9}[w] for w in ws]) * PI  # noqa: E731
        w0, f0 = fresh_t.step_inputs(phases([pushing] * 4))
        assert list(w0) == [pushing] * 4 and not f0.any()                  # first call: nothing to take over
        assert shared_t.step_inputs(phases([pushing] * 4))[1] is None
        w1, f1 = fresh_t.step_inputs(phases([mount, pushing, mount, pushing]))
        assert list(f1) == [True, False, True, False]
        got = fresh_t(obs, w1, f1)
        zeroed = obs.clone()
        zeroed["o"][:, O_LAST_ACTION] = 0.0
        with torch.no_grad():
            close = lambda x, y: torch.allclose(x, y, rtol=0, atol=1e-6)  # noqa: E731  (float32 batch order)
            assert close(got[[0, 2]], actor_b(zeroed)[[0, 2]])
            assert close(got[[1, 3]], shared_t(obs, w1)[[1, 3]])
            assert not torch.allclose(got[0], actor_b(obs)[0], atol=1e-4)  # a_{t-1} is an input that matters
            assert close(shared_t(obs, w1)[0], actor_b(obs)[0])
        assert torch.equal(obs["o"][:, O_LAST_ACTION], last)               # the caller's observation untouched
        _, f2 = fresh_t.step_inputs(phases([mount, pushing, mount, mount]))
        assert list(f2) == [False, False, False, True]                     # an expert already acting sees its own
        with pytest.raises(ValueError, match="unknown hand-off"):
            PhaseExperts(env, cfg, assign, handoff="zero")
    finally:
        env.close()


def test_the_student_learns_the_other_experts_window(experts, tmp_path):
    """Started from a, the student comes to act like b where b acts (CARVING, where every episode starts);
    its checkpoint is a PPO checkpoint with a's critic."""
    from papl.runners.merge_runner import MergeRunner
    from papl.runners.papl_runner import loaded_runner
    _, a, b = experts
    cfg, env = _env(a, n=8, phase=(0.25 * PI, 0.5 * PI))
    carving = WINDOW_NAMES.index("carving")

    def error_where_b_acts(runner):
        obs = env.get_observations()
        rows = torch.from_numpy(phase_window(env.phase) == carving)
        with torch.no_grad():
            e = ((runner.student(obs) - runner.teacher(obs, phase_window(env.phase))) ** 2).mean(-1)
        return float(e[rows].mean())
    try:
        runner = MergeRunner(env, cfg, {"pushing": str(a), "dismount": str(a), "carving": str(b), "mount": str(b)},
                             init=str(a), log_dir=str(tmp_path), num_steps_per_env=8, beta_iterations=2,
                             num_updates=30, batch_size=128, learning_rate=1e-3, save_interval=100)
        before = error_where_b_acts(runner)
        runner.learn(6)
        after = error_where_b_acts(runner)
        assert before > 0 and after < 0.3 * before, (before, after)
        assert runner.last_scalars["Merge/beta"] == 0.0 and np.isfinite(runner.last_scalars["Loss/bc"])
        ckpt = os.path.join(tmp_path, "model_5.pt")
        assert os.path.isfile(ckpt) and os.path.isfile(os.path.join(tmp_path, "model_0.pt"))
        loaded = loaded_runner(env, cfg, ckpt)
        stored = torch.load(a / "model_0.pt", weights_only=False)
        assert all(torch.equal(v, stored["critic_state_dict"][k]) for k, v in loaded.alg._raw_critic.state_dict().items())
        student = loaded.alg._raw_actor.state_dict()
        assert all(torch.equal(v, runner.student.state_dict()[k]) for k, v in student.items())
        assert not all(torch.equal(v, stored["actor_state_dict"][k]) for k, v in student.items())
    finally:
        env.close()


def test_student_starts_from_another_checkpoint_in_inits_environment(experts, tmp_path):
    """--student: the student's actor and critic are the named checkpoint's (an earlier merge to go on with)."""
    from papl.runners.merge_runner import MergeRunner
    _, a, b = experts
    cfg, env = _env(a, n=2)
    try:
        runner = MergeRunner(env, cfg, {"pushing": str(a), "dismount": str(a), "carving": str(a), "mount": str(a)},
                             init=str(a), student=str(b), num_steps_per_env=2, save_interval=100)
        stored = torch.load(b / "model_0.pt", weights_only=False)
        assert all(torch.equal(v, stored["actor_state_dict"][k]) for k, v in runner.student.state_dict().items())
        assert all(torch.equal(v, stored["critic_state_dict"][k])
                   for k, v in runner.runner.alg._raw_critic.state_dict().items())
        runner.learn(1)                                   # and it learns from there
    finally:
        env.close()


def run(*args, check=True):
    r = run_script("merge_experts.py", *args)
    if check and r.returncode != 0:
        raise AssertionError(r.stdout[-2000:] + r.stderr[-3000:])
    return r


def test_merge_experts_writes_a_run_that_train_resumes(experts, tmp_path):
    _, a, b = experts
    r = run("--expert", f"pushing,dismount={a}", "--expert", f"carving,mount={b}", "--iterations", "2",
            "--num_envs", "2", "--num_steps_per_env", "4", "--num_updates", "2", "--batch_size", "8",
            "--log_root", str(tmp_path))
    out = json.loads(r.stdout.strip().splitlines()[-1])
    run_dir = out["log_dir"]
    assert sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir, "model_*.pt"))) == \
        ["model_0.pt", "model_1.pt"]
    assert "merge_experts.py" in open(os.path.join(run_dir, "git.txt")).read()
    # shipped, its budget is the merge's own: 2 iterations x 2 environments x 4 steps
    s = run_script("ship_policy.py", "--checkpoint",
                   os.path.join(run_dir, "model_1.pt"), "--name", "merged", "--dest", str(tmp_path / "ship"))
    assert s.returncode == 0, s.stderr[-3000:]
    info = json.load(open(tmp_path / "ship" / "merged" / "training.json"))
    assert info["runs"][0]["iterations"] == [0, 1] and info["env_steps_total"] == 16, info["runs"]
    t = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "train.py"), "--task", "papl", "--resume_from",
                        run_dir, "--max_iterations", "1", "--num_envs", "2", "--log_root", str(tmp_path / "ppo"),
                        "--set", "runner.num_steps_per_env=4", "--set", "runner.actor.hidden_dims=[32,32]",
                        "--set", "runner.critic.hidden_dims=[32,32]"], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert t.returncode == 0, t.stderr[-3000:]
    assert f"resumed from {os.path.join(run_dir, 'model_1.pt')} at iteration 2" in t.stdout
    ride = json.loads(run("--expert", f"pushing,dismount,carving,mount={a}", "--ride_only", "--iterations", "1",
                          "--num_envs", "2", "--num_steps_per_env", "5", "--handoff", "fresh").stdout.strip().splitlines()[-1])
    assert ride["steps"] == 5


def test_merge_experts_errors_are_one_line(experts, tmp_path):
    _, a, b = experts
    r = run("--expert", f"pushing,dismount={a}", check=False)
    assert r.returncode != 0 and "without an expert" in r.stderr and "Traceback" not in r.stderr
    r = run("--expert", f"pushing,dismount={a}", "--expert", f"carving,mount={tmp_path / 'none'}", check=False)
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr
    r = run("--expert", f"pushing,dismount,carving,mount={a}", "--init", str(b), check=False)
    assert r.returncode != 0 and "is not one of the experts" in r.stderr
    r = run("--expert", f"pushing,dismount,carving,mount={a}", "--student", str(tmp_path / "none"), check=False)
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr
    import yaml
    odd = tmp_path / "odd"
    odd.mkdir()
    cfg = yaml.safe_load(open(b / "config.yaml"))
    cfg["normalization"]["command_scale"] = [9.0, 9.0]
    yaml.safe_dump(cfg, open(odd / "config.yaml", "w"))
    os.symlink(b / "model_0.pt", odd / "model_0.pt")
    r = run("--expert", f"pushing,dismount={a}", "--expert", f"carving,mount={odd}", check=False)
    assert r.returncode != 0 and "other scales" in r.stderr and "Traceback" not in r.stderr


def test_evaluate_rides_a_composition_of_experts(experts, tmp_path):
    """One expert in every window is that expert (the same figures); two experts ride and are recorded."""
    _, a, b = experts

    def evaluate(*args):
        r = run_script("evaluate.py", "--checkpoint", str(a),
                       "--commands", "0.5,0.0;1.0,0.3", "--trials", "2", "--duration_s", "1.0", *args)
        assert r.returncode == 0, r.stderr[-3000:]
        return json.loads(r.stdout.strip().splitlines()[-1])
    plain = evaluate("--out", str(tmp_path / "plain"))
    same = evaluate("--out", str(tmp_path / "same"), "--expert", f"pushing,dismount,carving,mount={a}")
    rec = lambda s: json.load(open(os.path.join(s["out"], "summary.json")))["commands"]  # noqa: E731
    for x, y in zip(rec(plain), rec(same), strict=True):                 # the same, to float32's last bits
        assert x.keys() == y.keys()
        for k in x:
            assert (x[k] == y[k]) if not isinstance(x[k], float) else (x[k] == pytest.approx(y[k], rel=1e-6)), k
    assert "experts" not in plain and set(same["experts"]) == set(WINDOW_NAMES)
    # from phi_0 = 0.4 pi (CARVING: b acts) b's figures, not a's
    carve = evaluate("--out", str(tmp_path / "carve"), "--phase0", "1.2566")
    two = evaluate("--out", str(tmp_path / "two"), "--phase0", "1.2566", "--expert", f"pushing,dismount={a}",
                   "--expert", f"carving,mount={b}")
    assert two["experts"]["carving"].endswith(os.path.join("b", "model_0.pt"))
    only_b = evaluate("--out", str(tmp_path / "b"), "--phase0", "1.2566", "--expert", f"pushing,dismount,carving,mount={b}")
    assert [x["distance_m"] for x in rec(two)] == pytest.approx([x["distance_m"] for x in rec(only_b)], rel=1e-6)
    assert any(x["distance_m"] != pytest.approx(y["distance_m"], rel=1e-3) for x, y in zip(rec(two), rec(carve)))
    # dismount's window moved to start at 0.3 pi: a acts on the whole ride (0.4 pi to 0.6 pi), as alone
    moved = evaluate("--out", str(tmp_path / "moved"), "--phase0", "1.2566", "--expert", f"pushing,dismount={a}",
                     "--expert", f"carving,mount={b}", "--windows", "0.3,1.2,1.8,2.2")
    assert moved["window_edges"] == [0.3, 1.2, 1.8, 2.2] and two["window_edges"] == [0.8, 1.2, 1.8, 2.2]
    assert [x["distance_m"] for x in rec(moved)] == pytest.approx([x["distance_m"] for x in rec(carve)], rel=1e-6)
    # a hand-off at 0.45 pi, b to a: with "fresh" a sees a_{t-1} = 0 there, and the ride differs from "shared"
    hand = ("--phase0", "1.2566", "--expert", f"pushing,dismount={a}", "--expert", f"carving,mount={b}",
            "--windows", "0.45,1.2,1.8,2.2")
    shared = evaluate("--out", str(tmp_path / "shared"), *hand)
    fresh = evaluate("--out", str(tmp_path / "fresh"), *hand, "--handoff", "fresh")
    assert shared["handoff"] == "shared" and fresh["handoff"] == "fresh" and "handoff" not in plain
    assert [x["distance_m"] for x in rec(fresh)] != [x["distance_m"] for x in rec(shared)]
    # an ensemble a+b rides (neither a's nor b's figures) and records both members' files
    mean = evaluate("--out", str(tmp_path / "mean"), "--phase0", "1.2566", "--expert", f"pushing,dismount,carving,mount={a}+{b}")
    assert mean["experts"]["carving"].split("+") == [str(a / "model_0.pt"), str(b / "model_0.pt")]
    for other in (carve, only_b):
        assert any(x["distance_m"] != pytest.approx(y["distance_m"], rel=1e-3) for x, y in zip(rec(mean), rec(other)))
    r = run_script("evaluate.py", "--checkpoint", str(a), "--commands", "0.5,0.0", "--expert",
                   f"pushing,dismount,carving,mount={a}+{tmp_path / 'missing'}")
    assert r.returncode != 0 and "missing" in r.stderr and "Traceback" not in r.stderr
    r = run_script("evaluate.py", "--checkpoint", str(a), "--commands", "0.5,0.0", "--windows", "0.3,1.2,1.8,2.2")
    assert r.returncode != 0 and "needs --expert" in r.stderr and "Traceback" not in r.stderr
    r = run_script("evaluate.py", "--checkpoint", str(a), "--commands", "0.5,0.0", "--handoff", "fresh")
    assert r.returncode != 0 and "--handoff" in r.stderr and "needs --expert" in r.stderr and "Traceback" not in r.stderr
    r = run_script("evaluate.py", "--checkpoint", str(a), "--commands", "0.5,0.0", "--expert", f"pushing={a}")
    assert r.returncode != 0 and "without an expert" in r.stderr and "Traceback" not in r.stderr


def test_expert_scales_fill_the_keys_an_older_config_lacks(experts, tmp_path):
    """A config written before a normalization key existed reads its observations at that key's default."""
    import yaml
    from papl.runners.merge_runner import check_expert_scales, expert_scales
    from papl.runners.papl_runner import CheckpointError
    _, a, b = experts
    old = tmp_path / "old"
    old.mkdir()
    cfg = yaml.safe_load(open(b / "config.yaml"))
    del cfg["normalization"]["clip_x_int"]
    yaml.safe_dump(cfg, open(old / "config.yaml", "w"))
    os.symlink(b / "model_0.pt", old / "model_0.pt")
    task, scales = expert_scales(str(a))
    check_expert_scales([str(a), str(old)], task, scales, "a")
    cfg["normalization"]["clip_x_int"] = 1.0
    yaml.safe_dump(cfg, open(old / "config.yaml", "w"))
    with pytest.raises(CheckpointError, match="other scales"):
        check_expert_scales([str(a), str(old)], task, scales, "a")


def test_an_ensemble_expert_acts_with_its_members_mean_action(experts):
    """An expert "A+B" is the mean of A's and B's mean actions, in a composition beside a single expert;
    a malformed ensemble is a ValueError naming it."""
    from papl.runners.merge_runner import MeanActor, PhaseExperts, expert_members
    from papl.runners.papl_runner import loaded_runner
    _, a, b = experts
    cfg, env = _env(a)
    try:
        pair = f"{a}+{b}"
        teacher = PhaseExperts(env, cfg, {"pushing": pair, "dismount": pair, "carving": str(a), "mount": str(b)})
        obs = env.get_observations()
        act_a = loaded_runner(env, cfg, str(a / "model_0.pt")).alg.get_policy()(obs)
        act_b = loaded_runner(env, cfg, str(b / "model_0.pt")).alg.get_policy()(obs)
        window = np.array([WINDOW_NAMES.index(w) for w in ("pushing", "carving", "dismount", "mount")])
        got = teacher(obs, window)
        close = lambda x, y: torch.allclose(x, y, rtol=0, atol=1e-6)  # noqa: E731
        assert close(got[0], (act_a[0] + act_b[0]) / 2) and close(got[2], (act_a[2] + act_b[2]) / 2)
        assert close(got[1], act_a[1]) and close(got[3], act_b[3])
        assert not close(got[0], act_a[0]) and not close(got[0], act_b[0])
        assert isinstance(teacher.actors[teacher.of_window[window[0]]], MeanActor)
    finally:
        env.close()
    assert expert_members(f" {a} + {b} ") == [str(a), str(b)]
    for bad, msg in ((f"{a}+", "empty member"), (f"{a}+{a}", "twice")):
        with pytest.raises(ValueError, match=msg):
            expert_members(bad)
        with pytest.raises(ValueError, match=msg):
            parse_assignment([f"carving,dismount,pushing,mount={bad}"])
    with pytest.raises(ValueError, match="at least two"):
        MeanActor([torch.nn.Identity()])
