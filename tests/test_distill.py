"""Second stage (Sec. IV-B): estimators, Eq. (3), the DAgger runner, the student's export."""
import glob
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch
import yaml

from papl.modules.estimators import HistoryEstimator, PerceptionEstimator
from papl.runners.dagger_runner import DaggerDataset, eq3_loss
from conftest import run_script, untrained_policy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FAST = ["--num_envs", "2", "--set", "distill.num_steps_per_env=4", "--set", "distill.batch_size=16",
        "--set", "distill.num_updates=2", "--set", "distill.save_interval=1", "--set", "distill.buffer_size=64"]


def _teacher(task, d, nets=None):
    return untrained_policy(task, d, nets)


def run(script, *args, check=True, timeout=600):
    if script == "train.py":                                       # its own process: threads, workers, writers
        r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", script), *args], capture_output=True,
                           text=True, cwd=ROOT, timeout=timeout)
    else:
        r = run_script(script, *args)                              # main(argv) in this process (conftest)
    if check and r.returncode != 0:
        raise AssertionError(r.stdout[-2000:] + r.stderr[-3000:])
    return r


@pytest.fixture(scope="module")
def distilled(tmp_path_factory):
    root = tmp_path_factory.mktemp("dist")
    teacher = _teacher("papl", root / "teacher")
    r = run("train.py", "--task", "papl_distill", "--teacher", str(teacher), "--max_iterations", "2",
            "--log_root", str(root / "logs"), *FAST)
    run_dir = glob.glob(str(root / "logs" / "papl_distill" / "*"))[0]
    return root, teacher, run_dir, r


def test_estimators_have_table_ii_shapes_and_refuse_wrong_ones():
    e_per = PerceptionEstimator()
    assert e_per(torch.zeros(3, 5, 128, 256)).shape == (3, 16)
    e_ext = HistoryEstimator(45, 10, 14, extra_dim=16)
    assert e_ext(torch.zeros(3, 10, 45), torch.zeros(3, 16)).shape == (3, 14)
    e_int = HistoryEstimator(45, 10, 16)
    assert e_int(torch.zeros(3, 10, 45)).shape == (3, 16)
    assert e_per.gru.hidden_size == 32 and e_int.gru.hidden_size == 32
    with pytest.raises(ValueError, match="masks of shape"):
        e_per(torch.zeros(3, 4, 128, 256))
    with pytest.raises(ValueError, match="history must have shape"):
        e_int(torch.zeros(3, 9, 45))


def test_eq3_is_the_sum_of_squared_l2_errors():
    est = {"z_per": torch.tensor([[1.0, 2.0]]), "x_ext": torch.tensor([[0.0, 3.0, 0.0]]), "z_int": torch.zeros(1, 2)}
    lab = {"z_per": torch.tensor([[0.0, 0.0]]), "x_ext": torch.tensor([[1.0, 1.0, 0.0]]), "z_int": torch.ones(1, 2)}
    loss, parts = eq3_loss(est, lab)
    assert parts == {"z_per": 5.0, "x_ext": 5.0, "z_int": 2.0} and float(loss) == 12.0


def test_dataset_is_bounded_and_keeps_masks_exactly():
    rng = np.random.default_rng(0)
    d = DaggerDataset(10, (2, 3), (5, 4, 6), {"a": 2})
    for i in range(4):
        m = (rng.random((4, 5, 4, 6)) < 0.5).astype(np.uint8)
        d.add(np.full((4, 2, 3), i, np.float32), m, {"a": np.full((4, 2), i, np.float32)})
    assert d.size == 10 and d.head == 6
    assert set(np.unique(d.obs[:, 0, 0])) == {1.0, 2.0, 3.0}          # the oldest were overwritten
    d2 = DaggerDataset(4, (1,), (5, 4, 6), {})
    d2.add(np.zeros((4, 1), np.float32), m, {})
    _, back, _ = d2.sample(4, np.random.default_rng(1))
    assert {tuple(x.numpy().ravel()) for x in back} <= {tuple(x.ravel()) for x in m}


def test_dagger_trains_logs_checkpoints_and_resumes(distilled):
    root, teacher, run_dir, r = distilled
    assert "z_per" in r.stdout and "x_ext" in r.stdout and "z_int" in r.stdout
    assert sorted(os.path.basename(p) for p in glob.glob(os.path.join(run_dir, "model_*.pt"))) == \
        ["model_0.pt", "model_1.pt"]
    from papl.utils.tb_events import load_scalars
    s = load_scalars(run_dir)
    for tag in ("Loss/z_per", "Loss/x_ext", "Loss/z_int", "Loss/dagger", "DAgger/beta", "DAgger/dataset_size"):
        assert tag in s, tag
        assert all(np.isfinite(v) for _, v in s[tag])
    ck = torch.load(os.path.join(run_dir, "model_1.pt"), weights_only=False)
    assert ck["kind"] == "papl_student" and ck["iter"] == 1 and "teacher_actor_state_dict" in ck
    r2 = run("train.py", "--task", "papl_distill", "--resume", "--max_iterations", "1",
             "--log_root", str(root / "logs"), *FAST)
    assert f"resumed from {os.path.join(run_dir, 'model_1.pt')} at iteration 2" in r2.stdout


