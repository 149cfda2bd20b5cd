#!/usr/bin/env bash
# One checkpoint under issue 11's protocol on several seeds, each paired with reference evaluations of the same seed
# (scripts/compare_evals.py), in the file names scripts/eval_table.py reads (docs/RESULTS.md, sessions 26-34):
#   bash scripts/eval_paired.sh CHECKPOINT NAME [SEEDS]
#   PREFIX=session34 PAUSE="run_name kick_s34_" bash scripts/eval_paired.sh logs/papl/<run>/model_6000.pt apfree_6000 "0 1"
# writes docs/results/<PREFIX>_<NAME>_test_seed<S>/ (evaluate.py --save_trials; skipped where its summary.json exists)
# and docs/results/<PREFIX>_compare_<REF>_vs_<NAME>_seed<S>.txt for every REF=DIR in REFS (DIR + _seed<S>: the
# reference's evaluation of that seed).  Then: python scripts/eval_table.py --prefix <PREFIX> --ref <REF>.
# PAUSE: a pkill -f pattern of training runs to stop (SIGSTOP) while the evaluation runs and to continue (SIGCONT)
# after it, so that the two do not share the CPU; evaluations of one machine queue on a lock file.
# JOBS: how many seeds run at once (default 1; each seed is its own --num_workers 1 process, so the trials are the
# same whatever JOBS is: JOBS=2 halves the wall time on the 2-core machine).
# A checkpoint from a run folder must be given as logs/papl/<run>/model_N.pt (evaluate.py reads its config.yaml).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then echo "usage: bash scripts/eval_paired.sh CHECKPOINT NAME [SEEDS]" >&2; exit 2; fi
CKPT=$1; NAME=$2; SEEDS=${3:-"0 1"}
PREFIX=${PREFIX:-eval}
REFS=${REFS:-"hop50_5400=docs/results/session27_hop50_5400_test std15_5850=docs/results/session32_std15_5850_test"}
PY=.venv/bin/python
JOBS=${JOBS:-1}                   # seeds evaluated at once (one process each; 2 on this 2-core machine)
C="0.5,-0.3;0.5,0.0;0.5,0.3;1.0,-0.3;1.0,0.0;1.0,0.3"       # the protocol's six commands (issue 11)
[ -e "$CKPT" ] || { echo "eval_paired.sh: no checkpoint at $CKPT" >&2; exit 2; }
case "$JOBS" in ''|*[!0-9]*|0) echo "eval_paired.sh: JOBS must be a positive integer, not '$JOBS'" >&2; exit 2;; esac
for R in $REFS; do
  case "$R" in *=*) ;; *) echo "eval_paired.sh: REFS entry '$R' is not NAME=DIR" >&2; exit 2;; esac
done
exec 9>"${TMPDIR:-/tmp}/papl_eval_paired.lock"
flock 9
resume() { if [ -n "${PAUSE:-}" ]; then pkill -CONT -f "$PAUSE" || true; fi; }
trap resume EXIT
if [ -n "${PAUSE:-}" ]; then pkill -STOP -f "$PAUSE" || true; fi
seed_dir() { echo "docs/results/${PREFIX}_${NAME}_test_seed$1"; }
evaluate_seed() {   # one seed's evaluation (a process of its own, --num_workers 1: the trials do not depend on JOBS)
  local S=$1 D; D=$(seed_dir "$1")
  [ -f "$D/summary.json" ] && return 0
  $PY scripts/evaluate.py --checkpoint "$CKPT" --num_workers 1 --commands "$C" --save_trials --seed "$S" --out "$D" \
      > "$D.log" 2>&1 || { echo "eval_paired.sh: evaluate.py failed, see $D.log" >&2; return 1; }
  rm -f "$D.log"
}
PIDS=()
for S in $SEEDS; do
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do sleep 2; done
  evaluate_seed "$S" & PIDS+=($!)
done
FAILED=0
for P in "${PIDS[@]}"; do wait "$P" || FAILED=1; done
[ "$FAILED" = 0 ] || exit 1
for S in $SEEDS; do
  D=$(seed_dir "$S")
  for R in $REFS; do
    REF=${R%%=*}; DIR=${R#*=}_seed$S
    if [ -f "$DIR/trials.npz" ]; then
      $PY scripts/compare_evals.py "$DIR" "$D" > "docs/results/${PREFIX}_compare_${REF}_vs_${NAME}_seed$S.txt"
    else
      echo "eval_paired.sh: no reference $DIR/trials.npz, $REF skipped for seed $S" >&2
    fi
  done
  $PY - "$D/summary.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
kept = [c["trials"] - c["violations"] for c in d["commands"]]
print(f"{sys.argv[1]}: kept {d['trials'] - d['violations']} of {d['trials']} {kept}, error {d['mean_error']:.3f}")
EOF
done
