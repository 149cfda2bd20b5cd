"""The diagnostic probes of docs/RESULTS.md (session 5) run and report what they claim."""
import json
import math
import os

from conftest import run_script

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(script, *args):
    r = run_script(os.path.basename(script), *args)               # main(argv) in this process (conftest)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_probe_kl_reports_a_positive_kl_per_tensor_and_in_all():
    out = run("scripts/probe_kl.py", "--num_envs", "2", "--steps", "4")
    assert out["samples"] == 8 and out["kl"]["all"] > 0.0
    assert set(out["kl"]) >= {"distribution.std_param", "all"} and len(out["obs_std"]["o"]) == 48
    # a sign step on every tensor moves the policy at least as far as the largest single tensor, roughly
    assert out["kl"]["all"] >= 0.5 * max(v for k, v in out["kl"].items() if k != "all")


def test_probe_deck_yaw_reports_one_rate_per_environment():
    out = run("scripts/probe_deck_yaw.py", "--num_envs", "2", "--steps", "25", "--bushing_scale", "3.0")
    assert len(out["yaw_rate_per_env"]) == 2 and out["yaw_rate_min"] <= out["yaw_rate_max"]
    r = run_script("probe_deck_yaw.py", "--steps", "5")
    assert r.returncode != 0 and "--steps must be > 20" in r.stderr


def test_probe_push_reports_board_speeds_and_the_pose_alone_stands():
    # no stroke (the PUSHING pose held): the board stays at rest and nobody falls in 1 s
    out = run("scripts/probe_push.py", "--num_envs", "2", "--steps", "50", "--amplitude", "0", "--lift", "0", "--press", "0")
    assert len(out["board_speed_per_env"]) == 2 and out["ends"] == 0
    assert abs(out["board_speed_mean"]) < 0.05 and out["left_feet_ground"] > 0.9
    # a stroke lifts the left feet part of the time
    out = run("scripts/probe_push.py", "--num_envs", "2", "--steps", "50", "--center", "-0.05", "--amplitude", "0.05")
    assert out["left_feet_ground"] < 0.95
    # the pose flags set the task's PUSHING reference (start and pusher); the three-feet hold reports the roll
    out = run("scripts/probe_push.py", "--num_envs", "2", "--steps", "30", "--hold_lifted", "RL",
              "--body_y", "0", "--right_in", "0.06", "--left_out", "0.09")
    assert (out["body_y"], out["right_in"], out["left_out"]) == (0.0, 0.06, 0.09) and out["ends"] == 0
    assert 0.0 < out["max_abs_roll"] < 0.3 and len(out["body_y_end"]) == 2


def test_probe_stage_rides_the_runs_own_config_per_mode(tmp_path):
    import yaml
    from conftest import untrained_policy
    d = untrained_policy("papl", tmp_path / "run")
    cfg = yaml.safe_load(open(d / "config.yaml"))
    cfg["env"]["init_phase"] = [4.5, 4.5]                        # mid-PUSHING, in Table III's pushing pose
    cfg["env"]["pushing_start"] = {"enabled": True, "phase": [3.1416, 5.6549], "probability": 1.0}
    yaml.safe_dump(cfg, open(d / "config.yaml", "w"))
    out = run("scripts/probe_stage.py", "--checkpoint", str(d / "model_0.pt"), "--num_envs", "2", "--steps", "10")
    push = out["modes"]["PUSHING"]
    assert set(out["modes"]) == {"PUSHING"} and push["steps"] == 20      # T_phi >= 4 s: PUSHING lasts >= 1.2 s
    assert 0.0 <= push["left_feet_ground"] <= 2.0 and 0.0 <= push["feet_on_deck"] <= 4.0
    assert 0.0 <= push["reward_clipped"] <= 1.0 and push["foot_force_excess"] >= 0.0
    assert 0.0 <= push["command_v"] <= 1.5 and push["foot_force_mean"] > 5.0    # the robot stands on something
    again = run("scripts/probe_stage.py", "--checkpoint", str(d / "model_0.pt"), "--num_envs", "2", "--steps", "10")
    assert again["modes"] == out["modes"]                                        # seeded: reproducible
    noisy = run("scripts/probe_stage.py", "--checkpoint", str(d / "model_0.pt"), "--num_envs", "2", "--steps", "10",
                "--stochastic")
    assert noisy["stochastic"] and noisy["modes"]["PUSHING"]["reward"] != push["reward"]
    os.replace(d / "config.yaml", tmp_path / "stage.yaml")
    r = run_script("probe_stage.py", "--checkpoint", str(d / "model_0.pt"))
    assert r.returncode != 0 and "no config.yaml beside" in r.stderr
    other = run("scripts/probe_stage.py", "--checkpoint", str(d / "model_0.pt"), "--config", str(tmp_path / "stage.yaml"),
                "--num_envs", "2", "--steps", "10")
    assert other["modes"] == out["modes"]


