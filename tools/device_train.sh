#!/usr/bin/env bash
# One training chunk on the GPU host (see docs/training.md): install the carried wheels, train
# for a wall-clock budget (SIGINT at the end makes the trainer save and stop cleanly), export the
# policy and copy the run's files to $OUT.
#   BUDGET_S=500 CONFIG=configs/stage1_pyramid.toml RUN=stage1 NUM_ENVS=4096 [RESUME=1] [INIT=policy.pt] [SOURCE_PY=1] tools/device_train.sh
set -uo pipefail
: "${BUDGET_S:=500}" "${CONFIG:=configs/stage1_pyramid.toml}" "${RUN:=stage1}" "${NUM_ENVS:=4096}" "${OUT:=out}"
export PYTHONUNBUFFERED=1
if [ -d .carry/wheels ]; then
  pip install -q --no-index --no-deps --target /tmp/site .carry/wheels/*.whl && export PYTHONPATH=/tmp/site
  # SOURCE_PY=1: the checkout's Python package over the wheel's (a Python-only change needs no rebuild).
  if [ -n "${SOURCE_PY:-}" ]; then cp -r python/stairdog/. /tmp/site/stairdog/; fi
fi
nvidia-smi -L 2>/dev/null; echo "cores: $(nproc)"
python -c "import torch, rsl_rl, stairdog; print('torch', torch.__version__, 'cuda', torch.cuda.is_available())" || exit 1
mkdir -p "$OUT"
if [ -x .carry/bench ] && [ -n "${BENCH:-}" ]; then
  .carry/bench sim --worlds 4096 --threads "$(nproc)" --terrain stairs --steps 50 | tee "$OUT/bench_sim.md"
  .carry/bench env --envs 4096 --threads "$(nproc)" --steps 50 --terrain pyramid,spiral | tee "$OUT/bench_env.md"
fi
args=(--config "$CONFIG" --num-envs "$NUM_ENVS" --device "${DEVICE:-cuda}" --run-name "$RUN" --max-iterations "${MAX_ITERS:-100000}")
if [ -n "${INIT:-}" ]; then args+=(--init-from "$INIT"); fi
if [ -n "${RESUME:-}" ]; then args=(--resume "runs/$RUN" --num-envs "$NUM_ENVS" --device "${DEVICE:-cuda}" --max-iterations "${MAX_ITERS:-100000}"); fi
timeout -s INT "$BUDGET_S" python -m stairdog.train "${args[@]}" 2>&1 | tr '\r' '\n' | grep -v '^\s*$' | awk 'NR % 10 == 1' | tee "$OUT/train.log"
python -m stairdog.export "runs/$RUN" --out "$OUT/$RUN.onnx" 2>&1 | tail -3
cp "runs/$RUN/metrics.csv" "runs/$RUN/config.toml" "runs/$RUN/command.txt" "$OUT/" 2>/dev/null
cp "runs/$RUN/checkpoints/latest.pt" "$OUT/$RUN.pt"
python - "$OUT/metrics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = [k for k in ("iteration", "env_steps", "perf/env_steps_per_s", "curriculum/mean_level", "episode/success", "episode/length_s", "reward/mean") if k in rows[0]]
print(" | ".join(keys))
for r in rows[:: max(1, len(rows) // 15)] + rows[-1:]:
    print(" | ".join(r[k][:8] for k in keys))
PY
ls -la "$OUT"
