#!/usr/bin/env bash
# Issue 11's mount as a stage started inside it (docs/RESULTS.md, session 10): every episode starts on the
# transition references mid-mount (env.transition_start, the mount window only, at progress u in PROGRESS:
# 0.5-1 is RL's step with FL already on the deck), the board rolling at 0.3-1.2 m/s as after a push, the
# clock running; 4 s: the rest of the mount and the first seconds of CARVING.  A reverse curriculum by
# hand: PROGRESS=0.5,1.0 first, then 0.0,1.0 (FL's step too).  The bushing starts 3x stiff and relaxes to
# Table I as episodes survive (the bushing curriculum, 3 s of the 4).  Rewards: the main line's DENSE
# recipe (scripts/dense_recipe.sh) with the transition references.
#   nohup bash scripts/mount_rsi.sh [ITERATIONS] [NUM_ENVS] [more train.py flags] > logs/mount_rsi.out 2>&1 &
#   RESUME=logs/papl/<run>/model_N.pt PROGRESS=0.0,1.0 bash scripts/mount_rsi.sh ...   # default: resources/policies/papl_wip
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
PROGRESS=${PROGRESS:-0.5,1.0}
source scripts/stage_common.sh                                          # STAGE_COMMANDS, BUSHING, LEARNER
STAGE=(--set 'env.init_phase=[5.655, 6.912]' --set env.episode_length_s=4.0     # phi_0 in the mount window
       --set env.pushing_start.enabled=false --set env.transition_start.enabled=true
       --set env.transition_start.probability=1.0 --set 'env.transition_start.windows=[mount]'
       --set "env.transition_start.progress=[$PROGRESS]" --set 'env.transition_start.board_speed=[0.3, 1.2]'
       "${STAGE_COMMANDS[@]}" "${BUSHING[@]}" --set domain_rand.bushing_curriculum.advance_survival_s=3.0
       --set runner.actor.distribution_cfg.init_std=0.3 --set 'runner.actor.distribution_cfg.std_range=[0.05, 0.3]'
       "${LEARNER[@]}" --set rewards.transition_refs.enabled=true --set rewards.scales.carving_deck_roll=3.0)
source scripts/dense_recipe.sh
STAGE+=("${DENSE_RECIPE[@]}")
ITERS=${1:-2000}
ENVS=${2:-64}
$PY scripts/train.py --task papl --resume_from "${RESUME:-resources/policies/papl_wip}" --num_envs "$ENVS" \
    --max_iterations "$ITERS" --seed 1 --run_name mount_rsi --headless "${STAGE[@]}" "${@:3}"
