task: papl
world_size: 1
env:
  class_name: papl.envs.skate_env:SkateEnv
  num_envs: 256
  episode_length_s: 20.0
  env_spacing: 6.0
  board_start_speed:
  - 0.0
  - 1.5
  init_phase:
  - 0.0
  - 6.2832
  phase_rate: 1.0
  pushing_start:
    enabled: true
    phase:
    - 3.1416
    - 5.6549
    probability: 0.5
    board_speed:
    - 0.0
    - 0.0
  transition_start:
    enabled: false
    probability: 1.0
    windows:
    - dismount
    - mount
    progress:
    - 0.0
    - 1.0
    board_speed:
    - 0.0
    - 0.0
  snapshot_start:
    enabled: true
    file: resources/starts/prehop_protocol_cmd_lean_wip.npz
    probability: 0.5
    blend:
    - 1.0
    - 1.0
    without: []
    restore_x_int: true
    restore_command: true
  seed: 1
  device: cpu
  num_workers: 0
  worker_timeout_s: 30.0
sim:
  dt: 0.005
  substeps: 4
  solver_iterations: 10
  restitution_velocity_threshold: 0.2
  deck_restitution: 0.0
  ground_restitution: 0.0
  gravity: 9.81
  blowup_speed: 30.0
  blowup_height: 3.0
  contact_force: mean
robot:
  urdf: go1.urdf
  torque_limit: 33.5
  action_scale: 0.25
  clip_actions: 10.0
  crouch:
    hip_to_foot: 0.22
    foot_inset: 0.035
  init_noise:
    body_xy: 0.02
    body_yaw: 0.05
    joint_pos: 0.05
skateboard:
  urdf: skateboard.urdf
  wheel_radius: 0.028
  steering:
    gamma1:
    - 1.0
    - 0.7
    gamma2:
    - 1.12
    - 0.9
  propulsion:
    enabled: true
    axle_load_share: 0.5
    tau_static: 0.01
    mu_r: 0.002
    c_omega: 2.0e-05
    epsilon: 0.5
domain_rand:
  mode: train
  params:
    payload_mass:
      train:
      - 0.0
      - 1.5
      test:
      - 0.0
      - 3.0
    com_shift:
      train:
      - -0.05
      - 0.05
      test:
      - -0.1
      - 0.1
    friction:
      train:
      - 0.8
      - 1.2
      test:
      - 0.7
      - 2.0
    restitution:
      train:
      - 0.0
      - 0.1
      test:
      - 0.0
      - 0.15
    joint_kp:
      train:
      - 36.0
      - 44.0
      test:
      - 34.0
      - 46.0
    joint_kd:
      train:
      - 0.8
      - 1.2
      test:
      - 0.7
      - 1.3
    deck_mass:
      train:
      - 3.5
      - 4.5
      test:
      - 3.0
      - 5.0
    truck_kp:
      train:
      - 45.0
      - 50.0
      test:
      - 40.0
      - 55.0
    truck_kd:
      train:
      - 2.5
      - 3.0
      test:
      - 2.2
      - 3.3
    bushing_kp:
      train:
      - 30.0
      - 35.0
      test:
      - 25.0
      - 40.0
    bushing_kd:
      train:
      - 1.8
      - 2.0
      test:
      - 1.5
      - 2.3
  bushing_kp_scale: 1.0
  bushing_curriculum:
    enabled: true
    start: 3.0
    end: 1.0
    step: 0.25
    advance_survival_s: 5.0
    window: 256
  test_share: 0.0
  test_curriculum:
    enabled: true
    start: 0.0
    end: 0.8
    step: 0.1
    advance_survival_s: 12.0
    window: 128
  draw_ranges:
    bushing_kp:
    - 25.0
    - 33.0
    payload_mass:
    - 1.0
    - 3.0
    com_shift:
    - - -0.09
      - 0.09
    - - -0.1
      - 0.1
    - - -0.1
      - 0.1
  draw_ranges_share: 1.0
  failure_replay:
    enabled: false
    probability: 0.3
    buffer: 256
  push_interval_s: 3.0
  push_body_speed: 0.3
  push_deck_speed: 0.2
commands:
  resampling_time_s: 5.0
  lin_vel_x:
  - 0.0
  - 1.5
  ang_vel_yaw:
  - -0.5
  - 0.5
  curriculum:
    enabled: true
    num_bins_v: 15
    num_bins_w: 10
    init_v:
    - 0.0
    - 0.3
    init_w:
    - -0.1
    - 0.1
    threshold_v: 0.7
    threshold_w: 0.7
    min_samples: 25
phase:
  period_range:
  - 4.0
  - 12.0
scan:
  x_points:
  - -0.6
  - -0.5
  - -0.4
  - -0.3
  - -0.2
  - -0.1
  - 0.0
  - 0.1
  - 0.2
  - 0.3
  - 0.4
  - 0.5
  - 0.6
  y_points:
  - -0.3
  - -0.2
  - -0.1
  - 0.0
  - 0.1
  - 0.2
  - 0.3
termination:
  max_body_tilt: 1.0
  max_body_board_distance: 0.5
  max_board_tilt: 1.0
  trunk_contact: true
normalization:
  ang_vel: 0.25
  dof_vel: 0.05
  lin_vel: 2.0
  contact_force: 0.01
  wheel_omega: 0.02
  command_scale:
  - 2.0
  - 1.0
  clip_observations: 100.0
  clip_x_int: null
