"""tools/noisy_policy.py: the exported stochastic policy is the mean action plus the learned std
times standard-normal noise that changes with the observation."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import onnxruntime as ort

from stairdog.export import export_onnx
from stairdog.runs import load_checkpoint

ROOT = Path(__file__).resolve().parents[1]
CKPT = ROOT / "policies" / "stage2_spiral.pt"


def _tool():
    spec = importlib.util.spec_from_file_location("noisy_policy", ROOT / "tools" / "noisy_policy.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_noisy_export_is_the_mean_action_plus_unit_gaussian_noise_times_the_learned_std(tmp_path):
    card = _tool().export_noisy(CKPT, tmp_path / "noisy.onnx", scale=1.0)
    export_onnx(CKPT, tmp_path / "mean.onnx", verify=False)
    noisy = ort.InferenceSession(str(tmp_path / "noisy.onnx"), providers=["CPUExecutionProvider"])
    mean = ort.InferenceSession(str(tmp_path / "mean.onnx"), providers=["CPUExecutionProvider"])
    std = load_checkpoint(CKPT)[1]["actor_state_dict"]["distribution.std_param"].numpy()
    obs = np.random.default_rng(0).standard_normal((2048, card["obs_dim"]), dtype=np.float32)
    z = (noisy.run(["actions"], {"obs": obs})[0] - mean.run(["actions"], {"obs": obs})[0]) / std
    assert z.shape == (2048, 12)
    assert abs(float(z.mean())) < 0.05 and abs(float(z.std()) - 1.0) < 0.05
    assert np.all(np.abs(z.mean(axis=0)) < 0.15)  # every joint, not only on average
    # A function of the observation: the same observation gives the same draw, a nudged one another.
    again = noisy.run(["actions"], {"obs": obs[:4]})[0]
    nudged = noisy.run(["actions"], {"obs": obs[:4] + 1e-3})[0]
    assert np.allclose(again, noisy.run(["actions"], {"obs": obs[:4]})[0])
    assert np.abs(again - nudged).max() > 0.1
    # The card is the checkpoint's, so `eval` runs it under the policy's own training config.
    assert card["config_toml"] and card["iteration"] == load_checkpoint(CKPT)[1]["iteration"]


def test_scale_zero_gives_the_mean_action(tmp_path):
    _tool().export_noisy(CKPT, tmp_path / "zero.onnx", scale=0.0)
    export_onnx(CKPT, tmp_path / "mean.onnx", verify=False)
    obs = np.random.default_rng(1).standard_normal((8, 521), dtype=np.float32)
    got = ort.InferenceSession(str(tmp_path / "zero.onnx"), providers=["CPUExecutionProvider"]).run(["actions"], {"obs": obs})[0]
    want = ort.InferenceSession(str(tmp_path / "mean.onnx"), providers=["CPUExecutionProvider"]).run(["actions"], {"obs": obs})[0]
    assert np.abs(got - want).max() < 1e-5


def test_on_an_envs_own_observations_the_noise_is_unit_gaussian_and_new_at_every_step(tmp_path):
    """What the diagnostic rests on: on the observations `eval` feeds it (not random vectors),
    the draw has mean ~0 and std ~1 and is not the same from one control step to the next."""
    from stairdog import VecEnv

    _tool().export_noisy(CKPT, tmp_path / "noisy.onnx")
    export_onnx(CKPT, tmp_path / "mean.onnx", verify=False)
    config = tmp_path / "env.toml"
    config.write_text(load_checkpoint(CKPT)[1]["config_toml"])
    noisy = ort.InferenceSession(str(tmp_path / "noisy.onnx"), providers=["CPUExecutionProvider"])
    mean = ort.InferenceSession(str(tmp_path / "mean.onnx"), providers=["CPUExecutionProvider"])
    std = load_checkpoint(CKPT)[1]["actor_state_dict"]["distribution.std_param"].numpy()
    env = VecEnv(str(config), 16, seed=0, threads=1)
    obs = env.reset()
    draws = []
    for _ in range(40):
        act = noisy.run(["actions"], {"obs": obs})[0]
        draws.append((act - mean.run(["actions"], {"obs": obs})[0]) / std)
        obs = env.step(act.astype(np.float32))[0]
    z = np.stack(draws)  # [step, env, joint]
    assert abs(float(z.mean())) < 0.1 and abs(float(z.std()) - 1.0) < 0.1
    lag1 = np.corrcoef(z[:-1].ravel(), z[1:].ravel())[0, 1]
    assert abs(lag1) < 0.2, f"draws of consecutive steps correlate ({lag1:.2f})"
