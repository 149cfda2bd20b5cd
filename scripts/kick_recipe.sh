# The kickstarted main line's flags since session 17 (docs/RESULTS.md: kick_deck5), sourced by the commands there:
#   source scripts/kick_recipe.sh
#   DENSE=1 RESUME=resources/policies/papl_merged_wip nohup bash scripts/ride.sh 4000 64 --run_name X "${K[@]}" "${A[@]}" ...
# K: the three experts cloned by phase window (kickstarting, runner.kickstart), the testing column's share
#    rising to 0.8 (domain_rand.test_curriculum)
# A: the BC weight held at 0.2, the coast-speed aid at 5 paid for a rider on the deck only
# C: the protocol's six commands (issue 11), for evaluate.py --commands
K=(--set 'runner.kickstart.experts=["dismount=resources/policies/papl_wip", "pushing=resources/policies/papl_push_wip", "carving,mount=resources/policies/papl_mount_wip"]'
   --set 'runner.kickstart.windows=[0.8, 1.2, 1.6, 2.2]' --set runner.kickstart.num_epochs=4
   --set domain_rand.test_curriculum.enabled=true --set domain_rand.test_curriculum.window=128
   --set domain_rand.test_curriculum.end=0.8)
A=(--set runner.kickstart.coef=0.2 --set rewards.scales.coast_speed=5.0 --set rewards.coast_speed_on_deck=true)
C="0.5,-0.3;0.5,0.0;0.5,0.3;1.0,-0.3;1.0,0.0;1.0,0.3"
# STD01 (sessions 21-22): the teacher the composition (papl_dismount_wip in the dismount window), the rollouts' std 0.1;
# with K and A the flags of kick_comp_std01 and kick_norest, whose 3850 is resources/policies/papl_kick_wip (resume it):
#   DENSE=1 RESUME=resources/policies/papl_kick_wip nohup bash scripts/ride.sh 4500 64 --run_name X "${K[@]}" "${A[@]}" "${STD01[@]}" ...
STD01=(--set 'runner.kickstart.experts=["dismount=resources/policies/papl_dismount_wip", "carving,pushing,mount=resources/policies/papl_merged_wip"]'
       --set 'runner.kickstart.windows=[0.8, 1.2, 1.8, 2.2]' --set runner.kickstart.handoff=shared
       --set runner.actor.distribution_cfg.init_std=0.1 --set 'runner.actor.distribution_cfg.std_range=[0.05, 0.1]')
# XD (session 24): the coast-speed aid through the dismount, the dismount left to PPO, ground_x_weight 0.2
# (kick_s24_dcoast_nodis, resources/policies/papl_dcoast_wip)
XD=(--set rewards.transition_refs.ground_x_weight=0.2 --set rewards.coast_speed_dismount=true
    --set runner.kickstart.window_weights.dismount=0.0)
# CALF (session 25): a calf in r11's collision, PUSHING left to PPO (kick_s25_calf_nopbc 4600)
CALF=(--set rewards.collision_calves=true --set runner.kickstart.window_weights.pushing=0.0)
# LOWLR (session 26): PPO's fixed rate 3e-5 instead of LEARNER's 1e-4 (kick_s26_lowlr; at 1e-4 the kept count swung
# 53 -> 78 -> 51 over checkpoints 4600, 4700, 4800)
LOWLR=(--set runner.algorithm.learning_rate=3.0e-5)
# HOP (session 26): 30 % of the episodes start in states recorded before the hop (1.45 pi) from kick_s26_lowlr 4800 under the
# protocol (kick_s26_hop, whose 5000 was papl_calf_wip in session 26)
HOP=(--set env.snapshot_start.enabled=true --set env.snapshot_start.file=resources/starts/prehop_protocol_calf_wip.npz
     --set env.snapshot_start.probability=0.3)
# HOP50 (session 27): the same starts in 50 % of the episodes (kick_s27_hop50; after HOP, which it overrides).
# resources/policies/papl_calf_wip (kick_s27_hop50 5400) resumes with all of them:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 64 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" > logs/X.out 2>&1 &
HOP50=(--set env.snapshot_start.probability=0.5)
# OVER (session 28): the coast-speed aid two-sided (rewards.coast_speed_overspeed 1: a board faster than c_v costs in the
# mount, CARVING and the dismount as one slower does); it keeps the push's speed where papl_calf_wip's is (kick_s28_over)
OVER=(--set rewards.coast_speed_overspeed=1.0)
# ANCHOR (session 28): behaviour cloning toward the shipped papl_calf_wip (in session 28 kick_s27_hop50 5400) in every
# phase window, so that PPO moves the rider only as far as the BC term lets it (kick_s28_anchor; after CALF and XD, whose
# window weights it sets back to 1):
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 64 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${ANCHOR[@]}" > logs/X.out 2>&1 &
ANCHOR=(--set 'runner.kickstart.experts=["carving,pushing,mount,dismount=resources/policies/papl_calf_wip"]'
        --set runner.kickstart.window_weights.pushing=1.0 --set runner.kickstart.window_weights.dismount=1.0)
# ANCHORPUSH (session 28): the same toward papl_calf_wip in PUSHING only; the mount and CARVING cloned from papl_merged_wip
# and the dismount left to PPO as in STD01, XD (kick_s28_anchorpush)
ANCHORPUSH=(--set 'runner.kickstart.experts=["dismount=resources/policies/papl_dismount_wip", "pushing=resources/policies/papl_calf_wip", "carving,mount=resources/policies/papl_merged_wip"]'
            --set runner.kickstart.window_weights.pushing=1.0)
