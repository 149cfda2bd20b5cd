"""scripts/episode_ends.py: a run's episode ends summed from its tensorboard scalars, by block of iterations."""
import json

from conftest import run_script


def _write_run(path, rows, tags=("overturn", "off_board", "time_out")):
    """A run folder whose tensorboard events hold ``Episode_Termination/<tag>`` = rows[i][tag] at iteration 100 + i."""
    from torch.utils.tensorboard import SummaryWriter
    w = SummaryWriter(log_dir=str(path))
    for i, row in enumerate(rows):
        for t in tags:
            w.add_scalar(f"Episode_Termination/{t}", row.get(t, 0.0), 100 + i)
        w.add_scalar("Loss/value_function", 1.0, 100 + i)          # another tag: ignored
    w.close()


def test_blocks_sum_each_cause_and_the_share_that_fell(tmp_path):
    rows = [{"overturn": 1.0, "time_out": 3.0}, {"off_board": 1.0, "time_out": 0.0},       # block 100: 2 fell, 3 timed out
            {"overturn": 0.5, "time_out": 4.5}, {"time_out": 0.0},                         # block 102: 0.5 of 5
            {}]                                                                             # block 104: nothing ended
    _write_run(tmp_path / "run", rows)
    r = run_script("episode_ends.py", str(tmp_path / "run"), "--block", "2")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["iterations"] == [100, 104]
    b = {x["from"]: x for x in out["blocks"]}
    assert sorted(b) == [100, 102, 104] and [b[k]["iterations"] for k in (100, 102, 104)] == [2, 2, 1]
    assert b[100]["overturn"] == 1.0 and b[100]["off_board"] == 1.0 and b[100]["fell"] == 2.0
    assert abs(b[100]["fall_share"] - 2.0 / 5.0) < 1e-6
    assert abs(b[102]["fall_share"] - 0.1) < 1e-6
    assert b[104]["fall_share"] is None                      # no episode ended: no share, not 0
    assert abs(out["all"]["fall_share"] - 2.5 / 10.0) < 1e-6 and out["all"]["time_out"] == 7.5
    assert "value_function" not in json.dumps(out)


def test_several_runs_give_a_list_and_bad_input_a_one_line_error(tmp_path):
    _write_run(tmp_path / "a", [{"overturn": 1.0, "time_out": 1.0}])
    _write_run(tmp_path / "b", [{"time_out": 2.0}])
    r = run_script("episode_ends.py", str(tmp_path / "a"), str(tmp_path / "b"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert [o["all"]["fall_share"] for o in out] == [0.5, 0.0]
    (tmp_path / "empty").mkdir()
    r = run_script("episode_ends.py", str(tmp_path / "empty"))
    assert r.returncode == 2 and "no tensorboard event file" in r.stderr and "Traceback" not in r.stderr
    _write_run(tmp_path / "walk", [{"overturn": 1.0}], tags=("overturn",))
    r = run_script("episode_ends.py", str(tmp_path / "walk"))
    assert r.returncode == 2 and "no Episode_Termination/time_out" in r.stderr
    r = run_script("episode_ends.py", str(tmp_path / "a"), "--block", "0")
    assert r.returncode == 2 and "--block must be >= 1" in r.stderr


def test_the_episodes_begun_in_a_recorded_state_get_their_own_share(tmp_path):
    from torch.utils.tensorboard import SummaryWriter
    w = SummaryWriter(log_dir=str(tmp_path / "run"))
    for i, (fell, out) in enumerate([(1.0, 1.0), (0.0, 2.0), (3.0, 1.0)]):       # blocks of 2: 1 of 4, 3 of 4
        w.add_scalar("Episode_Termination/overturn", 2.0 * fell, 10 + i)
        w.add_scalar("Episode_Termination/time_out", 2.0 * out, 10 + i)
        w.add_scalar("Episode_Falls/snapshot_fell", fell, 10 + i)
        w.add_scalar("Episode_Falls/snapshot_time_out", out, 10 + i)
    w.close()
    r = run_script("episode_ends.py", str(tmp_path / "run"), "--block", "2")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert [b["snapshot_fall_share"] for b in out["blocks"]] == [0.25, 0.75]
    assert out["all"]["snapshot_fall_share"] == 0.5 and out["all"]["snapshot_fell"] == 4.0
    assert out["all"]["fall_share"] == 0.5                  # every episode's share beside it, as before
    _write_run(tmp_path / "plain", [{"overturn": 1.0, "time_out": 1.0}])        # a run without them: no such field
    assert "snapshot_fall_share" not in run_script("episode_ends.py", str(tmp_path / "plain")).stdout
