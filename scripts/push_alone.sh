#!/usr/bin/env bash
# Issue 11's "pushing alone" stepping stone (docs/RESULTS.md, session 8): the papl task with the clock held
# in PUSHING (env.phase_rate 0 at phi 1.5 pi, as evaluate.py --hold_phase 4.712 tests it), the board at rest,
# half the episodes in the PUSHING pose and half in rho_0, 10 s; r4 leaves the left legs free, the r9/r10
# terms and r11's force are off, no clip; the PUSHING trunk over the deck (rewards.pushing, session 8).
#   nohup bash scripts/push_alone.sh [ITERATIONS] [NUM_ENVS] [more train.py flags] > logs/push.out 2>&1 &
#   RESUME=logs/papl/<run>/model_N.pt bash scripts/push_alone.sh ...   # default: resources/policies/papl_wip
# The std is 0.4 unless the flags set it (a later --set of the same key wins).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
source scripts/stage_common.sh                                          # STAGE_COMMANDS, BUSHING, LEARNER
STAGE=(--set 'env.init_phase=[4.712, 4.712]' --set env.phase_rate=0.0 --set env.episode_length_s=10.0
       --set env.pushing_start.enabled=true --set env.pushing_start.probability=0.5 --set 'env.board_start_speed=[0.0, 0.0]'
       "${STAGE_COMMANDS[@]}" "${BUSHING[@]}" --set domain_rand.bushing_curriculum.advance_survival_s=5.0
       --set runner.actor.distribution_cfg.init_std=0.4 --set 'runner.actor.distribution_cfg.std_range=[0.4, 0.4]'
       "${LEARNER[@]}")
source scripts/dense_recipe.sh
STAGE+=("${DENSE_RECIPE[@]}")
ITERS=${1:-2000}
ENVS=${2:-64}
$PY scripts/train.py --task papl --resume_from "${RESUME:-resources/policies/papl_wip}" --num_envs "$ENVS" \
    --max_iterations "$ITERS" --seed 1 --run_name push_alone --headless "${STAGE[@]}" "${@:3}"
