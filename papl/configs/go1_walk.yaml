# go1_walk: the control experiment of issue 11 and the walking baseline of Sec. V-D.  The plain Go1
# on flat ground with legged_gym's flat-terrain velocity-tracking recipe (legged_robot_config.py and
# the A1 flat config), the same PD, action scale, simulator and runner as papl (papl/envs/walk_env.py).
# Differences from legged_gym: the yaw rate is commanded directly (no heading command); the robot is
# randomised by Table I (PD gains 36-44 / 0.8-1.2, payload, CoM, friction 0.8-1.2) instead of
# legged_gym's friction range alone; the PD is Table I's (K_P 40) where legged_gym's A1 uses 20.
inherit: base.yaml

env:
  class_name: papl.envs.walk_env:WalkEnv
  episode_length_s: 20.0       # legged_gym: 20 s

commands:
  resampling_time_s: 10.0      # legged_gym: 10 s
  lin_vel_x: [-1.0, 1.0]       # legged_gym's ranges
  ang_vel_yaw: [-1.0, 1.0]
  curriculum:
    enabled: false             # legged_gym's flat recipe samples the ranges uniformly

domain_rand:
  push_interval_s: 15.0        # legged_gym: a push every 15 s ...
  push_body_speed: 1.0         # ... of up to 1 m/s
  push_deck_speed: 0.0

robot:
  init_noise:
    body_xy: 0.5               # m, start anywhere near the origin
    body_yaw: 0.0              # (the walk draws the yaw uniformly in +- pi)
    joint_pos: 0.1

termination:
  max_body_tilt: 1.0           # rad (legged_gym ends on a base contact; the overturn keeps PyBullet sane)
  trunk_contact: true

rewards:
  only_positive_rewards: true
  scales:                      # legged_gym's base scales with the A1 overrides (torques, dof_pos_limits)
    tracking_lin_vel: 1.0
    tracking_ang_vel: 0.5
    lin_vel_z: -2.0
    ang_vel_xy: -0.05
    torques: -0.0002
    dof_acc: -2.5e-7
    action_rate: -0.01
    feet_air_time: 1.0
    collision: -1.0
    dof_pos_limits: -10.0

runner:
  max_iterations: 2000
  obs_groups:
    actor: [o]
    critic: [o]
  actor:                       # legged_gym's actor: MLP(512, 256, 128), elu, init std 1
    backbone: mlp
    phase_group: null          # no phase clock
    encoders: {}
  critic:
    hidden_dims: [512, 256, 128]
    backbone: mlp
    phase_group: null
