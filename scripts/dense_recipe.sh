# The reward recipe that taught pushing alone (docs/RESULTS.md, sessions 8 and 9), sourced by push_alone.sh,
# mount_alone.sh, mount_rsi.sh and ride.sh (DENSE=1): the PUSHING trunk over the deck (rewards.pushing, session 8), r4's left
# legs free in PUSHING, no clip, and every r9 smoothness and r10 stabilisation term and r11's foot force at 0.
DENSE_RECIPE=(--set rewards.pushing.body_y=0.0 --set rewards.pushing.left_foot_out=0.09 --set rewards.pushing.right_foot_in=0.06
              --set 'rewards.riding_posture_pushing=[0.7, 0.0]' --set rewards.only_positive_rewards=false)
for t in smoothness_action_rate smoothness_dof_vel smoothness_dof_acc smoothness_torque smoothness_power \
    stabilization_body_acc stabilization_body_angvel stabilization_body_vz stabilization_deck_acc \
    stabilization_deck_pitch_rate stabilization_deck_angacc safety_foot_force; do DENSE_RECIPE+=(--set "rewards.scales.$t=0.0"); done
