# Base configuration: every key of every task is defined and documented here.
# A task file says `inherit: base.yaml` (or another task) and overrides keys;
# a key that is not defined here is an error (papl/config.py).

env:
  class_name: papl.envs.skate_env:SkateEnv   # the environment class ("module:Class"); go1_walk: WalkEnv
  num_envs: 16                 # environments simulated together (one PyBullet world)
  episode_length_s: 20.0       # time-out of an episode, s (flagged as time_outs for rsl-rl)
  env_spacing: 6.0             # m between neighbouring environment origins on the grid
  board_start_speed: [0.0, 0.0]  # m/s [low, high]: board and robot start rolling forward at a speed drawn
                               # uniformly per reset (the paper starts at rest: [0, 0])
  init_phase: [0.0, 0.0]       # rad [low, high]: phase phi_0 at a reset, drawn uniformly (the paper gives no
                               # phi_0; [0, 6.2832] lets every episode start in any mode; issue 11)
  phase_rate: 1.0              # rate of the phase clock from a reset on: 1 runs it in real time (the paper); 0 holds
                               # phi at phi_0 for the whole episode (issue 11's stepping stones, trained as
                               # evaluate.py --hold_phase tests them: pushing alone at 4.712, carving alone at 1.571)
  pushing_start:               # training aid (issue 11): an episode whose phi_0 falls in `phase` starts in the
                               # PUSHING reference pose of Table III (q^pushing, the body at p^pushing_B: right
                               # feet on the deck, left feet on the ground beside it) with the board rolling at
                               # `board_speed` (default at rest); the others start in rho_0 (the crouch q0 on
                               # the deck) at board_start_speed.
                               # Off: rho_0 for every episode (the paper)
    enabled: false
    phase: [3.1416, 5.6549]    # rad [low, high]: the phi_0 window (pi to the end of PUSHING at 1.8 pi)
    probability: 1.0           # share of the episodes starting in the window that take the pose (the
                               # others start in rho_0, as the evaluation does)
    board_speed: [0.0, 0.0]    # m/s [low, high]: the board and the robot's forward speed at a pushing start
                               # (the left feet land sliding on the ground, as mid-push)
  transition_start:            # training aid (issue 11, session 9): reference state initialisation of the
                               # transitions.  An episode whose phi_0 falls in a TRANSITION window (and that
                               # pushing_start did not take) starts in the transition references' pose at phi_0
                               # (references.py: mode_references, rewards.transition_refs.lift; the joints by the
                               # leg IK, the trunk level at its reference) with the board at rest: mid-mount,
                               # one left foot may start in the air.  Off: rho_0 (the paper)
    enabled: false
    probability: 1.0           # share of the episodes starting in a window that take the pose
    windows: [dismount, mount] # the windows that take it: dismount [0.8 pi, 1.2 pi], mount [1.8 pi, 0.2 pi]
    progress: [0.0, 1.0]       # [low, high] of the progress u through its window (0: its start, 1: its end) at
                               # which a transition start begins: phi_0 is drawn again there.  [0.75, 1.0] starts
                               # the mount with FL on the deck and RL on its way (a reverse curriculum's first
                               # stage); [0, 1] keeps phi_0 as init_phase drew it
    board_speed: [0.0, 0.0]    # m/s [low, high]: the board and the robot start rolling forward at a speed drawn
                               # from this (0: at rest).  After a push the board rolls at about c_v, and a rolling
                               # board steers under a leaning rider (Eq. 1), where a still one cannot
  snapshot_start:              # training aid (issue 11, session 11; papl/envs/snapshots.py): an episode starts in a
                               # state recorded from a policy's own rollouts (scripts/record_starts.py: the trunk
                               # relative to the board, the joints, the board's speed, the clock's phase; since
                               # session 12 also the joint velocities, a_{t-1}, the deck's roll and the axles), e.g.
                               # the mount from where the push leaves the robot.  Takes precedence over
                               # pushing_start and transition_start.  Off: rho_0 (the paper)
    enabled: false
    file: ""                   # the .npz of states (relative to the repository root or absolute)
    probability: 1.0           # share of the episodes that start in a recorded state (one drawn uniformly)
    blend: [1.0, 1.0]          # [low, high] of alpha, drawn per start: the transition references' pose at the
                               # recorded phase (env.transition_start's pose, at the board speed drawn for it)
                               # moved a share alpha toward the recorded state (trunk, joints, velocities, board
                               # speed; the dynamic state from 0).  1: the state as recorded; [0, a] with a
                               # rising: a reverse curriculum in state space, from the references a policy
                               # mounts from to where another hands over
    without: []                # parts of the recorded dynamic state (snapshots.DYNAMIC_SHAPES: qd, last_action,
                               # board_q, board_qd) not restored: they start at 0, as before session 12.
                               # [last_action]: the state a "fresh" hand-off leaves (merge_runner.PhaseExperts)
    restore_x_int: false       # a snapshot start takes the domain parameters x_int (Table I) its state was recorded
                               # under (the file's x_int, written by record_starts.py since session 45; an error
                               # if the file lacks it) instead of the episode's draw: a state reached with the CoM
                               # shifted left goes on with that shift.  false: the episode's own draw (before
                               # session 45 the only behaviour)
    restore_command: false     # a snapshot start takes the command (c_v, c_omega) its state was ridden under (the
                               # file's command, written by record_starts.py since session 46; an error if the file
                               # lacks it) instead of the episode's draw, until the next resample (commands.
                               # resampling_time_s); the curriculum judges it as a drawn one.  false: the draw
  seed: 0                      # seed of every random draw of the environment (numpy Generator)
  device: cpu                  # torch device of the tensors handed to the learner
  num_workers: 0               # simulator worker processes (papl/envs/workers.py); 0: in-process
  worker_timeout_s: 30.0       # s a worker may take for one step before it is declared hung

