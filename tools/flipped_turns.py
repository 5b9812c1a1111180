"""The `--set` that gives `eval` a stair type's test levels with every turn sense flipped.

    python tools/flipped_turns.py policies/stage2_lshaped.json lshaped
    target/release/eval --policy policies/stage2_lshaped.onnx --terrain lshaped --levels 1-4 \
        --set "$(python tools/flipped_turns.py policies/stage2_lshaped.json lshaped)"

The test levels alternate left and right turns, so a level's success mixes its riser with its
sense; the same stairs turned the other way tell the two apart (docs/training.md, Log,
twenty-second session). Reads the test rows from the policy card's training config
(`config_toml`), swaps `left` and `right` (a `random` turn stays random) and prints
`terrain.<type>.test=[...]` as one TOML inline array.
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path

from stairdog.config import _toml_value

FLIP = {"left": "right", "right": "left"}


def flipped_set(config_toml: str, terrain: str) -> str:
    """`terrain.<terrain>.test=[...]` with every row's turn flipped."""
    doc = tomllib.loads(config_toml)
    rows = doc.get("terrain", {}).get(terrain, {}).get("test")
    if not rows:
        raise ValueError(f"the config has no [[terrain.{terrain}.test]] rows")
    if not any("turn" in r for r in rows):
        raise ValueError(f"terrain {terrain!r} has no turn sense in its test rows")
    out = []
    for r in rows:
        r = dict(r)
        if "turn" in r:
            r["turn"] = FLIP.get(r["turn"], r["turn"])
        out.append("{" + ",".join(f"{k}={_toml_value(v)}" for k, v in r.items()) + "}")
    return f"terrain.{terrain}.test=[" + ",".join(out) + "]"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("card", type=Path, help="a policy card (policies/<name>.json) with config_toml")
    ap.add_argument("terrain", choices=["lshaped", "spiral"])
    args = ap.parse_args(argv)
    try:
        card = json.loads(args.card.read_text())
        print(flipped_set(card["config_toml"], args.terrain))
    except (OSError, KeyError, ValueError, TypeError) as e:
        print(f"error: {args.card}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