# CALF10 (session 28): r11's collision at -10 instead of Table III's -2.5 (kick_s28_calf10, calf10b: the calf off the
# board in PUSHING, the push slower)
CALF10=(--set rewards.scales.safety_collision=-10.0)
# HARD (session 29): the soft bushings and heavy payloads that every checkpoint falls on (scripts/draw_consistency.py
# over session 28's evaluations) drawn in every training episode: bushing K_P from [25, 33] N m/rad (Table I's
# training column 30-35, testing 25-40), the payload from [1, 3] kg (training 0-1.5, testing 0-3); the other
# parameters as the testing column's share 0.8 draws them (kick_s29_hard54):
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 64 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" > logs/X.out 2>&1 &
HARD=(--set 'domain_rand.draw_ranges.bushing_kp=[25.0, 33.0]' --set 'domain_rand.draw_ranges.payload_mass=[1.0, 3.0]')
# HARDP (session 30): the hard protocol, evaluate.py flags that draw the region every checkpoint falls in
# (scripts/draw_consistency.py, session 29): the training column at the testing share 0.8, with soft bushings
# (K_P 25-28 N m/rad), heavy payloads (2-3 kg) and the trunk's CoM shifted 0.08-0.10 m to the right (-y);
# the paper's protocol otherwise (40 s, T_phi 10 s, a perturbation every 4 s).  With evaluate.py's --domain train
# (the draw ranges and the share apply to the training column):
#   .venv/bin/python scripts/evaluate.py --checkpoint X --commands "$C" --save_trials --seed S --domain train "${HARDP[@]}" --out D
HARDP=(--set domain_rand.test_share=0.8
       --set 'domain_rand.draw_ranges.bushing_kp=[25.0, 28.0]' --set 'domain_rand.draw_ranges.payload_mass=[2.0, 3.0]'
       --set 'domain_rand.draw_ranges.com_shift=[[-0.09, 0.09], [-0.1, -0.08], [-0.1, 0.1]]')
# FIX (session 30): the hard protocol's region drawn in every training episode (kick_s30_fix; a feasibility test: can
# the region be learnt at all?), after the recipe above (its draw_ranges override HARD's):
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 64 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${FIX[@]}" > logs/X.out 2>&1 &
FIX=(--set 'domain_rand.draw_ranges.bushing_kp=[25.0, 28.0]' --set 'domain_rand.draw_ranges.payload_mass=[2.0, 3.0]'
     --set 'domain_rand.draw_ranges.com_shift=[[-0.09, 0.09], [-0.1, -0.08], [-0.1, 0.1]]')
