"""FiLM backbone, encoders, the PAPL actor/critic and its ablations."""
import math

import pytest
import torch
from tensordict import TensorDict

from papl.modules.film import FiLMMLP, MoEMLP, PlainMLP
from papl.modules.papl_model import PaplModel
from papl.tasks import get_task_config, task_names, train_cfg
from rsl_rl.modules import MLP

DIMS = {"o": 45, "x_scan": 182, "x_ext": 14, "x_int": 35, "x_full": 113}


def fake_obs(n=6, phase=0.3):
    g = torch.Generator().manual_seed(0)
    obs = {k: torch.randn(n, d, generator=g) for k, d in DIMS.items()}
    obs["o"][:, 7], obs["o"][:, 8] = math.cos(phase), math.sin(phase)
    return TensorDict(obs, batch_size=[n])


def test_film_with_zeroed_generators_equals_the_mlp():
    torch.manual_seed(0)
    film = FiLMMLP(2 + 10, 3, [16, 8], "elu")
    mlp = MLP(10, 3, [16, 8], "elu")
    with torch.no_grad():
        linears = [m for m in mlp if isinstance(m, torch.nn.Linear)]
        for src, dst in zip(list(film.layers) + [film.head], linears):
            dst.weight.copy_(src.weight); dst.bias.copy_(src.bias)
    x = torch.randn(5, 10)
    for phi in (0.0, 1.0, 4.0):                                    # at init: gamma = 1, beta = 0 at any phase
        phase = torch.tensor([[math.cos(phi), math.sin(phi)]]).expand(5, 2)
        assert torch.allclose(film(torch.cat([phase, x], 1)), mlp(x), atol=1e-6)


def test_film_output_depends_on_phase_alone_once_trained():
    torch.manual_seed(0)
    film = FiLMMLP(2 + 10, 3, [16, 8], "elu")
    torch.nn.init.normal_(film.generator[-1].weight, std=0.5)     # as after some training
    x = torch.randn(1, 10)
    a = film(torch.cat([torch.tensor([[1.0, 0.0]]), x], 1))
    b = film(torch.cat([torch.tensor([[0.0, 1.0]]), x], 1))
    assert not torch.allclose(a, b)


def test_moe_and_plain_backbones():
    x = torch.randn(4, 12)
    assert MoEMLP(12, 3, [8], num_experts=3)(x).shape == (4, 3)
    p = PlainMLP(12, 3, [8])
    y = x.clone(); y[:, :2] += 5.0                                 # the phase columns are ignored
    assert torch.equal(p(x), p(y))


@pytest.mark.parametrize("task", ["papl", "papl_no_film", "papl_no_extero", "papl_no_priv", "papl_moe"])
def test_each_task_builds_actor_and_critic(task):
    tc = train_cfg(get_task_config(task))
    obs = fake_obs()
    models = {}
    for name, out in (("actor", 12), ("critic", 1)):
        cfg = dict(tc[name]); cfg.pop("class_name")
        models[name] = PaplModel(obs, tc["obs_groups"], name, out, **cfg)
    a, c = models["actor"], models["critic"]
    assert a(obs, stochastic_output=True).shape == (6, 12) and c(obs).shape == (6, 1)
    expected_actor = {"papl": 91, "papl_no_film": 91, "papl_moe": 91, "papl_no_extero": 45 + 16 + 14,
                      "papl_no_priv": 45}[task]
    assert a.latent_dim == 2 + expected_actor                     # Phi + Table II's actor inputs
    assert ("x_scan" in a.obs_groups) == (task not in ("papl_no_extero", "papl_no_priv"))
    assert a.backbone == {"papl_no_film": "mlp", "papl_moe": "moe"}.get(task, "film")
    assert c.latent_dim == 2 + 45 + (0 if task == "papl_no_extero" else 182) + 113


def test_jit_export_matches_the_model():
    tc = train_cfg(get_task_config("papl"))
    obs = fake_obs()
    cfg = dict(tc["actor"]); cfg.pop("class_name")
    a = PaplModel(obs, tc["obs_groups"], "actor", 12, **cfg)
    j = torch.jit.script(a.as_jit())
    x = torch.cat([obs[g] for g in tc["obs_groups"]["actor"]], -1)
    assert torch.allclose(j(x), a(obs), atol=1e-6)


