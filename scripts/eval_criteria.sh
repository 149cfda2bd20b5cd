#!/usr/bin/env bash
# Issue 11's three evaluations of one checkpoint (docs/RESULTS.md):
#   the paper's protocol on the six commands c_v in {0.5, 1.0} x c_omega in {-0.3, 0, 0.3};
#   carving alone (clock held at 0.5 pi, board rolling at 1 m/s, 20 s);
#   pushing alone (clock held at 1.5 pi, board at rest, 20 s).
#   bash scripts/eval_criteria.sh CHECKPOINT OUT_PREFIX [NUM_WORKERS] [more evaluate.py flags, e.g. --expert ...]
# writes OUT_PREFIX_criteria/, OUT_PREFIX_carving/, OUT_PREFIX_pushing/ (summary.json, commands.csv, ...)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then echo "usage: bash scripts/eval_criteria.sh CHECKPOINT OUT_PREFIX [NUM_WORKERS]" >&2; exit 2; fi
CKPT=$1; OUT=$2; W=${3:-2}
PY=.venv/bin/python
$PY scripts/evaluate.py --checkpoint "$CKPT" --num_workers "$W" \
    --commands "0.5,-0.3;0.5,0.0;0.5,0.3;1.0,-0.3;1.0,0.0;1.0,0.3" --out "${OUT}_criteria" "${@:4}"
$PY scripts/evaluate.py --checkpoint "$CKPT" --num_workers "$W" \
    --commands "1.0,0.3;1.0,-0.3" --hold_phase 1.571 --board_speed 1.0 --duration_s 20 --out "${OUT}_carving" "${@:4}"
$PY scripts/evaluate.py --checkpoint "$CKPT" --num_workers "$W" \
    --commands "0.5,0.0;1.0,0.0" --hold_phase 4.712 --board_speed 0 --duration_s 20 --out "${OUT}_pushing" "${@:4}"
