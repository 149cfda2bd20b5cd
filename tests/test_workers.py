"""Simulator workers: same results whatever K, clear errors for dead or failing workers, no orphans."""
import os
import signal
import time

import pytest
import torch

from papl.config import load_config
from papl.envs.workers import WorkerError, WorkerVecEnv, make_env


def cfg(n=4, **env):
    return load_config("papl", {"env": {"num_envs": n, "seed": 5, **env}})


def roll(k, steps=40):
    e = make_env(cfg(), k)
    g = torch.Generator().manual_seed(0)
    out, logs = [], []
    try:
        for _ in range(steps):
            obs, rew, done, extras = e.step(0.6 * torch.randn(4, 12, generator=g))
            out.append(torch.cat([obs[grp].flatten() for grp in ("o", "x_scan", "x_ext", "x_int", "x_full")]
                                 + [rew, done.float(), extras["time_outs"].float()]))
            logs.append(extras["log"])
    finally:
        e.close()
    return torch.stack(out), logs


def test_same_seed_same_results_whatever_the_number_of_workers():
    (a, la), (b, lb), (c, lc) = roll(0), roll(1), roll(2)
    assert torch.equal(a, b) and torch.equal(a, c)
    assert any(k.startswith("Episode_Reward/") for lg in la for k in lg), "no episode ended: nothing compared"
    for other in (lb, lc):               # the workers' merged episode statistics are the in-process ones
        for x, y in zip(la, other):
            assert set(x) == set(y)
            for key in x:
                assert x[key] == pytest.approx(y[key], rel=1e-9, abs=1e-12), key


def gone(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    try:                                           # a zombie is gone for our purposes
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] == "Z"
    except FileNotFoundError:
        return True


def test_killed_worker_is_a_named_error_and_leaves_no_orphans():
    e = WorkerVecEnv(cfg(worker_timeout_s=5.0), 2)
    pids = [p.pid for p in e.procs]
    e.step(torch.zeros(4, 12))
    os.kill(pids[1], signal.SIGKILL)
    t = time.monotonic()
    with pytest.raises(WorkerError, match=r"simulator worker 1 \(environments 2\.\.3, pid \d+\) (died|closed)"):
        e.step(torch.zeros(4, 12))
    assert time.monotonic() - t < 5.0                            # within a few seconds, not a hang
    deadline = time.monotonic() + 5.0
    while not all(gone(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert all(gone(p) for p in pids), "every worker is shut down after the error"
    with pytest.raises(WorkerError, match="shut down"):
        e.step(torch.zeros(4, 12))


def test_raising_worker_reports_its_traceback():
    e = WorkerVecEnv(cfg(n=2), 2)
    pids = [p.pid for p in e.procs]
    e.conns[0].send(("_raise",))
    with pytest.raises(WorkerError, match=r"(?s)simulator worker 0 \(environments 0\.\.0.*requested failure"):
        e._recv(0)
    time.sleep(0.5)
    assert all(gone(p) for p in pids)


def test_hung_worker_is_a_named_error_after_the_timeout():
    e = WorkerVecEnv(cfg(n=2, worker_timeout_s=2.0), 2)
    pids = [p.pid for p in e.procs]
    e.conns[1].send(("_hang", 60.0))
    t = time.monotonic()
    with pytest.raises(WorkerError, match=r"simulator worker 1 \(environments 1\.\.1, pid \d+\) did not answer "
                                          r"within 2 s \(hung\)"):
        e.step(torch.zeros(2, 12))
    assert time.monotonic() - t < 6.0
    time.sleep(0.5)
    assert all(gone(p) for p in pids), "the hung worker is killed, not left behind"


def test_close_leaves_no_processes():
    e = WorkerVecEnv(cfg(n=2), 2)
    pids = [p.pid for p in e.procs]
    e.close()
    assert all(gone(p) for p in pids)
