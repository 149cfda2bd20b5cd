#!/usr/bin/env bash
# The riding recipe of docs/RESULTS.md (run 5, session 4; aids added in sessions 5, 6 and 7): continue the shipped work-in-progress
# checkpoint with its training aids, then ship the newest checkpoint back in its place.
#   nohup bash scripts/ride.sh [ITERATIONS] [NUM_ENVS] > logs/ride.out 2>&1 &
#   RESUME=logs/papl/<run>/model_N.pt bash scripts/ride.sh ...   # resume another checkpoint
#   bash scripts/ride.sh ITERATIONS NUM_ENVS --set KEY=VALUE ...   # more train.py flags after the first two
#   DENSE=1 bash scripts/ride.sh ...             # push_alone.sh's reward recipe (session 9; below)
#   bash scripts/ride.sh ship                    # after stopping it: ship the newest ride checkpoint
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
source scripts/stage_common.sh                          # LEARNER, BUSHING (the c_omega input 4x larger since run 6c)
AIDS=(--set 'env.init_phase=[0.0, 6.2832]' --set 'env.board_start_speed=[0.0, 1.5]' --set env.pushing_start.enabled=true --set env.pushing_start.probability=0.5
      "${BUSHING[@]}" --set domain_rand.bushing_curriculum.advance_survival_s=5.0
      --set runner.actor.distribution_cfg.init_std=0.2 --set 'runner.actor.distribution_cfg.std_range=[0.05, 0.2]'
      "${LEARNER[@]}"
      --set rewards.pushing_stroke.enabled=true --set rewards.scales.carving_deck_roll=3.0
      --set rewards.transition_refs.enabled=true       # since runs 7b, 7c (session 6): the reward aids
      --set rewards.pushing_stroke.two_sided=true --set rewards.pushing_stroke.amplitude=0.07)  # since 8c, 8e (session 7)
if [ -n "${DENSE:-}" ]; then
  # DENSE=1 (session 9): the reward recipe that taught pushing alone (push_alone.sh) on the main line: the
  # trunk over the deck, r4's left legs free in PUSHING, every r9/r10 term and r11's force at 0, no clip, no
  # stroke aid (push_alone.sh has none); the transition references stay
  source scripts/dense_recipe.sh
  AIDS+=("${DENSE_RECIPE[@]}" --set rewards.pushing_stroke.enabled=false)
fi
if [ "${1:-}" = "ship" ]; then
  RUN=$(ls -d logs/papl/*_ride | tail -n 1)
  CKPT="$RUN/$(ls "$RUN" | grep "^model_.*\.pt$" | sort -t_ -k2 -n | tail -n 1)"   # by iteration, not by the run's name
  cp resources/policies/papl_wip/training.json /tmp/papl_wip_history.json
  $PY scripts/ship_policy.py --checkpoint "$CKPT" --name papl_wip --runs "$RUN" --history /tmp/papl_wip_history.json \
      --command "bash scripts/ride.sh (resumes resources/policies/papl_wip)"
  exit 0
fi
ITERS=${1:-2000}
ENVS=${2:-64}
$PY scripts/train.py --task papl --resume_from "${RESUME:-resources/policies/papl_wip}" --num_envs "$ENVS" \
    --max_iterations "$ITERS" --seed 1 --run_name ride "${AIDS[@]}" "${@:3}"