def test_probe_mount_reports_where_the_scripted_mount_ends():
    out = run("scripts/probe_mount.py", "--num_envs", "2", "--steps", "30")
    assert (out["body_y"], out["right_foot_in"], out["left_foot_out"]) == (0.0, 0.06, 0.09)
    assert len(out["first_end_phase_over_pi"]) == 2 and 0 <= out["survivors"] <= 2
    if out["survivors"]:
        assert 0.0 <= out["feet_on_deck_end"] <= 4.0 and 0.0 <= out["left_feet_ground_end"] <= 2.0
    r = run_script("probe_mount.py", "--phase0", "1.0")
    assert r.returncode != 0 and "is not in PUSHING" in r.stderr


def test_probe_mount_with_a_policy_from_mid_mount():
    """--checkpoint: the shipped policy acts; --progress starts on the mount's references (u = 0.75: FL on
    the deck, RL stepping) with the board rolling; the per-foot figures and the causes of the ends come
    back; a progress outside [0, 1] is a usage error."""
    out = run("scripts/probe_mount.py", "--checkpoint", "resources/policies/papl_wip", "--progress", "0.75",
              "--board_speed", "0.5", "--num_envs", "2", "--steps", "30")
    assert out["progress"] == 0.75 and abs(out["phase0"] - 0.1 * math.pi) < 1e-5 and out["lift"] is None
    assert isinstance(out["end_causes"], dict) and 0 <= out["survivors"] <= 2
    if out["survivors"]:
        assert len(out["foot_on_deck_end"]) == 4 and all(0.0 <= v <= 1.0 for v in out["foot_on_deck_end"])
        assert abs(sum(out["foot_on_deck_end"]) - out["feet_on_deck_end"]) < 1e-6
    r = run_script("probe_mount.py", "--progress", "1.5")
    assert r.returncode != 0 and "--progress 1.5 is not in [0, 1]" in r.stderr
    r = run_script("probe_mount.py", "--command", "1.0")
    assert r.returncode != 0 and "--command must be c_v,c_omega" in r.stderr


def test_probe_restitution_stand_shows_the_deck_bounce_and_its_fix_and_rides_a_policy():
    """probe_restitution.py (session 22): with the deck's restitution 1 the robot's coefficient moves a Go1
    standing on the deck (drift > 0); with 0 it does not (drift 0, the same contact changes); a policy's ride
    reports every window; bad input is a one-line error."""
    out = run("scripts/probe_restitution.py", "--stand", "--num_envs", "2", "--steps", "40",
              "--cases", "0:0.2:1,0.15:0.2:1,0.15:0.2:0")
    ref, bouncy, fixed = out["stand"]
    assert bouncy["drift_from_first_m"] > 1e-3 and fixed["drift_from_first_m"] == 0.0
    assert fixed["deck_contact_changes_per_foot_s"] == ref["deck_contact_changes_per_foot_s"]
    assert ref["contact_points"] > 0 and len(ref["closing_quantiles_50_90_99_999_max"]) == 5
    push = run("scripts/probe_restitution.py", "--stand", "--push", "--ground", "0", "--num_envs", "1", "--steps", "20",
               "--cases", "0:0.2:0,0.15:0.2:0")["stand"]                # the ground carries none: e changes nothing
    assert push[1]["drift_from_first_m"] == 0.0 and push[0]["contact_points"] > 0
    ride = run("scripts/probe_restitution.py", "--checkpoint", os.path.join(ROOT, "resources/policies/papl_merged_wip"),
               "--commands", "0.5,0.0", "--trials", "1", "--duration_s", "2")
    assert set(ride["windows"]) == {"carving", "dismount", "pushing", "mount"} and ride["trials"] == 1
    assert ride["windows"]["dismount"]["seconds"] > 0            # phi_0 = pi: the trial starts in the dismount
    for bad in (["--stand", "--cases", "0.1:0.2"], ["--stand", "--cases", "2:0.2:1"], []):
        r = run_script("probe_restitution.py", *bad)
        assert r.returncode == 2 and "probe_restitution.py: error" in r.stderr
