#!/usr/bin/env bash
# Do data-parallel ranks learn as one process does? (issue 15)  Three stage-1 runs from scratch,
# each ITERS iterations of ENVS envs x the config's steps in all: one process with seed 0, the
# same with seed 1 (the seed-to-seed noise), and RANKS torchrun ranks (gloo) of ENVS / RANKS envs
# each, seed 0. Then `tools/ab_curves.py --distance` prints their curves in windows and the
# distances between them. The two one-process runs go side by side, one core each; the ranks
# after them, one core each.
#   ITERS=200 ENVS=128 RANKS=2 OUT=/tmp/dp_learning tools/dp_learning.sh [CONFIG]
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
CONFIG=${1:-configs/stage1_pyramid_b.toml}
ITERS=${ITERS:-200}
ENVS=${ENVS:-128}
RANKS=${RANKS:-2}
WINDOW=${WINDOW:-25}
OUT=${OUT:-/tmp/dp_learning}
mkdir -p "$OUT"
common=(--config "$CONFIG" --runs-dir "$OUT/runs" --max-iterations "$ITERS" --set runner.progress_bar=false
        --set runner.save_interval=1000)
echo "one process x $ENVS envs, seeds 0 and 1, side by side ..." >&2
OMP_NUM_THREADS=1 "$PY" -m stairdog.train "${common[@]}" --run-name one-s0 --seed 0 --num-envs "$ENVS" --threads 1 > "$OUT/one-s0.log" 2>&1 &
p0=$!
OMP_NUM_THREADS=1 "$PY" -m stairdog.train "${common[@]}" --run-name one-s1 --seed 1 --num-envs "$ENVS" --threads 1 > "$OUT/one-s1.log" 2>&1 &
p1=$!
wait "$p0" "$p1"
echo "$RANKS ranks x $((ENVS / RANKS)) envs, seed 0 ..." >&2
OMP_NUM_THREADS=1 "$PY" -m torch.distributed.run --standalone --nproc-per-node "$RANKS" -m stairdog.train "${common[@]}" \
  --run-name dp-s0 --seed 0 --num-envs $((ENVS / RANKS)) --threads 1 > "$OUT/dp-s0.log" 2>&1
"$PY" tools/ab_curves.py --window "$WINDOW" --distance "$OUT/runs/one-s0/metrics.csv" "$OUT/runs/one-s1/metrics.csv" \
  "$OUT/runs/dp-s0/metrics.csv" | tee "$OUT/table.md"