sim:
  dt: 0.005                    # physics step, s
  substeps: 4                  # physics steps per policy step (0.02 s: a 50 Hz policy)
  solver_iterations: 10        # PyBullet constraint-solver iterations per step
  restitution_velocity_threshold: 0.2  # m/s: a contact closing slower than this does not bounce (Bullet's
                               # restitutionVelocityThreshold; 0.2 is Bullet's default, legged_gym's PhysX
                               # bounce_threshold_velocity is 0.5).  Table I's restitution acts only above it
  deck_restitution: 0.0        # the deck's own restitution; Bullet multiplies it by the robot's drawn Table I value.
                               # 0 (since session 22): robot-deck contacts never bounce.  Bullet's multibody solver
                               # bounces robot contacts that really close far slower than its threshold, even at
                               # rest (tests/test_contacts.py; docs/physics.md); 1.0: sessions 1-21
  ground_restitution: 0.0      # the ground's, the same way (0 since session 22: Table I's restitution is drawn and
                               # observed in x_int but bounces nothing; 1.0: sessions 1-21)
  gravity: 9.81                # m/s^2, along -z of W
  blowup_speed: 30.0           # m/s: a body or deck faster than this is a blown-up simulation
  blowup_height: 3.0           # m: a body or board base higher than this above the ground, idem
  contact_force: mean          # foot contact forces seen by rewards and observations: mean (over the policy
                               # step's substeps) | last (the last substep's, PyBullet's raw impulse / dt)

robot:
  urdf: go1.urdf               # in resources/urdf/
  torque_limit: 33.5           # N m, clip of every joint PD torque (go1_facts)
  action_scale: 0.25           # rad per unit action: q_target = q0 + action_scale * a (paper Sec. IV-B: a = dq)
  clip_actions: 10.0           # actions are clipped to +- this before scaling
  crouch:                      # nominal crouching posture q0 (papl/envs/robot.py: crouch_posture)
    hip_to_foot: 0.22          # m, vertical distance hip joint -> foot centre (standing Go1: ~0.28)
    foot_inset: 0.035          # m, each foot this much closer to the board's centre line than its hip
  init_noise:                  # rho_0: small deviations of p_B^S and q at every reset (paper Sec. IV-A)
    body_xy: 0.02              # m, uniform +- in x and y of the body above the board centre
    body_yaw: 0.05             # rad, uniform +-
    joint_pos: 0.05            # rad, uniform +- on every joint of q0

skateboard:
  urdf: skateboard.urdf        # in resources/urdf/
  wheel_radius: 0.028          # m, r (must match the URDF: checked at load)
  steering:                    # Eq. (1): delta_i = arctan(gamma1_i sin(gamma2_i psi_D)) (Sec. IV-D)
    gamma1: [1.0, 0.7]         # front, rear
    gamma2: [1.12, 0.9]        # front, rear
  propulsion:                  # Sec. III-B wheel torques tau_net = tau_ext - tau_fric
    enabled: true              # false: free wheels, PyBullet's contact alone (for comparison)
    axle_load_share: 0.5       # share of the deck force f_D carried by each axle (1/2: two axles)
    tau_static: 0.01           # N m per wheel, static friction limit below epsilon
    mu_r: 0.002                # rolling-resistance coefficient, as the paper writes it per wheel on m_S
    c_omega: 2.0e-5            # N m s/rad per wheel, viscous bearing damping
    epsilon: 0.5               # rad/s, wheel speed below which the static law applies

