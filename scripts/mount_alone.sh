#!/usr/bin/env bash
# Issue 11's mount as a stage of its own (docs/RESULTS.md, session 9): the papl task with the clock running,
# every episode starting in the PUSHING pose (board at rest) at phi_0 in [1.56 pi, 1.8 pi], 5 s: the end of
# PUSHING, the mount (TRANSITION on [1.8 pi, 0.2 pi]) and the first 0.56-0.8 pi of CARVING.  The transition
# references pay for the left feet stepping onto the deck; the rest as push_alone.sh (r4 leaves the left
# legs free in PUSHING, r9/r10 terms and r11's force off, no clip, the PUSHING trunk over the deck).
#   nohup bash scripts/mount_alone.sh [ITERATIONS] [NUM_ENVS] [more train.py flags] > logs/mount.out 2>&1 &
#   RESUME=logs/papl/<run>/model_N.pt bash scripts/mount_alone.sh ...   # default: resources/policies/papl_push_wip
# The std is 0.3 unless the flags set it (a later --set of the same key wins).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
source scripts/stage_common.sh                                          # STAGE_COMMANDS, BUSHING, LEARNER
STAGE=(--set 'env.init_phase=[4.9, 5.65]' --set env.episode_length_s=5.0
       --set env.pushing_start.enabled=true --set env.pushing_start.probability=1.0
       --set 'env.pushing_start.phase=[4.9, 5.66]' --set 'env.board_start_speed=[0.0, 0.0]'
       "${STAGE_COMMANDS[@]}" "${BUSHING[@]}" --set domain_rand.bushing_curriculum.advance_survival_s=3.0
       --set runner.actor.distribution_cfg.init_std=0.3 --set 'runner.actor.distribution_cfg.std_range=[0.3, 0.3]'
       "${LEARNER[@]}" --set rewards.transition_refs.enabled=true)
source scripts/dense_recipe.sh
STAGE+=("${DENSE_RECIPE[@]}")
ITERS=${1:-2000}
ENVS=${2:-64}
$PY scripts/train.py --task papl --resume_from "${RESUME:-resources/policies/papl_push_wip}" --num_envs "$ENVS" \
    --max_iterations "$ITERS" --seed 1 --run_name mount_alone --headless "${STAGE[@]}" "${@:3}"
