#!/usr/bin/env bash
# Stage up to four campaign runs in the git-ignored .gpu/ for one `tools/device_chunk.sh` call on
# the GPU host (docs/training.md, "Runs"), without stopping their trainers: each run's config.toml,
# metrics.csv, command.txt and checkpoints/latest.pt, the native module xz'd (remade when the
# built one is newer) and the wheels the host lacks (.gpu/whl/, downloaded once). Then prints what
# the call carries, which must stay under 64 MiB with policies/ moved aside.
#   tools/gpu_stage.sh RUN [RUN ...]      (RUN: a folder name under runs/)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] && [ $# -le 4 ] || { echo "usage: tools/gpu_stage.sh RUN [RUN ...] (one to four runs under runs/)" >&2; exit 2; }
PY=${PYTHON:-.venv/bin/python}
for run in "$@"; do
  for f in config.toml metrics.csv command.txt checkpoints/latest.pt; do
    [ -f "runs/$run/$f" ] || { echo "runs/$run/$f not found" >&2; exit 2; }
  done
done
mkdir -p .gpu/runs .gpu/whl
so=python/stairdog/_native.abi3.so
if [ ! -f .gpu/native.so.xz ] || [ "$so" -nt .gpu/native.so.xz ]; then
  xz -6 -c "$so" > .gpu/native.so.xz.tmp && mv .gpu/native.so.xz.tmp .gpu/native.so.xz
fi
if ! compgen -G ".gpu/whl/rsl_rl_lib-*.whl" > /dev/null; then
  "$PY" -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp \
    --platform manylinux_2_17_x86_64 -d .gpu/whl rsl-rl-lib==5.5.1 tensordict==0.15.7 pyvers gitpython gitdb smmap
fi
rm -rf .gpu/runs/*
for run in "$@"; do
  mkdir -p ".gpu/runs/$run/checkpoints"
  cp "runs/$run/config.toml" "runs/$run/command.txt" ".gpu/runs/$run/"
  # latest.pt before metrics.csv: the rows then reach at least its iteration (the host drops the rest).
  cp "runs/$run/checkpoints/latest.pt" ".gpu/runs/$run/checkpoints/latest.pt.tmp"
  mv ".gpu/runs/$run/checkpoints/latest.pt.tmp" ".gpu/runs/$run/checkpoints/latest.pt"
  cp "runs/$run/metrics.csv" ".gpu/runs/$run/"
  "$PY" -c "import sys; from stairdog.runs import load_checkpoint; print(sys.argv[1], 'iteration', load_checkpoint(sys.argv[2])[1]['iteration'])" \
    "$run" ".gpu/runs/$run/checkpoints/latest.pt"
done
gpu=$(du -sb .gpu | cut -f1)
tracked=$(git ls-files -z | grep -zv '^policies/' | xargs -0 du -cb 2>/dev/null | tail -1 | cut -f1)
echo "carry: .gpu $((gpu / 1048576)) MiB + tracked files outside policies/ $((tracked / 1048576)) MiB (limit 64 MiB; move policies/ aside for the call)"