def test_missing_group_is_a_clear_error():
    obs = fake_obs()
    with pytest.raises(ValueError, match=r"observation groups \['x_cam'\] are not produced"):
        PaplModel(obs, {"actor": ["o", "x_cam"]}, "actor", 12)


def test_all_tasks_registered():
    assert task_names() == sorted(["papl", "papl_no_film", "papl_no_extero", "papl_no_priv", "papl_moe", "papl_distill", "go1_walk"])


def _actor(obs, **extra):
    tc = train_cfg(get_task_config("papl"))
    cfg = dict(tc["actor"]); cfg.pop("class_name")
    cfg["distribution_cfg"] = dict(cfg["distribution_cfg"], init_std=0.3)
    cfg.update(extra)
    return PaplModel(obs, tc["obs_groups"], "actor", 12, **cfg)


def _two_phase_obs(n, inside, outside):
    """n observations at phase ``outside`` followed by n at phase ``inside`` (rad)."""
    a, b = fake_obs(n, phase=outside), fake_obs(n, phase=inside)
    return TensorDict({k: torch.cat([a[k], b[k]]) for k in a.keys()}, batch_size=[2 * n])


def test_phase_std_scales_scale_the_sampled_noise_in_their_window_only():
    from papl.modules.distributions import PhaseScaledGaussian
    obs = _two_phase_obs(3, inside=1.8 * math.pi, outside=0.3)
    torch.manual_seed(0)
    plain = _actor(obs)
    torch.manual_seed(1)
    scaled = _actor(obs, phase_std_scales=[[1.6, 2.0, 0.5], [1.9, 2.0, 0.25]])
    assert isinstance(scaled.distribution, PhaseScaledGaussian)
    scaled.load_state_dict(plain.state_dict())            # the same parameters: checkpoints load either way
    assert torch.equal(scaled(obs), plain(obs))           # the mean action (the exported policy) unchanged
    scaled(obs, stochastic_output=True)
    plain(obs, stochastic_output=True)
    ratio = scaled.output_std / plain.output_std
    assert torch.allclose(ratio[:3], torch.ones(3, 12)) and torch.allclose(ratio[3:], torch.full((3, 12), 0.5))
    # the later entry wins where both hold: 1.95 pi takes 0.25; PPO's log-probability uses the scaled std
    obs2 = _two_phase_obs(2000, inside=1.95 * math.pi, outside=1.7 * math.pi)
    torch.manual_seed(2)
    act = scaled(obs2, stochastic_output=True)
    noise = act - scaled(obs2)
    assert abs(noise[:2000].std().item() / (0.3 * 0.5) - 1) < 0.05
    assert abs(noise[2000:].std().item() / (0.3 * 0.25) - 1) < 0.05
    scaled(obs2, stochastic_output=True)
    want = torch.distributions.Normal(scaled(obs2), scaled.output_std).log_prob(act).sum(-1)
    assert torch.allclose(scaled.get_output_log_prob(act), want, atol=1e-4)


@pytest.mark.parametrize("entries, match", [([[1.8, 1.6, 0.5]], "from < to"), ([[1.6, 2.0, 0.0]], "scale > 0"),
                                            ([[1.6, 2.5, 0.5]], "to <= 2"), ([[1.6, 0.5]], r"\[from, to, scale\]"),
                                            ([[1.6, 2.0, "half"]], "must be numbers")])
def test_bad_phase_std_scales_are_named_errors(entries, match):
    with pytest.raises(ValueError, match=match):
        _actor(fake_obs(), phase_std_scales=entries)


def test_phase_std_scales_need_a_phase_and_a_gaussian():
    obs = fake_obs()
    with pytest.raises(ValueError, match="phase_group"):
        _actor(obs, phase_std_scales=[[1.6, 2.0, 0.5]], phase_group=None, backbone="mlp")
    with pytest.raises(ValueError, match="GaussianDistribution"):
        _actor(obs, phase_std_scales=[[1.6, 2.0, 0.5]],
               distribution_cfg={"class_name": "HeteroscedasticGaussianDistribution", "init_std": 0.3})