# COMW (session 30): the trunk's CoM shift drawn over all of Table I's testing range (+-0.1 m) in training (kick_s30_hardc,
# with HARD)
COMW=(--set 'domain_rand.draw_ranges.com_shift=[[-0.09, 0.09], [-0.1, 0.1], [-0.1, 0.1]]')
# CORNER30 (session 30): FIX's corner in 30 % of the draws (domain_rand.draw_ranges_share), the rest from the column as
# K's test curriculum widens it (kick_s30_corner30lr, at PPO's rate 1e-4: the corner learnt beside the rest?), after FIX
CORNER30=(--set domain_rand.draw_ranges_share=0.3)
# LR4 (session 30): PPO's rate back at 1e-4 (after LOWLR, which it overrides).  With 64 environments an update it learns
# a corner of Table I in 100 iterations and forgets the rest (kick_s30_fixlr, hardclr, corner30lr); with 256 (6,144
# samples an update) over HARD and COMW it doubled the hard protocol's count and kept the protocol's (kick_s30_wide256
# 5500; resumed to 5550, kick_s30_wide256b).  Session 31: at 1e-4 that line slid under the protocol (88, 83, 80 at 5500,
# 5550, 5600: kick_s31_wide) while keeping the hard corner; carried on from 5600 at the recipe's 3e-5 (without LR4:
# kick_s31_slow) it kept 89, then 79, and 52, 54 in the corner.  Session 32 carried its 5700 on (kick_s32_cont: 90, 95,
# 83, 90 at 5750-5900, 55, 60 in the corner); cont 5900 is resources/policies/papl_wide_wip; resume with:
#   DENSE=1 RESUME=resources/policies/papl_wide_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" > logs/X.out 2>&1 &
LR4=(--set runner.algorithm.learning_rate=1.0e-4)
# STD15 (session 32): the rollouts' std capped at 0.15 instead of STD01's 0.1 (after STD01; the actor's std parameter
# stands at 0.25-0.31, so the cap is the std).  From papl_wide_wip (kick_s31_slow 5700) with HARD COMW at 3e-5 it kept
# 92, 96, 101 of 120 under the protocol at 5750, 5800, 5850 and 84 at 5900 (kick_s32_std15, std15b; without it,
# kick_s32_cont: 90, 95, 83, 90)
# and 33, 42 under the hard protocol at 5800, 5850 (cont: 55, 60).  Its 5850 is resources/policies/papl_calf_wip; resume:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" > logs/X.out 2>&1 &
# (papl_wide_wip, kick_s32_cont 5900, resumes with LR4's command above, without STD15)
STD15=(--set 'runner.actor.distribution_cfg.std_range=[0.05, 0.15]')
# NOBC (session 33): no behaviour cloning at all (runner.kickstart.coef 0: the BC error is still measured and logged,
# no step is taken), PPO alone on the recipe's rewards.  With the recipe's BC at 0.2 the actor's mean action matches
# papl_merged_wip's to a mean squared error of ~3e-5 in the carving and mount windows (tensorboard Loss/bc_carving,
# Loss/bc_mount of kick_s33_std15c): half of the clock is that old expert, PPO moves only the dismount and PUSHING.
# From papl_calf_wip with STD15 (kick_s33_nobc; after the recipe and STD15):
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${NOBC[@]}" > logs/X.out 2>&1 &
# It kept 97, 90, 85 of 120 at 5950, 6050, 6100 (the recipe unchanged, kick_s33_std15c: 89 at 5950), its falls in
# CARVING 6, 1, 13 on seeds 0+1 (the lines that clone it 0-4): the BC term is what holds CARVING
NOBC=(--set runner.kickstart.coef=0.0)
# NOMOUNT (session 33): the mount window [1.8 pi, 2.2 pi) left to PPO (its BC weight 0), CARVING still cloned toward
# papl_merged_wip (kick_s33_nomount; in place of NOBC above): 94, 89 at 5950, 6000, its mount-window falls 2 and 5 on
# seeds 0+1 (papl_calf_wip: 8), its PUSHING falls 14 and 18 (5)
NOMOUNT=(--set runner.kickstart.window_weights.mount=0.0)
# MOUNTONLY (sessions 34-35): every window cloned toward papl_calf_wip itself (ANCHOR) except the mount's (NOMOUNT):
# PPO moves the mount window [1.8 pi, 2.2 pi) alone (kick_s35_mountonly; session 34's run of it was lost with its
# machine).  After the recipe and STD15: ... "${STD15[@]}" "${ANCHOR[@]}" "${NOMOUNT[@]}".  It kept 92, 97 of 120 at
# 5900, 5950 (papl_calf_wip: 101); its falls in 1.8-2.0 pi 4 of 120 a checkpoint (5850: 7) and in 1.7-1.8 pi 10 (5850:
# 4): the hop's falls move ahead of the BC window's edge, they do not go (fall_phases.py; session 33's NOMOUNT the same)
# HOPFREE (session 35): the kickstart's pushing window ending at 1.6 pi instead of 1.8 pi, so that with NOMOUNT the
# whole hop onto the deck (1.6-2.0 pi, where most falls are) is PPO's, the rest still cloned (kick_s35_hopfree; after
# MOUNTONLY's flags: ... "${ANCHOR[@]}" "${NOMOUNT[@]}" "${HOPFREE[@]}"): 86, 89 of 120 at 5900, 5950 (kick_s35_hopfreeb),
# its falls in 1.6-2.0 pi 24, 19 (5850: 12)
HOPFREE=(--set 'runner.kickstart.windows=[0.8, 1.2, 1.6, 2.2]')
# HOPSTAGE (session 36): the hop trained alone, on the main line's network and rewards: every episode starts in a state
# papl_calf_wip (kick_s32_std15 5850) reached at 1.45 pi under the protocol, in any of a 40 s trial's cycles
# (resources/starts/prehop_cycles_std15_5850.npz, scripts/record_starts.py --protocol --at 4.555, seed 7), and lasts 5 s
# (the hop 1.45-2.2 pi takes 1.5-4.5 s at T_phi 4-12 s, then CARVING): ~26 hops an update of 6,144 steps, ~1.7 times
# the main line's.  With MOUNTONLY's and HOPFREE's flags (the hop 1.6-2.2 pi PPO's, the rest cloned toward
# papl_calf_wip): ... "${STD15[@]}" "${ANCHOR[@]}" "${NOMOUNT[@]}" "${HOPFREE[@]}" "${HOPSTAGE[@]}" (kick_s36_hopstage; with
# LR4 after it kick_s36_hoplr).  96, 93 of 120 at 5900, 5950 (5850: 101), the hop's falls 18, 20 (5850: 12); the share of
# its 5 s episodes that fall 0.12-0.19 with no trend over 118 iterations (scripts/episode_ends.py): it does not learn the hop
# (kick_s36_hopstd, with LR4 and the std cap 0.3 from papl_calf_wip: 95 of 120 at 5900, its training falls rising 0.18 -> 0.36)
HOPSTAGE=(--set env.snapshot_start.file=resources/starts/prehop_cycles_std15_5850.npz
          --set env.snapshot_start.probability=1.0 --set env.episode_length_s=5.0)