domain_rand:
  mode: train                  # train | test | nominal: which column of Table I x_int is drawn from
  params:                      # Table I: [low, high] for training and testing
    payload_mass: {train: [0.0, 1.5], test: [0.0, 3.0]}        # kg
    com_shift: {train: [-0.05, 0.05], test: [-0.1, 0.1]}       # m, each of x, y, z
    friction: {train: [0.8, 1.2], test: [0.7, 2.0]}            # -
    restitution: {train: [0.0, 0.1], test: [0.0, 0.15]}        # -
    joint_kp: {train: [36.0, 44.0], test: [34.0, 46.0]}        # N m/rad, each leg joint
    joint_kd: {train: [0.8, 1.2], test: [0.7, 1.3]}            # N m s/rad, each leg joint
    deck_mass: {train: [3.5, 4.5], test: [3.0, 5.0]}           # kg
    truck_kp: {train: [45.0, 50.0], test: [40.0, 55.0]}        # N m/rad
    truck_kd: {train: [2.5, 3.0], test: [2.2, 3.3]}            # N m s/rad
    bushing_kp: {train: [30.0, 35.0], test: [25.0, 40.0]}      # N m/rad
    bushing_kd: {train: [1.8, 2.0], test: [1.5, 2.3]}          # N m s/rad
  bushing_kp_scale: 1.0        # training aid (issue 11): the simulated bushing K_P is the drawn Table I value
                               # times this; x_int still carries the Table I draw. 1: the paper's bushing.
                               # Ignored while bushing_curriculum is enabled (it sets the scale)
  bushing_curriculum:          # training aid (issue 11; papl/envs/curriculum.py: StiffnessCurriculum)
    enabled: false
    start: 3.0                 # first scale of the bushing K_P (stiff: the deck hard to tip)
    end: 1.0                   # last scale (1: Table I, the paper's bushing)
    step: 0.25                 # the scale falls by this at every advance
    advance_survival_s: 12.0   # s: advance when the mean survival of the last `window` ended episodes reaches it
    window: 256                # ended episodes averaged for the advance (emptied at every advance)
  test_share: 0.0              # training aid (issue 11, session 15): with mode train, every x_int range is the
                               # training column's widened this share of the way to the testing column's (0: the
                               # training column, the paper's training; 1: the testing column).  Ignored while
                               # test_curriculum is enabled (it sets the share)
  test_curriculum:             # training aid (issue 11; papl/envs/curriculum.py: TestColumnCurriculum): the share
                               # rises from `start` by `step` to `end` each time the robot survives; needs mode train
    enabled: false
    start: 0.0                 # first share of the testing column
    end: 1.0                   # last share (1: Table I's testing column)
    step: 0.1                  # the share rises by this at every advance
    advance_survival_s: 12.0   # s: advance when the mean survival of the last `window` ended episodes reaches it
    window: 256                # ended episodes averaged for the advance (emptied at every advance)
  draw_ranges: {}              # training aid (issue 11, session 22): parameter name -> [low, high] it is drawn from
                               # in mode train instead of its (widened) training column, e.g. {restitution: [0.08,
                               # 0.15]} to train more where the testing column's violations are; x_int is still
                               # normalised by Table I's training column.  {}: none. Ignored in modes test, nominal.
                               # A parameter of several columns takes one pair for all or one per column: com_shift
                               # [[-0.1, 0.1], [0.03, 0.1], [-0.1, 0.1]] draws the CoM shifted left only (session 24)
  draw_ranges_share: 1.0       # training aid (issue 11, session 30): the chance that a draw takes draw_ranges (per
                               # reset and environment); the others take the (widened) column, so that a corner of
                               # Table I is trained beside the rest.  1: every draw, as before; below 1 needs
                               # draw_ranges.  Set to 1 by the protocol
  failure_replay:              # training aid (issue 11, session 18; papl/envs/domain_rand.py: FailureReplay): a share
                               # of resets redraws x_int from recent episodes that fell (Prioritized Level Replay)
    enabled: false
    probability: 0.3           # chance that a reset takes a kept draw instead of a fresh one (once any is kept)
    buffer: 256                # newest fallen draws kept, per environment process
  push_interval_s: 3.0         # s between random impulses to the body and the deck (Sec. IV-D)
  push_body_speed: 0.3         # m/s, max horizontal velocity change of the body per impulse
  push_deck_speed: 0.2         # m/s, max horizontal velocity change of the deck per impulse

