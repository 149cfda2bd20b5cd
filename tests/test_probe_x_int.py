"""scripts/probe_x_int.py: how much a policy's action follows each Table I parameter it is told."""
import json
import os
import sys

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from conftest import run_script

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
import probe_x_int  # noqa: E402

from papl.config import load_config  # noqa: E402
from papl.envs.domain_rand import X_INT_DIM, X_INT_NAMES, DomainRandomizer  # noqa: E402


@pytest.fixture(scope="module")
def domain():
    cfg = load_config("papl")
    return DomainRandomizer(cfg.domain_rand.params, "test")


def test_only_the_parameter_an_actor_reads_moves_its_action(domain):
    """An actor whose FL hip target is 2 x (normalised com_shift[1]) and nothing else: com_shift[1]'s
    sensitivity is 2 x (its normalised testing span) x action_scale on that one joint (of 12; of the 4
    hips), every other parameter's is 0, and clipping moves it only on samples outside [-1, 1]."""
    names = list(X_INT_NAMES)
    j = names.index("com_shift[1]")
    assert len(names) == X_INT_DIM

    def actor(obs):
        a = torch.zeros(len(obs["x_int"]), 12)
        a[:, 3] = 2.0 * obs["x_int"][:, j]                        # joint 3: FL hip
        return a
    x = torch.zeros(40, X_INT_DIM)
    x[:20, j] = torch.linspace(-0.5, 0.5, 20)                     # inside the training column
    x[20:, j] = torch.linspace(1.2, 2.0, 20)                      # outside it
    obs = TensorDict({"x_int": x, "o": torch.zeros(40, 45)}, batch_size=[40])
    r = probe_x_int.sensitivities(actor, obs, domain, action_scale=0.25)
    lo, hi = (domain.normalise(v[None])[0][j] for v in (domain.test_low, domain.test_high))
    expected = 2.0 * (hi - lo) * 0.25 * 1000.0                    # mrad on the one joint
    assert r["com_shift[1]"]["all"] == pytest.approx(expected / 12, rel=1e-5)
    assert r["com_shift[1]"]["hip"] == pytest.approx(expected / 4, rel=1e-5)
    assert all(v["all"] == 0.0 for k, v in r.items() if k not in ("com_shift[1]", "shuffled", "clip +-1"))
    clip = r["clip +-1"]
    assert clip["samples"] == 20                                  # the rows with a column outside [-1, 1]
    moved = 2.0 * (x[20:, j] - 1.0).abs().mean().item() * 0.25 * 1000.0
    assert clip["all"] == pytest.approx(moved / 12, rel=1e-5)


def test_the_realized_posture_is_the_slope_of_the_trunk_offset_against_the_shift_per_window():
    rng = np.random.default_rng(0)
    cy = rng.uniform(-0.1, 0.1, 200)
    win = np.array(["four_feet"] * 100 + ["right_feet"] * 100, dtype=object)
    off = np.where(win == "four_feet", -0.5 * cy, 0.01 + 0.0 * cy)              # one stance moves back, one does not
    ok = np.ones(200, bool)
    ok[:5] = False
    off[:5] = 9.0                                                              # unusable rows are left out
    r = probe_x_int.realized_posture([(win[:120], off[:120], cy[:120], ok[:120]),
                                      (win[120:], off[120:], cy[120:], ok[120:])])
    assert r["four_feet"]["slope"] == pytest.approx(-0.5) and r["four_feet"]["samples"] == 95
    assert r["right_feet"]["slope"] == pytest.approx(0.0, abs=1e-9)
    r = probe_x_int.realized_posture([(win[:100], off[:100], cy[:100], ok[:100])])
    assert r["right_feet"] == {"slope": None, "samples": 0}


def test_probe_cli_rides_and_probes_two_networks_and_names_a_bad_flag(policy_pair):
    a, b = policy_pair
    r = run_script("probe_x_int.py", "--checkpoint", str(a), "--checkpoint", str(b), "--trials", "2",
                   "--duration_s", "0.5", "--every", "5")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["trials"] == 2 and out["observations"] == 2 * 5    # 25 steps, every 5th kept, 2 trials
    nets = list(out["networks"].values())
    assert len(nets) == 2 and set(nets[0]) == set(nets[1])
    assert "com_shift[1]" in nets[0] and "joint_kp" in nets[0] and "joint_kp[0]" not in nets[0]
    assert all(v["all"] >= 0 for v in nets[0].values() if v["all"] is not None)
    assert nets[0]["shuffled"] != nets[1]["shuffled"]             # two networks of different weights
    assert set(out["realized_posture"]) == {"four_feet", "right_feet"}
    ref = out["moved_reference"]                                  # rewards.com_references' ask, gain 0.5:
    assert set(ref) == {"com_shift[0]", "com_shift[1]"}           # 5 cm each way turns the hips ~0.23 rad
    assert 400 < ref["com_shift[1]"]["hip"] < 520 and ref["com_shift[1]"]["hip"] > ref["com_shift[0]"]["hip"]
    bad = run_script("probe_x_int.py", "--checkpoint", str(a), "--every", "0")
    assert bad.returncode == 2 and "--every" in bad.stderr and "Traceback" not in bad.stderr


@pytest.fixture(scope="module")
def policy_pair(experts):
    root, a, b = experts
    return a, b