# LEVEL (session 37): the pushing deck-level aid (rewards.scales.pushing_deck_level 2: exp(-|psi_D| / 0.1) in PUSHING;
# papl_calf_wip pushes with the deck +0.15 rad right edge down) on the main line (kick_s37_level; after the recipe and
# STD15): 84 of 120 at 5900 (5850: 101), the push faster (0.81-0.85 m/s against 0.70-0.75), its falls at 1.7-1.8 pi 15
LEVEL=(--set rewards.scales.pushing_deck_level=2.0)
# CARVE (session 37): the carving stepping stone trained alone, as evaluate.py --hold_phase 1.571 --board_speed 1.0 grades
# it: the clock held at 0.5 pi (env.phase_rate 0), the board started at 0.8-1.2 m/s, c_omega uniform in [-0.4, 0.4],
# c_v in [0.8, 1.2], no kickstart (PPO alone at 1e-4, the std cap 0.15), the testing share 0.8 (kick_s37_carve; its 6000
# was resources/policies/papl_carve_wip at commit 2976ac0: carving alone 0.190 / 0.154 on seed 0, 0.111 / 0.120 on seed 1; 5850: 0.237 / 0.211):
#   DENSE=1 RESUME=<that model.pt> nohup bash scripts/ride.sh 1000 256 --run_name X "${CARVE[@]}" > logs/X.out 2>&1 &
# STAGE_PPO: what the clock-held stages (CARVE, PUSH) share: no kickstart (PPO alone at 1e-4, the std cap 0.15), the
# testing share 0.8, no command curriculum, the two-sided coast-speed aid on the deck
STAGE_PPO=(--set 'runner.kickstart.experts=[]' --set domain_rand.test_curriculum.enabled=true
           --set domain_rand.test_curriculum.window=128 --set domain_rand.test_curriculum.end=0.8
           --set env.phase_rate=0.0 --set commands.curriculum.enabled=false
           --set rewards.scales.coast_speed=5.0 --set rewards.coast_speed_on_deck=true --set rewards.coast_speed_overspeed=1.0
           --set runner.actor.distribution_cfg.init_std=0.1 --set 'runner.actor.distribution_cfg.std_range=[0.05, 0.15]'
           --set runner.algorithm.learning_rate=1.0e-4)
CARVE=("${STAGE_PPO[@]}" --set 'env.init_phase=[1.571, 1.571]' --set 'env.board_start_speed=[0.8, 1.2]'
       --set env.pushing_start.enabled=false --set 'commands.lin_vel_x=[0.8, 1.2]' --set 'commands.ang_vel_yaw=[-0.4, 0.4]')
# CARVECOM (session 38): CARVE with r2's and r4's references moved against the draw's CoM shift (rewards.com_references;
# kick_s38_carvecom from kick_s38_carve 6050, 6050 → 6200: the turn no longer follows
# the lateral CoM shift, but it is too weak, about 0.6 of c_omega; carving alone 0.170 / 0.128 and 0.181 / 0.148; that
# 6200 is resources/policies/papl_carve_wip at commit 1ad8e48):
#   DENSE=1 RESUME=<that model.pt> nohup bash scripts/ride.sh 1000 256 --run_name X "${CARVE[@]}" "${CARVECOM[@]}" > logs/X.out 2>&1 &
CARVECOM=(--set rewards.com_references.enabled=true)
# CARVEROLL (session 38): CARVECOM with the carving deck-roll aid at 6 instead of ride.sh's 3 (kick_s38_carveroll from
# carvecom 6200, whose 6250 is resources/policies/papl_carve_wip at commit 2520179: the turn's full gain, +0.31 / -0.37 rad/s for +-0.3 on
# seed 0, errors 0.142 / 0.149, but 7 and 8 of 10 kept for +0.3 on seeds 0 and 1, late overturns; carvecom 6200, all kept and
# turning 0.56 of c_omega, is that folder at commit 1ad8e48):
#   DENSE=1 RESUME=<that model.pt> nohup bash scripts/ride.sh 1000 256 --run_name X "${CARVE[@]}" "${CARVECOM[@]}" "${CARVEROLL[@]}" > logs/X.out 2>&1 &
CARVEROLL=(--set rewards.scales.carving_deck_roll=6.0)
# (session 39: carveroll resumed from 6250 overshot and fell, 6300: 7 and 8 of 10 kept on seed 0, errors 0.182 / 0.204)
# CARVEROLL45 (session 39): the carving aid at 4.5, between ride.sh's 3 and CARVEROLL's 6 (kick_s39_roll45 from carvecom
# 6200; after CARVECOM, in place of CARVEROLL).  Its 6300 meets the carving stone (10/10 and 10/10 kept on seeds 0 and 1,
# 9/10 and 9/10 on seed 2; yaw-rate errors 0.128 / 0.108, 0.088 / 0.088, 0.146 / 0.073) and is resources/policies/papl_carve
# (with its optimizer state); resume it with:
#   DENSE=1 RESUME=resources/policies/papl_carve nohup bash scripts/ride.sh 1000 256 --run_name X "${CARVE[@]}" "${CARVECOM[@]}" "${CARVEROLL45[@]}" > logs/X.out 2>&1 &
CARVEROLL45=(--set rewards.scales.carving_deck_roll=4.5)
# PUSH (session 38; first run in session 39, kick_s39_push: 50 iterations, 5900 at 0.289 / 0.489 for c_v 0.5 / 1.0 on
# seed 0, half of c_v 1.0 overturning; carried on in session 40, kick_s40_push, whose 6000 meets the stone, errors
# 0.090-0.214 on seeds 0-2, and is resources/policies/papl_push (its resume command below the first one; with
# env.pushing_start.probability 0.2, kick_s40_pushrho, no better): the pushing stepping
# stone trained alone, as evaluate.py --hold_phase 4.712 --board_speed 0 grades it: the clock held at 1.5 pi, the
# board at rest, half the episodes in rho_0 (as the evaluation starts) and half in
# the PUSHING pose, c_v uniform in [0.4, 1.2] (no command curriculum), PPO alone at 1e-4 with the std cap 0.15, the
# testing share 0.8, from papl_calf_wip (pushing alone 0.297 at c_v 0.5, 0.42 at 1.0; 0.3 wanted):
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${PUSH[@]}" > logs/X.out 2>&1 &
#   DENSE=1 RESUME=resources/policies/papl_push nohup bash scripts/ride.sh 1000 256 --run_name X "${PUSH[@]}" > logs/X.out 2>&1 &
PUSH=("${STAGE_PPO[@]}" --set 'env.init_phase=[4.712, 4.712]' --set 'env.board_start_speed=[0.0, 0.0]'
      --set env.pushing_start.enabled=true --set env.pushing_start.probability=0.5
      --set 'commands.lin_vel_x=[0.4, 1.2]' --set 'commands.ang_vel_yaw=[-0.3, 0.3]')