commands:
  resampling_time_s: 5.0       # s between command resamples (Sec. IV-D)
  lin_vel_x: [0.0, 1.5]        # c_v range, m/s
  ang_vel_yaw: [-0.5, 0.5]     # c_omega range, rad/s
  curriculum:                  # grid-adaptive curriculum (papl/envs/curriculum.py); off: uniform in the ranges
    enabled: true
    num_bins_v: 15             # cells along c_v (0.1 m/s each)
    num_bins_w: 10             # cells along c_omega (0.1 rad/s each)
    init_v: [0.0, 0.3]         # the cells overlapping these ranges are active at the start
    init_w: [-0.1, 0.1]
    threshold_v: 0.7           # mean exp(-eps1/0.3) in PUSHING a command must reach
    threshold_w: 0.7           # mean exp(-eps1/0.3) in CARVING a command must reach
    min_samples: 25            # policy steps a mode must be seen to be judged (0.5 s)

phase:
  period_range: [4.0, 12.0]    # T_phi ~ U(low, high) s, drawn per episode (Sec. IV-A)

scan:                          # x_scan: height and semantics on a grid around the body (Fig. 2 left)
  x_points: [-0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]   # m, body-yaw frame
  y_points: [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3]                                     # m, body-yaw frame

termination:
  max_body_tilt: 1.0           # rad: the body is overturned when its z axis tilts more than this from W's z
  max_body_board_distance: 0.5 # m: horizontal distance body - deck centre that ends the episode (Sec. V-B)
  max_board_tilt: 1.0          # rad: the board S is flipped when its z axis tilts more than this
  trunk_contact: true          # the trunk touching anything (deck or ground) is a fall (legged_gym's
                               # terminate_after_contacts_on base); without it PPO learned to lie on the deck

normalization:                 # observation scales (legged_gym style): an observation is the quantity times its scale
  ang_vel: 0.25                # angular velocities (body, deck), rad/s
  dof_vel: 0.05                # joint velocities, rad/s
  lin_vel: 2.0                 # linear velocities, m/s
  contact_force: 0.01          # foot contact forces, N (critic)
  wheel_omega: 0.02            # wheel spin, rad/s (critic)
  command_scale: null          # scales of the command in o: null is legged_gym's [lin_vel, ang_vel] (c_v, c_omega;
                               # go1_walk: [lin_vel, lin_vel, ang_vel]); a list gives one per command
  clip_observations: 100.0     # every observation is clipped to +- this
  clip_x_int: null             # diagnostic (session 14): a number c clips the normalised x_int (Table I's training
                               # range -> [-1, 1]) to +- c in the actor's and the critic's input, so a test-column draw
                               # is seen at the training range's edge; the simulator keeps the drawn value. null: off