rewards:
  scales:
    command: 5.0
    body_position: 2.0
    foot_position: 2.0
    riding_posture: 2.0
    foot_slip: 1.0
    contact_pattern: -2.0
    foot_clearance: -0.4
    alignment_body_tilt: 2.0
    alignment_body_yaw: 2.0
    alignment_velocity: 1.0
    alignment_feet: 2.0
    smoothness_action_rate: 0.0
    smoothness_dof_vel: 0.0
    smoothness_dof_acc: 0.0
    smoothness_torque: 0.0
    smoothness_power: 0.0
    stabilization_body_acc: 0.0
    stabilization_body_angvel: 0.0
    stabilization_body_vz: 0.0
    stabilization_deck_acc: 0.0
    stabilization_deck_pitch_rate: 0.0
    stabilization_deck_angacc: 0.0
    safety_foot_edge: -2.0
    safety_foot_force: 0.0
    safety_collision: -10.0
    termination: -6.0
    safety_joint_limit: -2.0
    carving_deck_roll: 3.0
    coast_speed: 5.0
    pushing_deck_level: 0.0
  scale_by_dt: true
  only_positive_rewards: false
  exp_negative:
    enabled: false
    sigma: 0.02
  total_scale: 1.0
  temperatures:
    command: 0.3
    body_position: 0.2
    foot_position: 0.3
    riding_posture: 0.4
    foot_slip: 0.4
    alignment_body_tilt: 0.5
    alignment_body_yaw: 0.2
    alignment_velocity: 0.3
    alignment_feet: 0.9
    carving_deck_roll: 0.05
    coast_speed: 0.3
    pushing_deck_level: 0.1
  carving_roll:
    max_roll: 0.15
    min_speed: 0.3
  coast_speed_on_deck: true
  coast_speed_dismount: true
  coast_speed_overspeed: 1.0
  pushing_deck_level_mount: false
  clearance_height: 0.1
  contact_force_limit: 80.0
  edge_margin: 0.02
  collision_calves: true
  soft_joint_limit: 0.95
  riding_posture_pushing:
  - 0.7
  - 0.0
  pushing:
    body_y: 0.0
    body_height: 0.322
    left_foot_out: 0.09
    right_foot_in: 0.06
  pushing_stroke:
    enabled: false
    strokes: 2.0
    duty: 0.5
    amplitude: 0.07
    center: -0.05
    lift: 0.08
    offset: 0.5
    weights:
    - 1.0
    - 0.8
    - 1.0
    two_sided: true
  com_references:
    enabled: false
    gain: 0.2
  transition_refs:
    enabled: true
    lift: 0.08
    ground_x_weight: 0.2
runner:
  num_steps_per_env: 24
  max_iterations: 1500
  save_interval: 25
  logger: tensorboard
  check_for_nan: true
  overlap_collection: true
  critic_warmup_iterations: 0
  kickstart:
    experts:
    - dismount=resources/policies/papl_dismount_wip
    - pushing=resources/policies/papl_calf_wip
    - carving,mount=resources/policies/papl_merged_wip
    windows:
    - 0.8
    - 1.2
    - 1.8
    - 2.2
    handoff: shared
    com_correction: true
    com_correction_windows:
    - pushing
    com_correction_axes:
    - y
    com_correction_sides:
    - right
    coef: 0.2
    coef_end: 0.0
    decay_iterations: 0
    num_epochs: 4
    num_mini_batches: 4
    learning_rate: 0.0001
    window_weights:
      carving: 1.0
      dismount: 0.0
      pushing: 1.0
      mount: 1.0
    phase_weights:
    - - 1.6
      - 1.8
      - 0.0
  obs_groups:
    actor:
    - o
    - x_scan
    - x_int
    - x_ext
    critic:
    - o
    - x_scan
    - x_full
  actor:
    class_name: papl.modules.papl_model:PaplModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    backbone: film
    obs_normalization: false
    phase_group: o
    phase_index:
    - 7
    - 8
    backbone_cfg: {}
    encoders:
      x_scan:
        class_name: ScanEncoder
        rows: null
        cols: null
        hidden: 32
        output_dim: 16
      x_int:
        class_name: IntrinsicEncoder
        hidden_dims:
        - 128
        - 64
        output_dim: 16
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 0.1
      std_range:
      - 0.05
      - 0.15
  critic:
    class_name: papl.modules.papl_model:PaplModel
    hidden_dims:
    - 1024
    - 512
    - 256
    activation: elu
    backbone: film
    obs_normalization: false
    phase_group: o
    phase_index:
    - 7
    - 8
    backbone_cfg: {}
    encoders: {}
  algorithm:
    class_name: PPO
    learning_rate: 3.0e-05
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.001
    max_grad_norm: 1.0
    schedule: fixed
    desired_kl: 0.01
walk:
  default_hip: 0.1
  default_thigh:
  - 0.8
  - 1.0
  default_calf: -1.5
  start_height: 0.34
  lin_vel_y:
  - -1.0
  - 1.0
  min_command: 0.2
  tracking_sigma: 0.25
  base_height_target: 0.3
  feet_air_time_target: 0.5
  noise_level: 1.0
  obs_noise:
    lin_vel: 0.1
    ang_vel: 0.2
    gravity: 0.05
    dof_pos: 0.01
    dof_vel: 1.5
camera:
  height: 128
  width: 256
  fov_x_deg: 120.0
  offset_B:
  - 0.0
  - 0.0
  - -0.06
  near: 0.02
  augment:
    p_noise: 0.2
    noise_density: 0.05
    p_blank: 0.05
distill:
  obs_history: 10
  mask_history: 5
  num_steps_per_env: 24
  max_iterations: 300
  save_interval: 25
  learning_rate: 0.001
  num_updates: 8
  batch_size: 128
  buffer_size: 20000
  beta_iterations: 50
  teacher_envs: 0.25
  estimators:
    hidden: 32
    conv_channels: 32
    image_channels:
    - 8
    - 16
    - 32
    image_pool: 4
