"""tools/flipped_turns.py: the eval `--set` with every test turn sense flipped."""

from __future__ import annotations

import importlib.util
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_flipped_turns_swap_left_and_right_and_keep_the_rest(tmp_path):
    spec = importlib.util.spec_from_file_location("flipped_turns", ROOT / "tools" / "flipped_turns.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = ('[[terrain.lshaped.test]]\nriser_m = 0.04\nfirst_steps = 5\nturn = "left"\n'
            '[[terrain.lshaped.test]]\nriser_m = 0.06\nfirst_steps = 4\nturn = "right"\n')
    out = mod.flipped_set(text, "lshaped")
    assert out == 'terrain.lshaped.test=[{riser_m=0.04,first_steps=5,turn="right"},{riser_m=0.06,first_steps=4,turn="left"}]'
    assert tomllib.loads("x = " + out.split("=", 1)[1])["x"][1]["turn"] == "left"
    with pytest.raises(ValueError, match="no turn sense"):
        mod.flipped_set('[[terrain.straight.test]]\nriser_m = 0.04\n', "straight")