rewards:
  scales: {}                   # reward term name -> scale (papl/envs/rewards.py: _reward_<name>); 0 or absent: not computed
  scale_by_dt: true            # multiply every scale by the policy step dt (legged_gym's convention): per-step
                               # rewards are Table III's values x 0.02, episode sums are time integrals
  only_positive_rewards: true  # legged_gym's guard against learning to fall early: the per-step total of all
                               # terms but `termination` is clipped at 0, then `termination` is added
  exp_negative:                # walk-these-ways' combination (Margolis & Agrawal 2022, "ji22 style"; issue 11):
                               # r = r_pos * exp(r_neg / sigma), r_pos the sum of the terms' positive parts,
                               # r_neg (<= 0) of their negative parts (`termination` added after).
                               # Penalties shrink the reward instead of zeroing it. Needs only_positive_rewards: false
    enabled: false
    sigma: 0.02                # walk-these-ways' sigma_rew_neg, in the units of the (dt-scaled) per-step reward
  total_scale: 1.0             # training aid (issue 11, session 43): the per-step total (termination included) times
                               # this, after the terms are combined; with a longer discount (runner.algorithm.gamma
                               # 0.995: 0.5) it keeps the value's scale, r / (1 - gamma), where the resumed critic has it.
                               # Episode_Reward/* stay the unscaled terms. 1: the paper's reward
  temperatures:                # Table III: exp(-eps / temperature)
    command: 0.3               # r1
    body_position: 0.2         # r2
    foot_position: 0.3         # r3
    riding_posture: 0.4        # r4
    foot_slip: 0.4             # r5
    alignment_body_tilt: 0.5   # r8, body roll and pitch relative to S
    alignment_body_yaw: 0.2    # r8, body yaw relative to S
    alignment_velocity: 0.3    # r8, body velocity relative to S
    alignment_feet: 0.9        # r8, foot frames' roll and yaw relative to S
    carving_deck_roll: 0.05    # rad, the carving deck-roll aid (rewards.carving_roll; not in Table III)
    coast_speed: 0.3           # m/s, the coast-speed aid (rewards.scales.coast_speed; not in Table III)
    pushing_deck_level: 0.1    # rad, the pushing deck-level aid (rewards.scales.pushing_deck_level; not in Table III)
  carving_roll:                # training aid (issue 11; rewards.py: _reward_carving_deck_roll, on when
                               # rewards.scales.carving_deck_roll is set): CARVING pays for the deck roll psi* whose
                               # steady turn is c_omega (Eq. 1 inverted)
    max_roll: 0.15             # rad, psi* is clipped to +- this
    min_speed: 0.3             # m/s, psi* is computed at the board's speed, at least this (a slow board would ask
                               # for a large lean)
  coast_speed_on_deck: false   # the coast-speed aid (rewards.scales.coast_speed) times the share of the feet on
                               # the deck (#on / 4): paid for speed kept by a rider that mounts, not by one that
                               # stays beside a rolling board (session 17; false: paid whatever the feet do)
  coast_speed_dismount: false  # the coast-speed aid in the dismount window [0.8 pi, 1.2 pi) too, for a board that
                               # keeps rolling while the left feet step down (session 24); with coast_speed_on_deck
                               # weighed there by the share of the right feet on the deck (false: sessions 16-23)
  coast_speed_overspeed: 0.0   # weight w of the deck's speed above c_v in the coast-speed aid's error,
                               # max(c_v - v, 0) + w max(v - c_v, 0): 0 one-sided (sessions 16-27: faster than c_v
                               # costs nothing, so a push that overshoots is paid through the mount and CARVING),
                               # 1 two-sided (session 28); must be >= 0
  pushing_overspeed_margin: 0.1  # m/s, the push-overspeed aid (rewards.scales.pushing_overspeed; not in Table III)
                               # charges the deck's forward speed in PUSHING above c_v + this (session 48: the push
                               # overshoots c_v before the hop, and the hops from a fast board fall); must be >= 0
  pushing_deck_level_mount: false  # the pushing deck-level aid (rewards.scales.pushing_deck_level: exp(-|psi_D| / T),
                               # the deck's roll) in the mount window [1.8 pi, 2.2 pi) too, where the left feet step
                               # onto the deck (session 37); false: PUSHING only
  clearance_height: 0.1        # m, r7: PUSHING left feet in the air should be at least this high
  contact_force_limit: 80.0    # N, r11: foot contact force above this is penalised per newton
  edge_margin: 0.02            # m, r11: a foot on the deck closer than this to its rim is "on edge"
  collision_calves: false      # r11's "collision" also when a calf touches anything (legged_gym's Go1/A1 penalise
                               # thigh and calf contacts; session 25: a PUSHING left calf leaning on the deck's edge,
                               # a failed hop's calves caught on it).  false: the trunk or a thigh (sessions 1-24)
  soft_joint_limit: 0.95       # r11: a joint beyond this fraction of its half-range is at its limit
  riding_posture_pushing: [0.7, 0.3]  # r4 in PUSHING: weights of the right and the left legs' joint errors (Table
                               # III: 0.7, 0.3).  A push stroke moves the left joints away from q^pushing, which
                               # r4 charges for (issue 11: [0.7, 0.0] leaves the left legs to r3)
  pushing:                     # PUSHING references (papl/envs/references.py)
    body_y: 0.06               # m, body to the left of the board centre (S)
    body_height: 0.322         # m, body height in S
    left_foot_out: 0.03        # m, left feet this far outside their thigh offset, on the ground
    right_foot_in: 0.0         # m, right feet this far inside their thigh offset, on the deck (0: below it).  The
                               # paper gives no p^pushing_B.  body_y 0.0, left_foot_out 0.09, right_foot_in 0.06 keep
                               # the feet in place and put the trunk over the deck, inside the triangle of the
                               # three other feet when a left foot lifts (scripts/probe_push.py, session 8)
  pushing_stroke:              # training aid (issue 11; papl/envs/references.py: stroke_targets): r3's PUSHING
                               # reference of the left feet moves through a push stroke, on a clock read from phi
                               # (`strokes` over PUSHING's window).  Stance: the foot on the ground and no further
                               # forward than a point sweeping back from center + amplitude to center - amplitude
                               # (one-sided: a foot that a fast board carries further back is not penalised);
                               # swing: lifted, coming forward.  Off: Table III's fixed places (x weighed 0.2)
    enabled: false
    strokes: 2.0               # strokes per PUSHING window (0.3 T_phi: 1.2-3.6 s)
    duty: 0.5                  # share of a stroke in stance
    amplitude: 0.05            # m, half the sweep of a left foot
    center: -0.05              # m, middle of the sweep ahead of the foot's place under the hip: behind it (< 0),
                               # where a stance leg drives the body forward; in the PUSHING pose a left leg is
                               # near full reach, its knee at its limit ~0.15 m behind (scripts/probe_push.py)
    lift: 0.08                 # m, swing height of a foot above the ground (r7 wants >= clearance_height 0.1
                               # for the foot's centre, 0.02 m above its lowest point)
    offset: 0.5                # stroke phase between FL and RL (0.5 with duty 0.5: one left foot always down)
    weights: [1.0, 0.8, 1.0]   # weights of a left foot's x, y and z errors in r3 (Table III: 0.2, 0.8, none)
    two_sided: false           # stance x error on both sides of the sweeping point: a planted foot must move back
                               # relative to the board, so the board rolls forward under it (a push), where the
                               # one-sided error lets the foot stand still behind the point (session 7)
  com_references:              # training aid (issue 11, session 19; references.py: com_shifted_postures): Table I's
                               # shifted trunk CoM c moves r2's body references (every mode, TRANSITION too) by
                               # -gain x (c_x, c_y) in S and r4's joint references with them (leg IK, feet kept), so
                               # that the references put the whole-body CoM back over the feet instead of paying for
                               # the nominal posture that carries it off-centre.  false: Table III's references
    enabled: false
    gain: 0.5                  # the trunk moves this share of -c: the trunk's mass over the mass that moves with it
                               # when the feet stay (Go1: 4.8 kg / ~9.7 kg; tests/test_com_references.py)
  transition_refs:             # training aid (issue 11; papl/envs/references.py: transition_references): r2 and r3
                               # also pay in TRANSITION (Table III: nothing), for a body and feet that move from
                               # one mode's reference to the other's: the dismount on [0.8 pi, 1.2 pi], the mount
                               # on [1.8 pi, 0.2 pi]; the left feet step one after the other (FL, then RL)
    enabled: false
    lift: 0.08                 # m, a stepping left foot is lifted by up to this (it clears the deck's edge)
    ground_x_weight: 1.0       # weight of the x error of a left foot whose reference is its PUSHING place on the
                               # ground (the dismount's after its step, the mount's before it; references.py:
                               # grounded_left_feet).  A foot on the ground moves back in S at the board's speed:
                               # 1 (sessions 6-22) pays for a board at rest in TRANSITION; Table III weighs
                               # PUSHING's left x 0.2 (session 23)

