"""The CUDA path: pinned host buffers with non-blocking uploads, training on the GPU, and
checkpoints that load on CPU. Skipped where no GPU is visible (CI has none)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from conftest import STAGE1, write_config
from fake_env import FakeVecEnv, ScriptedEnv
from stairdog import export, train
from stairdog.envs import HEIGHT_MAP, PROPRIO, RslEnvAdapter
from stairdog.runs import load_checkpoint

pytestmark = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU")


def test_adapter_uploads_from_pinned_buffers_and_keeps_the_previous_obs():
    a = RslEnvAdapter(ScriptedEnv(str(STAGE1), 256, seed=0), device="cuda")
    assert a._slots[0].h_obs.is_pinned() and a._h_actions.is_pinned()
    prev = None
    for i in range(20):
        obs, rew, dones, extras = a.step(torch.full((256, 12), 0.01 * i, device="cuda"))
        assert obs[PROPRIO].is_cuda and rew.is_cuda and dones.is_cuda and extras["time_outs"].is_cuda
        flat = a.env.last_obs
        assert np.array_equal(obs[PROPRIO].cpu().numpy(), flat[:, :80])
        assert np.array_equal(obs[HEIGHT_MAP].cpu().numpy().reshape(256, -1), flat[:, 80:])
        if prev is not None:
            assert torch.equal(prev[0][PROPRIO], prev[1])  # not overwritten by this step's upload
        prev = (obs, obs[PROPRIO].clone())
        assert np.allclose(a.env.seen_actions[-1], 0.01 * i)


def test_train_on_cuda_resume_and_export(tmp_path):
    cfg = write_config(tmp_path, ppo={"obs_normalization": True}, runner={"device": "cuda", "num_envs": 64})
    make = lambda c, n, seed=0, threads=0: FakeVecEnv(c, n, seed=seed)  # noqa: E731
    assert train.main(["--config", str(cfg), "--run-name", "g"], make_env=make) == 0
    run = tmp_path / "runs" / "g"
    _, ckpt = load_checkpoint(run)  # onto the CPU
    assert ckpt["iteration"] == 2 and all(not v.is_cuda for v in ckpt["actor_state_dict"].values())
    assert train.main(["--resume", str(run), "--max-iterations", "3"], make_env=make) == 0
    assert load_checkpoint(run)[1]["iteration"] == 3
    meta = export.export_onnx(run, tmp_path / "g.onnx")
    assert meta["verify_max_abs_diff"] < 1e-5
