# papl_no_extero: No scan input for actor or critic (No-Extero).
inherit: papl.yaml

runner:
  obs_groups:
    actor: [o, x_int, x_ext]
    critic: [o, x_full]
