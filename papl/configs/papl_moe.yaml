# papl_moe: A phase-blended mixture-of-experts MLP as the actor backbone (MoE).
inherit: papl.yaml

runner:
  actor: {backbone: moe, backbone_cfg: {num_experts: 3}}
