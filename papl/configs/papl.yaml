# PAPL: the full method (paper Sec. IV).  Inherits every key from base.yaml.
inherit: base.yaml

rewards:
  scales:                      # Table III coefficients; each term: papl/envs/rewards.py
    # mode-dependent R_dep (CARVING / PUSHING columns; nothing in TRANSITION)
    command: 5.0                          # r1
    body_position: 2.0                    # r2
    foot_position: 2.0                    # r3
    riding_posture: 2.0                   # r4
    foot_slip: 1.0                        # r5
    contact_pattern: -2.0                 # r6
    foot_clearance: -0.4                  # r7
    # mode-independent R_ind
    alignment_body_tilt: 2.0              # r8
    alignment_body_yaw: 2.0
    alignment_velocity: 1.0
    alignment_feet: 2.0
    smoothness_action_rate: -5.0e-6       # r9
    smoothness_dof_vel: -1.0e-6
    smoothness_dof_acc: -1.0e-7
    smoothness_torque: -4.0e-7
    smoothness_power: -1.0e-6
    stabilization_body_acc: -1.0e-6       # r10
    stabilization_body_angvel: -7.0e-2
    stabilization_body_vz: -2.0
    stabilization_deck_acc: -1.0e-5
    stabilization_deck_pitch_rate: -1.0e-4
    stabilization_deck_angacc: -1.0e-4
    safety_foot_edge: -2.0                # r11
    safety_foot_force: -1.0
    safety_collision: -2.5
    termination: -6.0
    safety_joint_limit: -2.0
    # training aids (issue 11; not in Table III; 0: off)
    carving_deck_roll: 0.0                # CARVING: the deck roll whose turn is c_omega (rewards.carving_roll)
    coast_speed: 0.0                      # the mount and CARVING: the deck's speed kept up to c_v (temperatures)
    pushing_deck_level: 0.0               # PUSHING: the deck level, the roll of a straight push (rewards.pushing_deck_level_mount)
    pushing_overspeed: 0.0                # PUSHING: the deck's speed above c_v + rewards.pushing_overspeed_margin (m/s; < 0 charges it)