def test_teacher_errors_are_one_line(tmp_path):
    r = run("train.py", "--task", "papl_distill", "--log_root", str(tmp_path), check=False)
    assert r.returncode != 0 and "needs --teacher" in r.stderr
    r = run("train.py", "--task", "papl_distill", "--teacher", str(tmp_path / "none"), "--log_root", str(tmp_path),
            check=False)
    assert r.returncode != 0 and "checkpoint not found" in r.stderr and "Traceback" not in r.stderr
    other = _teacher("papl", tmp_path / "big", nets={"runner": {"actor": {"hidden_dims": [48, 32]},
                                                                "critic": {"hidden_dims": [32, 32]}}})
    cfg = yaml.safe_load(open(other / "config.yaml"))
    cfg["runner"]["actor"]["hidden_dims"] = [32, 32]                   # config and weights disagree
    yaml.safe_dump(cfg, open(other / "config.yaml", "w"))
    r = run("train.py", "--task", "papl_distill", "--teacher", str(other), "--log_root", str(tmp_path),
            *FAST, check=False)
    assert r.returncode != 0 and "does not match the network" in r.stderr and "Traceback" not in r.stderr
    assert not os.path.exists(os.path.join(tmp_path, "papl_distill"))
    r = run("train.py", "--task", "papl", "--teacher", str(other), "--log_root", str(tmp_path), check=False)
    assert r.returncode != 0 and "--teacher is for the distillation tasks" in r.stderr


def test_student_export_matches_eager_and_loads_without_papl(distilled, tmp_path):
    root, teacher, run_dir, _ = distilled
    video = tmp_path / "ride.mp4"
    r = run("play.py", "--student", "--log_root", str(root / "logs"), "--steps", "20", "--num_envs", "2",
            "--video", str(video))
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["export_max_abs_diff"] <= 1e-5 and out["student"]
    assert out["input_dim"] == [[10, 45], [5, 128, 256]]
    assert video.stat().st_size > 10000 and out["video_frames"] == 10
    # a fresh process without papl on its path: the module alone, against the eager student
    from papl.config import _wrap
    from papl.envs.skate_env import SkateEnv
    from papl.modules.estimators import ExportedStudent
    from papl.runners.dagger_runner import DaggerRunner, load_student_checkpoint
    ck_path = out["checkpoint"]                              # the newest distillation run's last model
    run_dir = os.path.dirname(ck_path)
    cfg = _wrap(yaml.safe_load(open(os.path.join(run_dir, "config.yaml"))))
    cfg.pop("task"); cfg.pop("world_size")
    cfg["env"]["num_envs"] = 2
    env = SkateEnv(cfg)
    stored = load_student_checkpoint(ck_path)
    dr = DaggerRunner(env, cfg, None, teacher_state=stored["teacher_actor_state_dict"])
    dr.load(ck_path, with_optimizer=False)
    env.close()
    g = torch.Generator().manual_seed(0)
    oh = torch.randn(3, 10, 45, generator=g)
    mh = (torch.rand(3, 5, 128, 256, generator=g) < 0.5).to(torch.uint8)
    with torch.no_grad():
        eager = ExportedStudent(dr.student.eval(), env.q0, cfg.robot.action_scale, cfg.robot.clip_actions)(oh, mh)
    assert torch.allclose(eager[0], torch.as_tensor(env.q0, dtype=torch.float32) + 0.25 * eager[1])
    torch.save({"oh": oh, "mh": mh, "eager": [e.clone() for e in eager]}, tmp_path / "io.pt")
    exported = os.path.join(os.path.dirname(ck_path), "exported", "student.pt")
    code = ("import sys, torch; assert 'papl' not in sys.modules; d = torch.load(sys.argv[2]); "
            "m = torch.jit.load(sys.argv[1]); out = m(d['oh'], d['mh']); "
            "print(max((a - b).abs().max().item() if a.numel() else 0.0 for a, b in zip(out, d['eager'])))")
    r = subprocess.run([sys.executable, "-c", code, exported, str(tmp_path / "io.pt")], capture_output=True,
                       text=True, cwd=str(tmp_path), timeout=120, env={**os.environ, "PYTHONPATH": ""})
    assert r.returncode == 0, r.stderr[-2000:]
    assert float(r.stdout.strip()) <= 1e-5


def test_ablation_teachers_distil_where_they_have_privileged_inputs(tmp_path):
    nofilm = _teacher("papl_no_film", tmp_path / "nofilm")
    r = run("train.py", "--task", "papl_distill", "--teacher", str(nofilm), "--max_iterations", "1",
            "--log_root", str(tmp_path / "logs"), *FAST)
    assert "x_ext" in r.stdout and "z_per" in r.stdout
    noext = _teacher("papl_no_extero", tmp_path / "noext")              # no scan: no e_per
    r = run("train.py", "--task", "papl_distill", "--teacher", str(noext), "--max_iterations", "1",
            "--log_root", str(tmp_path / "logs"), *FAST)
    assert "z_per" not in r.stdout and "z_int" in r.stdout
    nopriv = _teacher("papl_no_priv", tmp_path / "nopriv")
    r = run("train.py", "--task", "papl_distill", "--teacher", str(nopriv), "--max_iterations", "1",
            "--log_root", str(tmp_path / "logs"), *FAST, check=False)
    assert r.returncode != 0 and "nothing to distil" in r.stderr and "Traceback" not in r.stderr


def test_benchmark_distill_reports_the_estimators_and_both_rollouts(distilled, tmp_path):
    root, teacher, run_dir, _ = distilled
    r = run("benchmark_distill.py", "--checkpoint", run_dir, "--num_envs", "2", "--steps", "10",
            "--out", str(tmp_path))
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["iteration"] == 1 and out["steps"] == 10 and out["num_envs"] == 2
    assert 0.0 <= out["x_ext"]["contact_accuracy"] <= 1.0 and out["x_ext"]["deck_position_error_m"] >= 0.0
    assert os.path.isfile(tmp_path / "benchmark.json")
    r = run("benchmark_distill.py", "--checkpoint", str(tmp_path / "none"), check=False)
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr
