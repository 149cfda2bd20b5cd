# The learner and curriculum flags that the main line (ride.sh) and its stages (push_alone.sh, mount_alone.sh,
# mount_rsi.sh) share, sourced by each; what differs per stage (the std, the bushing curriculum's advance, the
# starts, the rewards) stays in the scripts.
#   LEARNER: PPO at a fixed learning rate 1e-4 and entropy 0.001 (session 3: rsl-rl's adaptive rate sits at its
#            floor once the std is small), the c_omega input 4x legged_gym's scale (since run 6c, session 5:
#            every stage keeps the main line's network input)
#   BUSHING: the bushing curriculum, from 3x Table I's stiffness (each script sets its advance_survival_s)
#   STAGE_COMMANDS: a stage's commands: no command curriculum, c_v uniform in [0.3, 1.2]
LEARNER=(--set runner.algorithm.schedule=fixed --set runner.algorithm.learning_rate=1.0e-4
         --set runner.algorithm.entropy_coef=0.001 --set 'normalization.command_scale=[2.0, 1.0]')
BUSHING=(--set domain_rand.bushing_curriculum.enabled=true --set domain_rand.bushing_curriculum.start=3.0)
STAGE_COMMANDS=(--set commands.curriculum.enabled=false --set 'commands.lin_vel_x=[0.3, 1.2]')
