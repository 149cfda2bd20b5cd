import pytest

from papl.config import ConfigError, load_config, set_by_path
from papl.tasks import get_task_config, run_task_config, split_run_config


def test_every_task_loads_and_inherits_base():
    cfg = get_task_config("papl")
    assert cfg.sim.dt == 0.005 and cfg.rewards.scales["termination"] == -6.0


def test_unknown_task_lists_valid():
    with pytest.raises(ConfigError, match="valid tasks: .*papl"):
        get_task_config("papl_typo")


def test_unknown_key_is_an_error_naming_it(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text("inherit: %s\nsim:\n  dtt: 0.01\n" % str(__import__("papl.config").config.CONFIG_DIR + "/base.yaml"))
    with pytest.raises(ConfigError, match=r"unknown config key 'sim.dtt' \(did you mean 'dt'\?\)"):
        load_config(str(f))


def test_override_type_checked_and_unknown_override():
    with pytest.raises(ConfigError, match="must be of type float"):
        load_config("base", {"sim": {"dt": "fast"}})
    with pytest.raises(ConfigError, match="unknown config key 'env.num_env'"):
        load_config("base", {"env": {"num_env": 3}})
    cfg = load_config("base")
    with pytest.raises(ConfigError, match="unknown config key"):
        set_by_path(cfg, "robot.crouch.height", 0.2)
    set_by_path(cfg, "robot.crouch.hip_to_foot", 0.2)
    assert cfg.robot.crouch.hip_to_foot == 0.2


def test_attribute_access_refuses_new_keys():
    cfg = load_config("base")
    with pytest.raises(ConfigError):
        cfg.sim.new_key = 1
    with pytest.raises(AttributeError):
        _ = cfg.sim.nothing


def test_a_run_config_yaml_splits_into_its_task_and_config_keys():
    """train.py writes `task` and `world_size` beside the config: both leave before the keys are loaded
    (where they would be unknown keys), and the caller's dict is not changed."""
    saved = {"task": "papl", "world_size": 2, **get_task_config("papl").to_dict()}
    task, keys = split_run_config(saved)
    assert task == "papl" and "task" not in keys and "world_size" not in keys and "task" in saved
    assert get_task_config(task, keys).to_dict() == get_task_config("papl").to_dict()
    assert split_run_config(None) == (None, {})
    with pytest.raises(ConfigError, match="world_size"):
        get_task_config("papl", {"world_size": 2})


def test_set_adds_keys_only_under_base_yamls_open_tables():
    """--set may add a key directly under an open table of base.yaml ({}: rewards.scales,
    domain_rand.draw_ranges) or replace such a table whole; elsewhere a new key, or a mapping in place of a
    closed section, stays an error that names it."""
    from papl.config import apply_overrides
    cfg = load_config("papl")
    apply_overrides(cfg, ["domain_rand.draw_ranges.restitution=[0.06, 0.15]"])
    assert cfg.domain_rand.draw_ranges.to_dict() == {"restitution": [0.06, 0.15]}
    apply_overrides(cfg, ["domain_rand.draw_ranges={}"])
    assert cfg.domain_rand.draw_ranges.to_dict() == {}
    with pytest.raises(ConfigError, match="'draw_rangez' not under domain_rand"):
        apply_overrides(cfg, ["domain_rand.draw_rangez.restitution=[0.0, 0.1]"])
    with pytest.raises(ConfigError, match="domain_rand.params"):
        apply_overrides(cfg, ["domain_rand.params={}"])
    with pytest.raises(ConfigError, match="not under domain_rand.params"):
        apply_overrides(cfg, ["domain_rand.params.bounce=[0.0, 0.1]"])


def test_the_protocol_draws_table_i_whatever_draw_ranges_training_used():
    from papl.eval.tracking import Protocol, protocol_config
    saved = {"task": "papl", "domain_rand": {"draw_ranges": {"restitution": [0.06, 0.15]}}}
    for domain in ("train", "test"):
        _, cfg = protocol_config(saved, None, Protocol(domain=domain))
        assert cfg.domain_rand.draw_ranges.to_dict() == {} and cfg.domain_rand.mode == domain


def test_every_recipe_flag_of_the_shell_recipes_is_a_known_config_key():
    """The flag arrays that docs/RESULTS.md's commands source (scripts/kick_recipe.sh, stage_common.sh,
    dense_recipe.sh) are --set KEY=VALUE pairs whose keys exist and whose values have the key's type, and the
    policies and start files they name are in the repository: a typo there would otherwise show only when a
    documented command is run."""
    import os
    import re
    import subprocess

    import yaml

    from papl.config import apply_overrides
    from papl.runners.merge_runner import expert_members

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    checked = 0
    for script in ("kick_recipe.sh", "stage_common.sh", "dense_recipe.sh"):
        text = open(os.path.join(root, "scripts", script)).read()
        names = re.findall(r"^([A-Z][A-Z0-9_]*)=\(", text, flags=re.M)
        assert names, script
        for name in names:
            out = subprocess.run(["bash", "-c", f'cd "{root}" && source scripts/{script} && printf "%s\\0" "${{{name}[@]}}"'],
                                 capture_output=True, text=True, check=True).stdout
            items = out.split("\0")[:-1]
            assert len(items) % 2 == 0 and items[::2] == ["--set"] * (len(items) // 2), (script, name, items)
            cfg = get_task_config("papl")
            apply_overrides(cfg, items[1::2])                      # raises ConfigError on an unknown key or type
            for item in items[1::2]:
                key, value = item.split("=", 1)
                if key == "runner.kickstart.experts":
                    for entry in yaml.safe_load(value):
                        for path in expert_members(entry.split("=", 1)[1]):   # an ensemble A+B: each member
                            assert os.path.isfile(os.path.join(root, path, "model.pt")), (name, path)
                if key == "env.snapshot_start.file":
                    assert os.path.isfile(os.path.join(root, value)), (name, value)
            checked += 1
    assert checked >= 15


def test_run_task_config_fills_the_defaults_a_saved_config_lacks():
    """A run's config.yaml -> its task and config: the stored task (papl where none), the stored keys set, the keys
    it lacks from the task's defaults; an unknown key is a ConfigError naming it."""
    task, cfg = run_task_config({"task": "go1_walk", "world_size": 2, "env": {"num_envs": 3}})
    assert task == "go1_walk" and cfg.env.num_envs == 3
    assert cfg.runner.to_dict() == get_task_config("go1_walk").runner.to_dict()
    task, cfg = run_task_config({"runner": {"actor": {"hidden_dims": [48, 32]}}})
    assert task == "papl" and cfg.runner.actor.hidden_dims == [48, 32]
    assert cfg.runner.actor.phase_std_scales == []                  # a default the stored config did not hold
    assert run_task_config(None, "go1_walk")[0] == "go1_walk"
    with pytest.raises(ConfigError, match="hidden_dimz"):
        run_task_config({"runner": {"actor": {"hidden_dimz": [1]}}})
