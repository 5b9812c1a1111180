#!/usr/bin/env bash
# Rebuild results/ from the policies in policies/ (issue 6): the full protocol (300 episodes x 6
# test levels x 3 stair types, one MCAP recording per cell), the stage comparison at level 3, the
# paper's figures and one trajectory plot. Run from the repository root with the package installed
# (`pip install -e '.[train]'`, or the venv of scripts/test):
#   tools/make_results.sh            # everything (the full protocol: 6 min on 2 cores with the interim policy)
#   EPISODES=20 tools/make_results.sh   # a quick look with fewer episodes per cell
#   EVAL=target/release/eval tools/make_results.sh   # an eval binary already built: no cargo step
set -euo pipefail
: "${EPISODES:=300}" "${OUT:=results}" "${RECORD:=1}" "${PY:=python}" "${EVAL:=}"
if [ -z "$EVAL" ]; then
  cargo build --release --locked --bin eval
  EVAL=target/release/eval
fi
[ -x "$EVAL" ] || { echo "no eval binary at $EVAL" >&2; exit 2; }
mkdir -p "$OUT/eval" "$OUT/stages"
"$EVAL" --episodes "$EPISODES" --record "$RECORD" --out "$OUT/eval" --quiet | tee "$OUT/eval/table.md"
"$EVAL" --compare-stages --episodes "$EPISODES" --record 0 --out "$OUT/stages" --quiet | tee "$OUT/stages/table.md"
"$PY" -m stairdog.analysis "$OUT/eval" --out "$OUT/figures"
"$PY" -m stairdog.analysis "$OUT/stages" --out "$OUT/figures"
if [ -f "$OUT/eval/mcap/straight_L3.mcap" ]; then
  "$PY" -m stairdog.analysis.replay "$OUT/eval/mcap/straight_L3.mcap" --out "$OUT/figures/trajectory_straight_L3.png"
fi
du -sh "$OUT"/*