runner:                        # rsl-rl-lib 5.5.1 train config (papl/runners/papl_runner.py: PaplRunner)
  num_steps_per_env: 24        # policy steps per environment per iteration (rollout length)
  max_iterations: 1500         # default --max_iterations
  save_interval: 50            # iterations between checkpoints
  logger: tensorboard          # rsl-rl writer
  check_for_nan: true          # rsl-rl checks observations and rewards each step
  overlap_collection: true     # with simulator workers (num_workers >= 1): collect rollout i+1 while PPO updates
                               # on rollout i, with the policy from before that update (policy lag of one
                               # iteration); false: rsl-rl's collect-then-update. In-process (K = 0): always false
  critic_warmup_iterations: 0  # training aid (issue 11, session 43): the first N iterations of a run (resumed or not)
                               # train the critic alone: the actor's parameters, its std's too, are put back after
                               # each update (PPO's and the kickstart's BC step), so that a critic resumed under a
                               # changed discount or reward fits its new values before the actor follows them.  0: off
  kickstart:                   # PPO with a behaviour-cloning term toward a composed teacher (papl/runners/kickstart.py;
                               # issue 11, not in the paper): fine-tune a merged network by PPO on the main line and
                               # keep the experts' skills in the objective (Schmitt et al. 2018, kickstarting)
    experts: []                # "WINDOW[,WINDOW...]=CHECKPOINT" (merge_experts.py --expert); [] switches it off
    windows: [0.8, 1.2, 1.8, 2.2]   # the phase windows' ends, units of pi (merge_runner.parse_edges)
    handoff: fresh             # a_{t-1} an expert sees on the step it takes over: shared | fresh (PhaseExperts)
    com_correction: false      # training aid (session 19; papl/runners/com_correction.py): each label moved by the
                               # joint change that shifts the trunk by -rewards.com_references.gain x the sample's
                               # CoM shift (read from its x_int), as r4's moved references; the experts' skill kept
    com_correction_windows: [carving, dismount, pushing, mount]   # the phase windows (by `windows`' edges) whose
                               # labels com_correction moves (session 42: PUSHING's alone, where the falls are)
    com_correction_axes: [x, y]  # the trunk's axes com_correction moves it along (session 42: [y], the lateral)
    com_correction_sides: [right, left]   # the lateral shifts com_correction moves the trunk against: right (c_y < 0),
                               # left (c_y > 0); session 42: [right] (moved right, a rider on a left shift pushes less)
    coef: 1.0                  # weight of the BC term (mean squared error of the mean action) at the start: it scales
                               # the BC steps' learning rate (their Adam's step does not depend on the loss's scale)
    coef_end: 0.0              # ... falling linearly to this over decay_iterations
    decay_iterations: 0        # 0: the weight stays at coef
    num_epochs: 2              # passes over each rollout's samples after PPO's update
    num_mini_batches: 4        # mini-batches per pass
    learning_rate: 1.0e-4      # Adam on the actor at this rate x the weight (its own optimizer: PPO's moments stay PPO's)
    window_weights:            # each sample's squared error times its phase window's weight (session 16): 0 leaves
                               # that window to PPO alone (where the teacher falls), the others still cloned
      carving: 1.0
      dismount: 1.0
      pushing: 1.0
      mount: 1.0
    phase_weights: []          # [[from, to, weight], ...] (units of pi, 0 <= from < to <= 2): a sample whose phase
                               # lies in [from pi, to pi) takes that weight instead of its window's (the last entry
                               # that holds it), e.g. [[1.6, 1.8, 0.0]]: the hop's start PPO's alone while the rest
                               # of PUSHING's window is cloned (session 42).  []: the window weights alone
    command_offsets: []        # training aid (session 50): [[from, to, dv], ...] (units of pi, dv in m/s, any sign):
                               # a sample whose phase lies in [from pi, to pi) is labelled by the teacher as if
                               # commanded c_v + dv (c_v kept >= 0; the student's input unchanged), e.g.
                               # [[1.2, 1.6, -0.2]]: the pushing expert's slower push.  []: the command as ridden
    command_offsets_ramp: null # training aid (session 51): [c_lo, c_hi] (m/s, 0 <= c_lo < c_hi): each dv of
                               # command_offsets scaled by clip((c_v - c_lo) / (c_hi - c_lo), 0, 1) of the commanded
                               # c_v, e.g. [0.5, 1.0]: none at c_v <= 0.5, all of dv at c_v >= 1.0.  null: dv as given
  obs_groups:                  # observation groups of each model (docs/observations.md)
    actor: [o, x_scan, x_int, x_ext]     # [o, z_per, z_int, x_ext] after the encoders: 91 inputs
    critic: [o, x_scan, x_full]
  actor:                       # Table II f_actor = F(512, 256, 128, 12) with e_scan and e_enc
    class_name: papl.modules.papl_model:PaplModel
    hidden_dims: [512, 256, 128]
    activation: elu
    backbone: film             # film | mlp (No-FiLM) | moe (MoE)
    obs_normalization: false   # running mean/std of the raw (not encoded) groups
    phase_group: o             # where Phi = (cos phi, sin phi) is read
    phase_index: [7, 8]        # its columns in o
    backbone_cfg: {}           # extra arguments of the backbone (generator_dims, num_experts, ...)
    encoders:                  # groups passed through an encoder (trained with the actor by PPO)
      x_scan: {class_name: ScanEncoder, rows: null, cols: null, hidden: 32, output_dim: 16}   # rows/cols: from scan.*
      x_int: {class_name: IntrinsicEncoder, hidden_dims: [128, 64], output_dim: 16}
    distribution_cfg:          # rsl-rl's GaussianDistribution: learnable std (12)
      class_name: GaussianDistribution
      init_std: 1.0            # initial std of every action dimension
      std_range: [1.0e-6, 1.0e+6]  # the std used is clamped to this range (rsl-rl's default: no clamp)
    phase_std_scales: []       # training aid (issue 11, session 47; papl/modules/distributions.py): [[from, to,
                               # scale], ...] (units of pi, 0 <= from < to <= 2): a sample whose phase lies in
                               # [from pi, to pi) is drawn with the std (after std_range) times scale (the last
                               # entry that holds it), e.g. [[1.6, 2.0, 0.67]]: the hop with two thirds of the
                               # noise.  []: one std for the whole clock (rsl-rl's)
  critic:                      # Table II f_critic = F(1024, 512, 256, 1) on [o, x_scan, x_full]
    class_name: papl.modules.papl_model:PaplModel
    hidden_dims: [1024, 512, 256]
    activation: elu
    backbone: film
    obs_normalization: false
    phase_group: o
    phase_index: [7, 8]
    backbone_cfg: {}
    encoders: {}
  algorithm:                   # rsl_rl.algorithms.PPO arguments
    class_name: PPO
    learning_rate: 1.0e-3
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.01
    max_grad_norm: 1.0
    schedule: adaptive         # adaptive: rsl-rl adapts the rate to desired_kl; fixed: learning_rate throughout
    desired_kl: 0.01

