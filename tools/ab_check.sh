#!/usr/bin/env bash
# An A/B check at equal env steps (docs/training.md, Log): export each checkpoint to ONNX and run
# `eval` on the same stair type, test levels and seed, then print eval's table for each checkpoint.
# Run from the repository root with the package installed and `target/release/eval` built:
#   tools/ab_check.sh lshaped 1-4 100 runs/a/checkpoints/model_400.pt runs/b/checkpoints/model_400.pt
# Args: TERRAIN LEVELS EPISODES CHECKPOINT... ; OUT (default /tmp/ab_check) keeps each eval's files.
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: tools/ab_check.sh TERRAIN LEVELS EPISODES CHECKPOINT..." >&2
  exit 2
fi
terrain=$1 levels=$2 episodes=$3
shift 3
: "${OUT:=/tmp/ab_check}" "${PY:=python}" "${EVAL:=target/release/eval}"
[ -x "$EVAL" ] || { echo "no eval binary at $EVAL (cargo build --release --bin eval)" >&2; exit 2; }
for ckpt in "$@"; do
  [ -f "$ckpt" ] || { echo "no checkpoint $ckpt" >&2; exit 2; }
  tag=$(echo "$ckpt" | tr '/' '_' | sed 's/\.pt$//')
  dir="$OUT/$tag/$terrain"
  mkdir -p "$dir"
  "$PY" -m stairdog.export "$ckpt" --out "$dir/policy.onnx" > /dev/null
  nice -n 5 "$EVAL" --policy "$dir/policy.onnx" --terrain "$terrain" --levels "$levels" \
    --episodes "$episodes" --record 0 --out "$dir" --quiet > "$dir/table.md"
  echo "## $ckpt"
  grep '^|' "$dir/table.md"   # eval's table: success with its 95 % interval, falls, time-outs
done
