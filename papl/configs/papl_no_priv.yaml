# papl_no_priv: The actor sees o alone (No-Priv); the critic stays privileged.
inherit: papl.yaml

runner:
  obs_groups:
    actor: [o]
    critic: [o, x_scan, x_full]
