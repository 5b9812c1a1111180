"""`python -m stairdog.export`: the ONNX actor matches the torch policy (normaliser baked in, batch
dynamic), and the sidecar JSON / ONNX metadata describe it."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch
from tensordict import TensorDict

from conftest import write_config
from stairdog import export, train
from stairdog.config import load_config
from stairdog.envs import HEIGHT_MAP, PROPRIO
from stairdog.runner import Trainer
from stairdog.runs import load_checkpoint


@pytest.fixture(scope="module")
def trained(tmp_path_factory, make_env):
    """A 2-iteration run with observation normalisation, and its export."""
    root = tmp_path_factory.mktemp("export")
    cfg = write_config(root, ppo={"obs_normalization": True})
    assert train.main(["--config", str(cfg), "--run-name", "p"], make_env=make_env) == 0
    run = root / "runs" / "p"
    out = root / "policies" / "p.onnx"
    assert export.main([str(run), "--out", str(out)]) == 0
    return cfg, run, out


def torch_actor(cfg, run, make_env):
    """The training-time actor (rsl_rl CNNModel fed TensorDict groups), loaded from the run."""
    c = load_config(cfg)
    # The export is the float32 graph; on a CPU with native bfloat16, `encoder_bf16 = "auto"`
    # would run the training actor's encoder in bfloat16 (actions ~1e-4 apart), so it is off here.
    ppo = dataclasses.replace(c.ppo, encoder_bf16="off")
    trainer = Trainer(make_env(str(cfg), 4), ppo, c.runner, "cpu")
    trainer.resume(*load_checkpoint(run))
    actor = trainer.alg.actor.eval()
    return actor


def test_onnx_matches_the_training_actor(trained, make_env):
    cfg, run, out = trained
    actor = torch_actor(cfg, run, make_env)
    # The normaliser learnt something, so agreement below shows it is inside the graph.
    assert actor.obs_normalization and actor.obs_normalizer.count > 0
    assert not torch.allclose(actor.obs_normalizer.mean, torch.zeros(80))
    session = ort.InferenceSession(str(out), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(1)
    for batch in (1, 33):  # the batch dimension is dynamic
        obs = rng.standard_normal((batch, 521), dtype=np.float32)
        got = session.run(["actions"], {"obs": obs})[0]
        t = torch.from_numpy(obs)
        groups = TensorDict({PROPRIO: t[:, :80], HEIGHT_MAP: t[:, 80:].reshape(batch, 1, 21, 21)}, batch_size=[batch])
        with torch.no_grad():
            want = actor(groups).numpy()  # deterministic: the mean action
        assert got.shape == (batch, 12)
        assert np.abs(got - want).max() < 1e-5
        assert np.abs(want).max() > 1e-3  # not a trivially zero policy


def test_graph_has_one_dynamic_obs_input_and_one_actions_output(trained):
    _, _, out = trained
    model = onnx.load(str(out))
    onnx.checker.check_model(model)
    assert [i.name for i in model.graph.input] == ["obs"]
    assert [o.name for o in model.graph.output] == ["actions"]
    dims = model.graph.input[0].type.tensor_type.shape.dim
    assert dims[0].dim_param and dims[1].dim_value == 521
    assert model.graph.input[0].type.tensor_type.elem_type == onnx.TensorProto.FLOAT
    assert max(o.version for o in model.opset_import if o.domain in ("", "ai.onnx")) >= 17


def test_sidecar_and_metadata_describe_the_policy(trained, make_env):
    _, run, out = trained
    side = json.loads(out.with_suffix(".json").read_text())
    meta = {p.key: p.value for p in onnx.load(str(out)).metadata_props}
    assert json.loads(meta[export.METADATA_KEY]) == side
    env = make_env(str(run / "config.toml"), 1)
    assert [(s["name"], s["offset"], s["size"]) for s in side["obs_layout"]] == [tuple(x) for x in env.obs_layout]
    assert side["obs_dim"] == 521 and side["action_dim"] == 12 and side["proprio_dim"] == 80
    assert side["action_scale"] == env.action_scale
    assert side["default_joint_pos"] == pytest.approx(np.asarray(env.default_joint_pos).tolist())
    assert side["joint_names"] == env.joint_names and side["step_dt"] == env.step_dt
    assert side["iteration"] == 2 and side["env_steps"] == 2 * 16 * 24
    assert side["source_checkpoint"] == str(run / "checkpoints" / "latest.pt")
    assert "[ppo]" in side["config_toml"] and side["obs_normalization_in_graph"] is True


def test_export_of_a_broken_checkpoint_names_it(tmp_path, capsys):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"\x00" * 64)
    assert export.main([str(bad), "--out", str(tmp_path / "x.onnx")]) == 2
    assert str(bad) in capsys.readouterr().err
    assert not (tmp_path / "x.onnx").exists()