walk:                          # the go1_walk control task only (papl/envs/walk_env.py; legged_gym's flat recipe)
  default_hip: 0.1             # rad, legged_gym's default joint angles (q0 of the walk): hips out (left +, right -)
  default_thigh: [0.8, 1.0]    # rad, front and rear thighs
  default_calf: -1.5           # rad
  start_height: 0.34           # m, trunk height at a reset (standing is ~0.33: a short drop)
  lin_vel_y: [-1.0, 1.0]       # m/s, sideways command range (v_x and omega_z: commands.lin_vel_x, ang_vel_yaw)
  min_command: 0.2             # m/s: a planar command shorter than this is set to 0 (stand still)
  tracking_sigma: 0.25         # legged_gym: exp(-error^2 / sigma) of the tracking terms
  base_height_target: 0.30     # m, for the base_height term
  feet_air_time_target: 0.5    # s, legged_gym's feet_air_time reward pays air time beyond this
  noise_level: 1.0             # legged_gym's observation noise: uniform +- noise_level x these x the obs scale
  obs_noise: {lin_vel: 0.1, ang_vel: 0.2, gravity: 0.05, dof_pos: 0.01, dof_vel: 1.5}

camera:                        # belly camera (paper Sec. IV-B, Fig. 1; papl/sensors/belly_camera.py)
  height: 128                  # image rows (the trunk's y, left at the top)
  width: 256                   # image columns (the trunk's x, forward to the right)
  fov_x_deg: 120.0             # horizontal field of view, deg (square pixels: vertical ~82 deg)
  offset_B: [0.0, 0.0, -0.06]  # m, camera centre in the trunk frame B (just under the 0.114 m trunk), axis -z_B
  near: 0.02                   # m, near clipping plane
  augment:                     # training augmentation of the masks (Fig. 2 right), per frame
    p_noise: 0.2               # probability of salt-and-pepper noise
    noise_density: 0.05        # share of pixels flipped in a noisy frame
    p_blank: 0.05              # probability that the frame is blanked (all zero)

