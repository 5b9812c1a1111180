#!/usr/bin/env bash
# End-to-end training throughput on this machine: one process with all cores' threads against
# data-parallel ranks of one thread each (torchrun, gloo), the same total envs and samples per
# iteration. Prints a Markdown table of the median env steps/s over the timed iterations.
#   ITERS=8 ENVS=256 RANKS=2 tools/bench_dp.sh [CONFIG]
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
CONFIG=${1:-configs/stage1_pyramid_b.toml}
ITERS=${ITERS:-8}
ENVS=${ENVS:-256}
RANKS=${RANKS:-2}
STEPS=${STEPS:-24}
CORES=$(nproc)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
common=(--config "$CONFIG" --runs-dir "$TMP/runs" --max-iterations "$ITERS" --set runner.progress_bar=false
        --set runner.save_interval=1000 --set "runner.num_steps_per_env=$STEPS")
echo "one process, $ENVS envs, $CORES threads ..." >&2
"$PY" -m stairdog.train "${common[@]}" --run-name one --num-envs "$ENVS" --threads "$CORES" > "$TMP/one.log" 2>&1
echo "$RANKS ranks x $((ENVS / RANKS)) envs, 1 thread each ..." >&2
OMP_NUM_THREADS=1 "$PY" -m torch.distributed.run --standalone --nproc-per-node "$RANKS" -m stairdog.train "${common[@]}" \
  --run-name dp --num-envs $((ENVS / RANKS)) --threads 1 > "$TMP/dp.log" 2>&1
"$PY" - "$TMP" "$ENVS" "$RANKS" "$CORES" "$STEPS" <<'PYEOF'
import csv, statistics, sys, platform
tmp, envs, ranks, cores, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
def med(name):
    rows = list(csv.DictReader(open(f"{tmp}/runs/{name}/metrics.csv")))[1:]  # the first iteration warms up
    return statistics.median(float(r["perf/env_steps_per_s"]) for r in rows), statistics.median(float(r["perf/collect_s"]) for r in rows), statistics.median(float(r["perf/learn_s"]) for r in rows)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
one, dp = med("one"), med("dp")
print(f"{cpu}, {cores} cores, {envs} envs x {steps} steps per iteration in all, medians of the iterations after the first\n")
print("| trainer | rollout s | update s | env steps/s end to end | vs one process |")
print("|---|---:|---:|---:|---:|")
print(f"| one process, {cores} threads | {one[1]:.2f} | {one[2]:.2f} | {one[0]:.0f} | 1.00x |")
print(f"| {ranks} ranks x 1 thread (torchrun, gloo) | {dp[1]:.2f} | {dp[2]:.2f} | {dp[0]:.0f} | {dp[0] / one[0]:.2f}x |")
PYEOF