# CARVET (session 40): the carving window's kickstart teacher resources/policies/papl_carve (the carving stone, trained
# with the clock held at 0.5 pi and CARVECOM's references) in place of papl_merged_wip, the mount's and PUSHING's still
# papl_merged_wip (PUSHING's weight 0 under CALF), the dismount's papl_dismount_wip (its weight 0 under XD); after STD15:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${CARVET[@]}" > logs/X.out 2>&1 &
# (kick_s40_carvet 5850 -> 5900: 22 and 31 of 60 on seeds 0 and 1 (papl_calf_wip 50, 51), its falls in CARVING 9 and
# 5 (0, 1), in the dismount 14 and 11 (3, 2), in PUSHING 8 and 12 (3, 2); the turn for -0.3 stronger, -0.21..-0.26
# rad/s against -0.12..-0.16: the stage's carving does not fit the clock's window.  Stopped)
CARVET=(--set 'runner.kickstart.experts=["dismount=resources/policies/papl_dismount_wip", "pushing,mount=resources/policies/papl_merged_wip", "carving=resources/policies/papl_carve"]')
# PROTO (session 41): every episode that is not a snapshot start (HOP50: half of them) starts as the protocol's
# trials do, in rho_0 at phi_0 = pi with the board at rest (env.init_phase [pi, pi], no pushing_start, no board
# speed), instead of the recipe's phi_0 uniform over the cycle, half in the PUSHING pose, the board at 0-1.5 m/s:
# under the protocol papl_calf_wip falls twice as often in its first cycle (14 of 35 falls on seeds 0-2, the first
# dismount from a rolling deck 5 of the 7 dismount falls; scripts/fall_phases.py's occurrences), a start the
# recipe draws in ~0.25 % of its episodes (no snapshot 0.5 x phi_0 in [pi, 1.2 pi] 0.1 x rho_0 rather than the PUSHING
# pose 0.5 x the board under 0.15 m/s 0.1).  After the recipe and STD15:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${PROTO[@]}" > logs/X.out 2>&1 &
# (kick_s41_proto 5850 -> 5950: 46 + 46, 47 + 44 of 120 at 5900, 5950 (papl_calf_wip 101); the first cycle's falls
# 12, 7 (8), PUSHING's 12, 18 (5) on seeds 0+1: the starts it gave up taught the push.  Stopped)
PROTO=(--set 'env.init_phase=[3.1416, 3.1416]' --set 'env.board_start_speed=[0.0, 0.0]' --set env.pushing_start.enabled=false)
# PUSHLEAN (session 42): PUSHING's window [1.2 pi, 1.8 pi) cloned toward papl_calf_wip itself (ANCHORPUSH's teacher, the
# window's BC weight back at 1 after CALF) with its labels moved by the lateral lean against the draw's CoM shift
# (runner.kickstart.com_correction in that window, along y and for a right shift only, the trunk moved 0.2 of -c_y
# to the left; the mount, CARVING and the dismount as in the recipe): scripts/probe_lateral_offset.py with the clock
# held in PUSHING keeps papl_calf_wip up at c_y -0.1 m in 12 / 17 / 19 of 20 trials with the trunk 0 / +0.02 / +0.04 m
# to the left, and at c_y +0.05 in 17 / 12 / 1 (a survival band that the shift moves); with the running clock at c_y
# -0.1 in 4 / 17 of 30 (0 / +0.02), at +0.1 in 19 / 14 (0 / -0.02: moved right it pushes slower), and the two-sided
# correction (kick_s42_pushlean 5900: 45 + 45 of 120) doubled the falls of a left shift; after the recipe and STD15:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${PUSHLEAN[@]}" > logs/X.out 2>&1 &
# (kick_s42_leanright 5900: 47 + 48 of 120 (papl_calf_wip 101), the right end's falls 4 against 7 but the hop's start
# (1.7-1.8 pi) 13 against 4; stopped at 5915.  Next: BC and the lean in 1.2-1.6 pi only, the hop's start PPO's)
PUSHLEAN=(--set 'runner.kickstart.experts=["dismount=resources/policies/papl_dismount_wip", "pushing=resources/policies/papl_calf_wip", "carving,mount=resources/policies/papl_merged_wip"]'
          --set runner.kickstart.window_weights.pushing=1.0 --set runner.kickstart.com_correction=true
          --set 'runner.kickstart.com_correction_windows=[pushing]' --set 'runner.kickstart.com_correction_axes=[y]'
          --set 'runner.kickstart.com_correction_sides=[right]' --set rewards.com_references.gain=0.2)