distill:                       # second stage: DAgger estimators (Sec. IV-B, Eq. 3; papl/runners/dagger_runner.py)
  obs_history: 10              # o^10: observations the e_ext and e_int windows hold
  mask_history: 5              # o_cam^5: masks e_per sees
  num_steps_per_env: 24        # policy steps per environment per iteration
  max_iterations: 300          # default --max_iterations
  save_interval: 25            # iterations between checkpoints
  learning_rate: 1.0e-3        # Adam
  num_updates: 8               # gradient steps per iteration, each on a mini-batch from the dataset
  batch_size: 128              # samples per gradient step
  buffer_size: 20000           # the aggregated dataset D keeps the newest this many samples (bounded)
  beta_iterations: 50          # DAgger mixing: with probability beta = max(0, 1 - it / beta_iterations) an
                               # environment's step is acted by the teacher (its own inputs), else by the student
  teacher_envs: 0.25           # share of environments always acted by the teacher (its return and episode
                               # length are logged beside the student's; their steps are not in D)
  estimators:                  # Table II; each a CNN, then a GRU (hidden 32) over the window, then a head
    hidden: 32                 # GRU hidden size
    conv_channels: 32          # 1D CNN channels (e_ext, e_int)
    image_channels: [8, 16, 32]   # 2D CNN channels (e_per)
    image_pool: 4              # e_per first averages pool x pool pixels (binary masks; 1: full resolution)
