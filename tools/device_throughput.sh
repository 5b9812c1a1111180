#!/usr/bin/env bash
# Throughput on the GPU host (issue 7): physics-only and whole-env benchmarks at 16 and 8 threads,
# then a short stage-1 training run for end-to-end env steps/s (collect + PPO update).
#   TRAIN_S=110 NUM_ENVS=4096 [SOURCE_PY=1] tools/device_throughput.sh
set -uo pipefail
: "${TRAIN_S:=110}" "${NUM_ENVS:=4096}" "${OUT:=out}"
export PYTHONUNBUFFERED=1
pip install -q --no-index --no-deps --target /tmp/site .carry/wheels/*.whl && export PYTHONPATH=/tmp/site
# SOURCE_PY=1: the checkout's Python package over the wheel's (a Python-only change needs no rebuild).
if [ -n "${SOURCE_PY:-}" ]; then cp -r python/stairdog/. /tmp/site/stairdog/; fi
mkdir -p "$OUT"; nvidia-smi -L; echo "cores: $(nproc)"
for t in 16 8; do .carry/bench sim --worlds "$NUM_ENVS" --threads $t --terrain stairs --steps 40 --warmup 10; done 2>&1 | tee "$OUT/bench_sim.txt"
.carry/bench env --envs "$NUM_ENVS" --threads 16 --steps 40 --terrain pyramid,spiral 2>&1 | tee "$OUT/bench_env.txt"
python -m stairdog.bench_learner --config configs/stage1_pyramid.toml --num-envs "$NUM_ENVS" --threads 16 \
  --device cuda --iterations 2 --variants "${LEARNER_VARIANTS:-all}" 2>&1 | tee "$OUT/bench_learner.md"
timeout -s INT "$TRAIN_S" python -m stairdog.train --config configs/stage1_pyramid.toml --num-envs "$NUM_ENVS" \
  --device cuda --run-name e2e --max-iterations 1000 > "$OUT/train.log" 2>&1
cp runs/e2e/metrics.csv "$OUT/" 2>/dev/null
python - "$OUT/metrics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = ["iteration", "perf/env_steps_per_s", "perf/collect_steps_per_s", "perf/collect_s", "perf/learn_s"]
print(" | ".join(keys))
for r in rows:
    print(" | ".join(r[k][:8] for k in keys))
PY
