#!/usr/bin/env bash
# Does it learn?  A fixed budget of the papl task on this machine (2 cores), then a report.
#   bash scripts/learning_check.sh [ITERATIONS] [NUM_ENVS]
# Run it in the background (about an hour with the defaults):
#   nohup bash scripts/learning_check.sh > logs/learning_check.out 2>&1 &
set -euo pipefail
cd "$(dirname "$0")/.."
ITERS=${1:-600}
ENVS=${2:-32}
PY=.venv/bin/python
$PY scripts/train.py --task papl --num_envs "$ENVS" --max_iterations "$ITERS" --seed 1 --run_name learning_check
RUN=$(ls -d logs/papl/*_learning_check | tail -n 1)
$PY scripts/learning_report.py "$RUN" --png "$RUN/curves.png" | tee "$RUN/report.json"
