"""Data-parallel PPO across processes with torch.distributed (gloo on CPUs), launched by torchrun."""
import glob
import os
import socket
import subprocess
import sys

import torch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_rank_gloo_run_ends_with_identical_parameters(tmp_path):
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_addr", "127.0.0.1",
           "--master_port", str(free_port()), os.path.join(ROOT, "scripts", "train.py"), "--task", "papl",
           "--num_envs", "2", "--max_iterations", "2", "--log_root", str(tmp_path),
           "--set", "runner.num_steps_per_env=6", "--set", "runner.critic.hidden_dims=[64,32]",
           "--set", "runner.actor.hidden_dims=[64,32]", "--dump_params", str(tmp_path / "rank{rank}.pt")]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    a, b = torch.load(tmp_path / "rank0.pt"), torch.load(tmp_path / "rank1.pt")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    runs = glob.glob(os.path.join(tmp_path, "papl", "*"))
    assert len(runs) == 1, "only rank 0 writes a log directory"
    first = torch.load(os.path.join(runs[0], "model_0.pt"), weights_only=False)["actor_state_dict"]
    assert any(not torch.equal(first[k], a[k]) for k in a), "the second iteration changed the parameters"
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    acc = EventAccumulator(runs[0]); acc.Reload()
    assert [e.value for e in acc.Scalars("Sim/total_num_envs")][-1] == 4.0    # 2 ranks x 2 environments