# LEAN16 (session 42): PUSHLEAN with the BC term (and so its lean) off at the hop's start, 1.6-1.8 pi
# (runner.kickstart.phase_weights), left to PPO as under CALF, so that the labels lean in the push proper only (after
# PUSHLEAN: ... "${STD15[@]}" "${PUSHLEAN[@]}" "${LEAN16[@]}").  kick_s43_lean16: 93, 88, 96 of 120 at 5900, 5950, 6000
# (papl_calf_wip 101; 90 on fresh seeds 3+4), the hop's start falling more (9-18 in 1.6-1.8 pi against 5), the right
# end as often (8, 8, 4 against 7).  Stopped.  Session 44: on fresh seeds its 6000 kept more than papl_calf_wip (484 of
# 600 on seeds 0-9 against 458), and carried on (kick_s44_long, 6000 -> 6405) 91, 100, 104, 102 of 120 at 6100-6400 on
# seeds 0+1, 480 of 600 on seeds 0-9 at 6400, which was resources/policies/papl_lean_wip until session 45 (commit
# a0d3cbe; now kick_s45_xhop 6600, resumed with XHOP below); from there:
#   DENSE=1 RESUME=<that model.pt> nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${PUSHLEAN[@]}" "${LEAN16[@]}" > logs/X.out 2>&1 &
LEAN16=(--set 'runner.kickstart.phase_weights=[[1.6, 1.8, 0.0]]')
# GAMMA995 (session 43): the discount 0.995 instead of 0.99 (a 4 s horizon at the 50 Hz policy instead of 2 s; the paper
# gives no value) with every step's reward halved (rewards.total_scale 0.5), so that r / (1 - gamma), the value's scale,
# stays where papl_calf_wip's critic has it (PPO's value clip moves a value 0.2 an update) while a fall costs the
# rider twice the shaping terms it did: the falls left are at the hop (1.6-1.9 pi), where r1-r4's references pay a
# fast step onto the deck against a fall that cost ~0.19 / (1 - 0.99) = 19 units of return.  After the recipe and STD15:
#   DENSE=1 RESUME=resources/policies/papl_calf_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${GAMMA995[@]}" > logs/X.out 2>&1 &
# (kick_s43_gamma: 80, 86, 92, 87 of 120 at 5900-6050, papl_calf_wip 101; with WARM20 below, kick_s43_gwarm: 92, 90 at
# 5900, 5950: the drop was the critic's, the hop's falls did not go (11-20 in 1.6-1.8 pi against 5).  Stopped)
GAMMA995=(--set runner.algorithm.gamma=0.995 --set rewards.total_scale=0.5)
# WARM20 (session 43): the run's first 20 updates train the critic alone (runner.critic_warmup_iterations; the actor put
# back after each), for a critic resumed under a changed discount or reward (after GAMMA995: ... "${GAMMA995[@]}" "${WARM20[@]}")
WARM20=(--set runner.critic_warmup_iterations=20)
# XHOP (session 45): HOP50's snapshot starts (half of the episodes) from papl_lean_wip's own pre-hop states (1.45 pi
# under the protocol, seed 7), half of them recorded with the trunk's CoM shifted left (c_y in [0.05, 0.1]: where
# the line falls at the hop, 52 of 116 draws), and each start under the domain parameters x_int its state was reached
# under (env.snapshot_start.restore_x_int; before, a start took the episode's own draw, so a state reached with the
# CoM shifted left went on with another shift).  After the recipe, STD15, PUSHLEAN and LEAN16 (kick_s45_xhop, from
# kick_s44_long 6400): 101 of 120 at 6600 on seeds 0+1 (6400: 102), 490 of 600 on seeds 0-9 (6400: 480, p 0.44), 8 of
# 10 kept in 44 of 60 command-seeds (39); its left shift's falls 46 against 49 and its training episodes begun before
# the hop falling as often throughout (with LR4 after it, kick_s45_xhoplr: 100 at 6700, no better; with NOMOUNT after
# it from that 6600, kick_s45_xnomount: 101 at 6675, 8 of 10 in all 12 command-seeds of seeds 0+1; on seeds 0-9 in
# session 46 490 of 600, as xhop 6600).  Its 6600 was resources/policies/papl_lean_wip until session 46 (commit ab10c48;
# now XCMD's 6800, below); resume it with:
#   DENSE=1 RESUME=resources/policies/papl_lean_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${PUSHLEAN[@]}" "${LEAN16[@]}" "${XHOP[@]}" > logs/X.out 2>&1 &
XHOP=(--set env.snapshot_start.file=resources/starts/prehop_protocol_xint_lean_wip.npz
      --set env.snapshot_start.restore_x_int=true)
