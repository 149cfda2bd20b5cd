"""scripts/average_checkpoints.py: the weighted mean of one network's checkpoints, readable as a run folder."""
import json

import pytest
import torch

from conftest import run_script, untrained_policy


@pytest.fixture(scope="module")
def two_policies(tmp_path_factory):
    root = tmp_path_factory.mktemp("avg")
    a = untrained_policy("papl", root / "a")
    b = untrained_policy("papl", root / "b")          # another random init of the same network
    return root, a, b


def test_average_is_the_weighted_mean_and_loads_as_a_run(two_policies):
    root, a, b = two_policies
    out = root / "avg"
    r = run_script("average_checkpoints.py", "--checkpoints", a / "model_0.pt", b, "--weights", "1", "3", "--out", out)
    assert r.returncode == 0, r.stderr
    da, db = (torch.load(p / "model_0.pt", weights_only=False) for p in (a, b))
    avg = torch.load(out / "model_0.pt", weights_only=False)
    assert "optimizer_state_dict" not in avg                       # Adam's moments belong to one point
    for key in ("actor_state_dict", "critic_state_dict"):
        for name, v in avg[key].items():
            want = 0.25 * da[key][name] + 0.75 * db[key][name]
            assert torch.allclose(v, want, atol=1e-6), name
    assert not torch.equal(avg["actor_state_dict"]["mlp.head.weight"], db["actor_state_dict"]["mlp.head.weight"])
    info = json.loads((out / "averaged.json").read_text())
    assert info["weights"] == [1.0, 3.0] and len(info["checkpoints"]) == 2
    # the folder reads as a policy: its config, the network loaded without a mismatch, Adam afresh
    from papl.envs.registry import env_class
    from papl.runners.papl_runner import loaded_runner, policy_config
    ckpt, task, cfg = policy_config(str(out), {"env.num_envs": 1})
    assert task == "papl" and ckpt.endswith("model_0.pt")
    env = env_class(cfg)(cfg)
    try:
        runner = loaded_runner(env, cfg, ckpt)
        got = runner.alg._raw_actor.state_dict()["mlp.head.weight"]
        assert torch.allclose(got, avg["actor_state_dict"]["mlp.head.weight"])
    finally:
        env.close()


def test_average_refuses_other_networks_and_bad_weights(two_policies, tmp_path):
    root, a, b = two_policies
    wide = untrained_policy("papl", tmp_path / "wide", {"runner": {"actor": {"hidden_dims": [48, 32]},
                                                                   "critic": {"hidden_dims": [32, 32]}}})
    r = run_script("average_checkpoints.py", "--checkpoints", a, wide, "--out", tmp_path / "x")
    assert r.returncode == 1 and "different networks" in r.stderr and "runner.actor" in r.stderr
    r = run_script("average_checkpoints.py", "--checkpoints", a, b, "--weights", "1", "--out", tmp_path / "y")
    assert r.returncode == 1 and "1 --weights for 2 --checkpoints" in r.stderr
    r = run_script("average_checkpoints.py", "--checkpoints", a, b, "--weights", "1", "-1", "--out", tmp_path / "y")
    assert r.returncode == 1 and "non-negative" in r.stderr
    r = run_script("average_checkpoints.py", "--checkpoints", a, "--out", tmp_path / "y")
    assert r.returncode == 1 and "at least two" in r.stderr
    r = run_script("average_checkpoints.py", "--checkpoints", a, b, "--out", a)      # a folder with checkpoints
    assert r.returncode == 1 and "already holds checkpoints" in r.stderr
    r = run_script("average_checkpoints.py", "--checkpoints", a, tmp_path / "none.pt", "--out", tmp_path / "y")
    assert r.returncode == 1 and "not found" in r.stderr
    torch.save({"weights": torch.zeros(2)}, tmp_path / "foreign.pt")
    r = run_script("average_checkpoints.py", "--checkpoints", a, tmp_path / "foreign.pt", "--out", tmp_path / "y")
    assert r.returncode == 1 and "not an rsl-rl PPO checkpoint" in r.stderr and "Traceback" not in r.stderr


def test_a_config_saved_before_a_default_was_added_is_the_same_network(two_policies, tmp_path):
    """papl_lean_wip's config.yaml predates runner.actor.phase_std_scales (base.yaml's default []): the networks
    are compared as their task resolves them, so the old config averages with a newer one (session 52)."""
    import shutil

    import yaml
    root, a, b = two_policies
    old = tmp_path / "old"
    shutil.copytree(b, old)
    saved = yaml.safe_load((old / "config.yaml").read_text())
    assert "phase_std_scales" in saved["runner"]["actor"]
    del saved["runner"]["actor"]["phase_std_scales"]
    (old / "config.yaml").write_text(yaml.safe_dump(saved))
    r = run_script("average_checkpoints.py", "--checkpoints", a, old, "--out", tmp_path / "avg")
    assert r.returncode == 0, r.stderr
    saved["runner"]["actor"]["hidden_dims"] = [48, 32]          # a network section that does differ still refuses
    (old / "config.yaml").write_text(yaml.safe_dump(saved))
    r = run_script("average_checkpoints.py", "--checkpoints", a, old, "--out", tmp_path / "avg2")
    assert r.returncode == 1 and "different networks" in r.stderr
