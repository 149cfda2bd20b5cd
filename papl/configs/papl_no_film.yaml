# papl_no_film: Standard MLP backbones for actor and critic (paper Fig. 6, No-FiLM).
inherit: papl.yaml

runner:
  actor: {backbone: mlp}
  critic: {backbone: mlp}