# LAM98 (session 46): GAE's lambda 0.98 instead of 0.95 (rsl-rl's default; the paper gives none), so that the advantage
# of a step carries a fall ~0.7 s later (1 / (1 - 0.99 x 0.98) = 34 policy steps) instead of ~0.3 s (17): the hop's falls
# with the CoM shifted left come ~1 s after the trunk's posture set them up (session 44's traces); within a rollout of
# 24 steps, bootstrapped by the critic after it, so a later fall reaches the step through V alone.  Unlike GAMMA995 it
# leaves the value's scale where the resumed critic has it (the lambda-return estimates the same V).  After XHOP and
# NOMOUNT, from kick_s46_xnomount 6700: ... "${XHOP[@]}" "${NOMOUNT[@]}" "${LAM98[@]}" (kick_s46_lam98: 196, 195 of 240
# at 6800, 6900 on seeds 0-3, xhop 6600 205; its training episodes begun before the hop fell as often.  Stopped)
LAM98=(--set runner.algorithm.lam=0.98)
# XCMD (session 46): XHOP's starts recorded again (the same protocol and draws, from papl_lean_wip 6600) with the
# command each state was ridden under, and every snapshot start riding that command (env.snapshot_start.restore_command)
# instead of a fresh draw: a board pushed to 1.4 m/s resumed under c_v 0.3 is no hop the protocol asks for, and the
# hop's falls with the CoM shifted left gather where the board is fast (probe_hop_noise.py: 29 % of the mean action's
# hops from states above 1.1 m/s fall, 3 % below; under the protocol 27 of 73 left-shift trials at c_v 1.0 fall at the
# hop against 13 of 68 at 0.5).  After XHOP (it overrides its file), from papl_lean_wip (xhop 6600; kick_s46_xcmd):
# 201, 208 of 240 at 6700, 6800 on seeds 0-3 (xhop 6600: 205), 510 of 600 on seeds 0-9 at 6800 (490, p 0.088), 8 of 10
# kept in 48 of 60 command-seeds (44); its training episodes begun before the hop fell as often (0.35-0.45).  Its 6800
# is resources/policies/papl_lean_wip (with its optimizer state; xhop 6600 at commit ab10c48); resume:
#   DENSE=1 RESUME=resources/policies/papl_lean_wip nohup bash scripts/ride.sh 1000 256 --run_name X "${K[@]}" "${A[@]}" \
#       "${STD01[@]}" "${XD[@]}" "${CALF[@]}" "${LOWLR[@]}" "${HOP[@]}" "${HOP50[@]}" "${OVER[@]}" "${CALF10[@]}" \
#       "${HARD[@]}" "${COMW[@]}" "${STD15[@]}" "${PUSHLEAN[@]}" "${LEAN16[@]}" "${XHOP[@]}" "${XCMD[@]}" > logs/X.out 2>&1 &
XCMD=(--set env.snapshot_start.file=resources/starts/prehop_protocol_cmd_lean_wip.npz
      --set env.snapshot_start.restore_command=true)
# CORNER (session 47): XCMD's 512 starts joined (scripts/merge_starts.py) to 256 more recorded from papl_lean_wip (xcmd
# 6800) in the corner where the hop falls: c_v drawn in [0.9, 1.5] and every CoM shifted left (c_y in [0.05, 0.1]),
# seed 11; 63 % of the joined starts are at c_v >= 0.9 (XCMD's: 44 %).  After XCMD (it overrides its file), from
# papl_lean_wip (kick_s47_corner): 198 of 240 at 6900 on seeds 0-3 (xcmd 6800: 208), its left-shift falls 16 against
# 17 and the other draws' 26 against 15.  Stopped.
CORNER=(--set env.snapshot_start.file=resources/starts/prehop_corner_lean_wip.npz)
# HOPSTD (session 47): the rollouts' std two thirds at the hop onto the deck, 1.6-2.0 pi (runner.actor.phase_std_scales;
# 0.1 there under STD15's cap of 0.15): probe_hop_noise.py found the sampled rides at the hop falling twice as often as
# the mean action's, so PPO trained there mostly on surviving its own noise.  After XCMD, from papl_lean_wip
# (kick_s47_hopstd): 207, 210, 199 of 240 at 6900, 7000, 7100 on seeds 0-3 (xcmd 6800: 208), 503 of 600 on seeds 0-9 at
# 7000 (510, p 0.57), the left shift at c_v 1.0 falling 30 times against 23; its training episodes begun in a snapshot
# fell less (0.27-0.35 against 0.35-0.45): less noise is not what the mean action lacks at the hop.  Stopped at 7110
HOPSTD=(--set 'runner.actor.phase_std_scales=[[1.6, 2.0, 0.67]]')

