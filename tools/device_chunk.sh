#!/usr/bin/env bash
# One chunk of several campaign runs side by side on the GPU host (docs/training.md, "Runs"),
# carried in .gpu/ (ignored by git): .gpu/native.so.xz (python/stairdog/_native.abi3.so, xz'd: the
# host has no Rust), .gpu/whl/*.whl (pure-Python packages the host lacks) and .gpu/runs/<name>/
# (config.toml, metrics.csv, command.txt, checkpoints/latest.pt). Each run continues with
# NUM_ENVS envs on THREADS cores and the GPU for TRAIN_S seconds, then SIGINT (the trainer saves);
# its latest.pt and metrics.csv come back in $OUT/<name>/ (two files a run: at most four runs fit
# the eight files a call brings back).
#   TRAIN_S=500 NUM_ENVS=512 THREADS=5 tools/device_chunk.sh
set -uo pipefail
: "${TRAIN_S:=500}" "${NUM_ENVS:=512}" "${THREADS:=5}" "${DEVICE:=cuda}" "${OUT:=out}" "${CARRY:=.gpu}"
export PYTHONUNBUFFERED=1
mkdir -p "$OUT"
if [ -f "$CARRY/native.so.xz" ]; then
  # A new file renamed into place: a process that has the old one mapped keeps it.
  xz -dc "$CARRY/native.so.xz" > python/stairdog/._native.tmp && mv -f python/stairdog/._native.tmp python/stairdog/_native.abi3.so || exit 1
fi
if compgen -G "$CARRY/whl/*.whl" > /dev/null; then
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site "$CARRY"/whl/*.whl || exit 1
  export PYTHONPATH="$PWD/python:/tmp/site"
else
  export PYTHONPATH="$PWD/python"
fi
nvidia-smi -L 2>/dev/null; echo "cores: $(nproc)"
python3 -c "import torch, rsl_rl, stairdog._native; print('torch', torch.__version__, 'cuda', torch.cuda.is_available())" || exit 1
pids=()
for run in "$CARRY"/runs/*/; do
  name=$(basename "$run")
  timeout -s INT --kill-after=60 "$TRAIN_S" python3 -m stairdog.train --resume "$run" --num-envs "$NUM_ENVS" \
    --threads "$THREADS" --device "$DEVICE" --max-iterations 1000000000 2>&1 \
    | tr '\r' '\n' | grep -v '^\s*$' | awk 'NR % 10 == 1' > "/tmp/$name.train.log" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
for run in "$CARRY"/runs/*/; do
  name=$(basename "$run")
  mkdir -p "$OUT/$name"
  cp "$run/checkpoints/latest.pt" "$run/metrics.csv" "$OUT/$name/" 2>/dev/null
  echo "== $name"; head -3 "/tmp/$name.train.log"; tail -2 "/tmp/$name.train.log"
  python3 - "$run/metrics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = [k for k in ("iteration", "env_steps", "perf/env_steps_per_s", "perf/collect_s", "perf/learn_s", "curriculum/mean_level", "episode/success") if k in rows[0]]
print(" | ".join(keys))
for r in rows[-6:]:
    print(" | ".join(r.get(k, "")[:8] for k in keys))
PY
done
