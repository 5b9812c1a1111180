#!/usr/bin/env bash
# Rebuild runs/$RUN on this machine from the files a device_train.sh chunk returned (so the next
# chunk can carry it and resume), and copy the exported policy next to it.
#   tools/fetch_run.sh FILES_DIR RUN
set -euo pipefail
src=$1 run=$2
dst=runs/$run
mkdir -p "$dst/checkpoints"
for f in config.toml command.txt metrics.csv train.log; do
  [ -f "$src/$f" ] && cp -f "$src/$f" "$dst/$f"
done
cp -f "$src/$run.pt" "$dst/checkpoints/latest.pt"
[ -f "$src/$run.onnx" ] && cp -f "$src/$run.onnx" "$dst/$run.onnx"
for f in "$src"/bench_*.md; do [ -f "$f" ] && cp -f "$f" "$dst/"; done
echo "runs/$run: $(($(wc -l < "$dst/metrics.csv") - 1)) iterations"