# PUSHCAP (session 48): the push's overshoot of c_v charged in PUSHING (rewards.scales.pushing_overspeed: max(v - c_v -
# 0.1, 0) m/s, at -10 per m/s): traced under the protocol at c_v 1.0 with every CoM shifted left (trace_falls.py, 48
# trials of papl_lean_wip), the board is at 1.24 m/s over 1.55-1.6 pi in the cycles that stay up, 1.41 in those that
# hop and fall and 1.21 in those that never hop (8 of 11 fall); the push peaks at 1.29 m/s as the hop starts (1.6 pi).
# After XCMD, from papl_lean_wip (kick_s49_pushcap; session 48's run was lost to a restart): 202 of 240 at 6900 on
# seeds 0-3 (xcmd 6800: 208; XCMD alone to 6900: 208), the board no slower as the mount starts (0.875 m/s against
# 0.881 in the same trials): at 3e-5, with BC on the pushing expert, the charge did not change the push.  Stopped.
PUSHCAP=(--set rewards.scales.pushing_overspeed=-10.0)
# PUSHCAPBC (session 50): PUSHCAP with the BC term off over the late push as well as the hop's start, 1.3-1.8 pi
# (replaces LEAN16's [1.6, 1.8); give it after LEAN16), where the board gains 0.35 m/s before the hop (hop_timing.py
# --profile, session 48): whether the charge can slow the push once BC no longer holds it to the expert's.  After
# XCMD, from papl_lean_wip (kick_s50_pushcapbc): 195 of 240 at 6900 on seeds 0-3 (xcmd 6800: 208, p 0.085), the board
# as fast as the mount starts (0.882 m/s against 0.881); at -30 per m/s (kick_s50_pushcapbc30, --set
# rewards.scales.pushing_overspeed=-30.0 after it) 209 (p 1) and the board faster, not slower (0.949 against 0.882),
# its left-shift falls at c_v 1.0 14 of 35 (12).  Stopped at 6908.
PUSHCAPBC=("${PUSHCAP[@]}" --set 'runner.kickstart.phase_weights=[[1.3, 1.8, 0.0]]')
# SLOWLABEL (session 50): the pushing expert's labels over the push proper (1.2-1.6 pi) taken as if commanded
# c_v - 0.2 m/s (runner.kickstart.command_offsets; the student's own c_v input unchanged): under the protocol the board
# is at 0.88 m/s as the mount starts against a mean c_v of 0.75, and the hop falls where it is fast; BC toward the
# expert's own push held it there whatever PUSHCAP charged (session 49).  After LEAN16 (its 1.6-1.8 pi stays PPO's):
#   ... "${LEAN16[@]}" "${XHOP[@]}" "${XCMD[@]}" "${SLOWLABEL[@]}"
# (kick_s50_slowlabel, from papl_lean_wip: 203 of 240 at 6900 on seeds 0-3 (xcmd 6800: 208, p 0.55), the board at the
# mount 0.740 m/s against 0.884; c_v 1.0 keeps 105 of 120 (102), c_v 0.5 98 (106).  At -0.4 (kick_s50_slowlabel40,
# --set 'runner.kickstart.command_offsets=[[1.2, 1.6, -0.4]]'): 195 at 6875, c_v 1.0 105, its left-shift falls 6 of
# 35 (12), c_v 0.5 90.  Stopped.  Next: an offset only at the fast command)
SLOWLABEL=(--set 'runner.kickstart.command_offsets=[[1.2, 1.6, -0.2]]')
# RAMPLABEL (session 51): SLOWLABEL's offset only where the command is fast (runner.kickstart.command_offsets_ramp
# [0.5, 1.0]: none at c_v <= 0.5, all of dv at c_v >= 1.0): at -0.2 and -0.4 the slower push cost trials at c_v 0.5
# (98 and 90 of 120 against 106) and helped at c_v 1.0 (its left-shift hop falls 6 of 35 at -0.4 against 12).
# After LEAN16:  ... "${LEAN16[@]}" "${XHOP[@]}" "${XCMD[@]}" "${RAMPLABEL[@]}"
# (kick_s51_ramp30, from papl_lean_wip: 206 of 240 at 6900 on seeds 0-3 (xcmd 6800: 208), 508 of 600 on seeds 0-9
# (510, p 0.92), 202 at 7000; on seeds 0-3 the board at the mount 0.935 m/s at c_v 1.0 against 1.141, 0.572 at c_v 0.5 against
# 0.609 (no offset there); on seeds 0-9 c_v 1.0 keeps 258 of 300 (257): its left-shift falls 18 against 23, the others 24 against
# 20.  At -0.4 (kick_s51_ramp40): 196 at 6900, c_v 1.0 103 of 120 (102), c_v 0.5 93 (106).  Stopped.)
RAMPLABEL=(--set 'runner.kickstart.command_offsets=[[1.2, 1.6, -0.3]]' --set 'runner.kickstart.command_offsets_ramp=[0.5, 1.0]')
# FR30 (session 52): domain_rand.failure_replay on (probability 0.3, buffer 256: a share of the fresh draws' resets
# takes the x_int of an episode that fell, Prioritized Level Replay; session 18 tried it on a rider that fell in 2 s)
# on the plateaued rider.  After XCMD, from papl_lean_wip (kick_s52_fr30): 213 of 240 at 6900 on seeds 0-3 (xcmd
# 6800: 208, p 0.51), 516 of 600 on seeds 0-9 (510, p 0.62), 8 of 10 kept in 51 of 60 command-seeds (48), every
# criterion on seeds 0, 2, 3, 4, 7 (papl_lean_wip: 0, 3, 4, 6); the left shift's falls (c_y > 0.05) 31 against 39,
# the other draws' 53 against 51: the first change of sessions 47-52 whose fewer falls in one corner did not
# come back in another; 198 and 207 of 240 at 6950 and 7000 (docs/RESULTS.md, session 52)
FR30=(--set domain_rand.failure_replay.enabled=true --set domain_rand.failure_replay.probability=0.3)
# P812 (session 52): the clock's period T_phi drawn from [8, 12] s instead of Sec. IV-A's [4, 12] (the protocol rides
# 10 s; a fast clock's hop takes 0.8 s): after XCMD, from papl_lean_wip (kick_s52_p812): 208 of 240 at 6900 on seeds
# 0-3 (208, 18 / 18 discordant).  Stopped at 6903.
P812=(--set 'phase.period_range=[8.0, 12.0]')