def test_probe_com_correction_gain_zero_is_the_plain_ride_and_names_a_bad_flag(policy_pair):
    """scripts/probe_com_correction.py: one ride per gain, each summarised (its violations by window);
    a gain that is not a number is a clear error."""
    a, _ = policy_pair
    r = run_script("probe_com_correction.py", "--checkpoint", str(a), "--gains", "0,1", "--trials", "2",
                   "--duration_s", "1", "--commands", "1.0,0.0")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out["gains"]) == {"0.0", "1.0"}
    for s in out["gains"].values():
        assert s["trials"] == 2 and 0 <= s["violated"] <= 2 and sum(s["windows"].values()) == s["violated"]
    bad = run_script("probe_com_correction.py", "--checkpoint", str(a), "--gains", "x")
    assert bad.returncode == 2 and "--gains" in bad.stderr and "Traceback" not in bad.stderr


def test_probe_com_correction_acts_only_in_the_named_windows(policy_pair):
    """--windows: the correction added where the clock is in a named window, the policy's action elsewhere;
    an unknown window is a clear error."""
    import importlib.util
    import math
    import torch
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    spec = importlib.util.spec_from_file_location("pcc", os.path.join(root, "scripts", "probe_com_correction.py"))
    pcc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pcc)

    class Fake:
        def delta_actions(self, x_int, phase):
            return np.ones((len(phase), 12))

    env = type("Env", (), {"phase": np.array([1.0 * math.pi, 1.5 * math.pi])})()   # dismount, PUSHING
    act = pcc.corrected(Fake(), 0.5, ["dismount"])(lambda obs: torch.zeros(2, 12), env)
    a = act({"x_int": torch.zeros(2, 35)})
    assert torch.allclose(a[0], torch.full((12,), 0.5)) and torch.allclose(a[1], torch.zeros(12))
    every = pcc.corrected(Fake(), 0.5)(lambda obs: torch.zeros(2, 12), env)({"x_int": torch.zeros(2, 35)})
    assert torch.allclose(every, torch.full((2, 12), 0.5))
    bad = run_script("probe_com_correction.py", "--checkpoint", str(policy_pair[0]), "--windows", "landing")
    assert bad.returncode == 2 and "--windows" in bad.stderr and "Traceback" not in bad.stderr


def test_probe_lateral_offset_sets_every_trials_c_y_and_names_a_bad_flag(policy_pair):
    """scripts/probe_lateral_offset.py (session 42): one ride per (c_y, b), every trial's drawn c_y the one asked
    for (the script checks it), each summarised; a --com_y that is not a number is a clear error."""
    a, _ = policy_pair
    r = run_script("probe_lateral_offset.py", "--checkpoint", str(a), "--trials", "2", "--duration_s", "0.5",
                   "--commands", "1.0,0.0", "--com_y=-0.1", "--offsets=0,0.03", "--hold_phase", "4.712")
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out["results"]) == {"-0.1"} and set(out["results"]["-0.1"]) == {"0.0", "0.03"}
    for s in out["results"]["-0.1"].values():
        assert s["trials"] == 2 and sum(s["windows"].values()) == s["violated"]
    bad = run_script("probe_lateral_offset.py", "--checkpoint", str(a), "--com_y", "left")
    assert bad.returncode == 2 and "--com_y" in bad.stderr and "Traceback" not in bad.stderr
    for phases in ("1.6", "1.6,2.5", "1.7,1.7", "2,0.5", "hop"):
        bad = run_script("probe_lateral_offset.py", "--checkpoint", str(a), "--phases", phases)
        assert bad.returncode == 2 and "--phases" in bad.stderr and "Traceback" not in bad.stderr


def test_the_lateral_offset_is_the_references_trunk_move_in_its_windows():
    """probe_lateral_offset.lateral_offset: b times the references' lateral column (PUSHING's at 1.5 pi), in
    action units, added in the named windows only; b = 0 is the policy's action."""
    import importlib.util
    import math
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    spec = importlib.util.spec_from_file_location("plo", os.path.join(root, "scripts", "probe_lateral_offset.py"))
    plo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(plo)
    jac_c, jac_p = np.zeros((12, 2)), np.zeros((12, 2))
    jac_c[:, 1], jac_p[:, 1] = 1.0, np.arange(12.0)
    env = type("Env", (), {"phase": np.array([1.5 * math.pi, 0.5 * math.pi])})()   # PUSHING, CARVING
    act = plo.lateral_offset(jac_c, jac_p, 0.25, 0.02, ["pushing"])(lambda obs: torch.zeros(2, 12), env)
    a = act({})
    np.testing.assert_allclose(a[0].numpy(), np.arange(12.0) * 0.02 / 0.25, rtol=1e-6)
    assert torch.all(a[1] == 0)
    every = plo.lateral_offset(jac_c, jac_p, 0.25, 0.02, None)(lambda obs: torch.zeros(2, 12), env)({})
    np.testing.assert_allclose(every[1].numpy(), np.full(12, 0.08), rtol=1e-6)
    same = plo.lateral_offset(jac_c, jac_p, 0.25, 0.0, None)(lambda obs: torch.ones(2, 12), env)({})
    assert torch.all(same == 1)
    # --phases (session 44): a stretch of the clock in units of pi instead of the named windows, wrapping through 0
    hop = type("Env", (), {"phase": np.array([1.65, 1.95, 0.1, 1.5]) * math.pi})()
    d = plo.lateral_offset(jac_c, jac_p, 0.25, 0.02, ["carving"], (1.6, 1.9))(lambda obs: torch.zeros(4, 12), hop)({})
    assert torch.any(d[0] != 0) and torch.all(d[1:] == 0)              # 1.65 pi only; the windows ignored
    np.testing.assert_array_equal(plo.in_phase_range(hop.phase, 1.8, 0.2), [False, True, True, False])
    np.testing.assert_array_equal(plo.in_phase_range(hop.phase + 2 * math.pi, 1.6, 1.9), [True, False, False, False])
