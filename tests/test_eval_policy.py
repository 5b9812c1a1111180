"""The Rust policy runner (tract, `stairdog._native.OnnxPolicy`) computes what the PyTorch policy
computes, on the ONNX file `python -m stairdog.export` writes from a freshly initialised
checkpoint; unusable files are ValueErrors that name them."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from eval_support import untrained_policy
from stairdog import export

native = pytest.importorskip("stairdog._native")


@pytest.fixture(scope="module")
def policy_file(tmp_path_factory):
    return untrained_policy(tmp_path_factory)


def observations(batch: int, seed: int) -> np.ndarray:
    """Random observations at the scales the env produces (velocities, joint angles, heights)."""
    rng = np.random.default_rng(seed)
    obs = rng.standard_normal((batch, 521)).astype(np.float32)
    obs[:, 80:] *= 0.3  # height grid, m
    obs[:, 6:9] = [0.0, 0.0, -1.0]  # projected gravity of a level base
    return obs


def test_rust_policy_equals_the_torch_policy(policy_file):
    _, _, torch_policy = export.load_policy(policy_file.parent.parent / "runs" / "untrained")
    rust = native.OnnxPolicy(str(policy_file))
    assert (rust.obs_dim, rust.action_dim) == (521, 12)
    for batch, seed in [(1, 0), (7, 1), (300, 2)]:
        obs = observations(batch, seed)
        got = rust.act(obs)
        with torch.no_grad():
            want = torch_policy(torch.from_numpy(obs)).numpy()
        assert got.shape == (batch, 12) and got.dtype == np.float32
        assert np.abs(want).max() > 1e-3  # an untrained actor still has non-trivial outputs
        assert np.abs(got - want).max() < 1e-4


def test_unusable_files_are_value_errors_naming_them(tmp_path, policy_file):
    with pytest.raises(ValueError, match="nope.onnx"):
        native.OnnxPolicy(str(tmp_path / "nope.onnx"))
    corrupt = tmp_path / "corrupt.onnx"
    corrupt.write_bytes(policy_file.read_bytes()[:5000])
    with pytest.raises(ValueError, match="corrupt.onnx"):
        native.OnnxPolicy(str(corrupt))
    rust = native.OnnxPolicy(str(policy_file))
    with pytest.raises(ValueError, match="shape"):
        rust.act(np.zeros((2, 520), dtype=np.float32))
    with pytest.raises(ValueError, match="float32"):
        rust.act(np.zeros((2, 521), dtype=np.float64))
