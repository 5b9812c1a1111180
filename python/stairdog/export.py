"""`python -m stairdog.export RUN_OR_CHECKPOINT --out policies/<name>.onnx`: the actor as ONNX.

The graph has one input `obs` `[batch, obs_dim]` float32 (the env's flat observation, batch
dynamic) and one output `actions` `[batch, action_dim]`: the deterministic (mean) action, with
the observation normaliser, if the run used one, inside the graph. Beside it, `<name>.json`
records what a consumer needs to feed and read it (observation layout, action scale, default
pose, joint names, control step) and where it came from (checkpoint, iteration, env steps,
resolved config). The same JSON is stored in the ONNX file's metadata under `stairdog_policy`.

Exit codes: 0 written (and, unless --no-verify, onnxruntime agrees with torch); 1 the check
failed; 2 the checkpoint could not be used.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import json
import logging
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch

from stairdog.config import PpoCfg
from stairdog.models import FlatObsPolicy, build_actor
from stairdog.runs import CheckpointError, atomic_write_bytes, atomic_write_text, load_checkpoint

OPSET = 18
"""ONNX opset of the exported graph."""
POLICY_FORMAT = "stairdog-policy/1"
"""Value of the sidecar's `format` key."""
METADATA_KEY = "stairdog_policy"
"""ONNX metadata_props key holding the sidecar JSON."""
VERIFY_TOLERANCE = 1e-5
"""Largest |onnxruntime - torch| accepted by the export's self-check."""


def load_actor(source: str | Path) -> tuple[Path, dict[str, Any], Any]:
    """The checkpoint's training-time actor (rsl_rl's model, with its action distribution), in
    eval mode on CPU."""
    path, payload = load_checkpoint(source, map_location="cpu")
    known = {f.name for f in dataclasses.fields(PpoCfg)}
    ppo = PpoCfg(**{k: v for k, v in payload["ppo"].items() if k in known})
    facts = payload["env"]
    shape = tuple(facts["height_map_shape"])
    try:
        actor = build_actor(ppo, facts["proprio_dim"], shape, facts["action_dim"])  # type: ignore[arg-type]
        actor.load_state_dict(payload["actor_state_dict"])
    except (RuntimeError, ValueError) as e:
        raise CheckpointError(f"{path}: the actor cannot be rebuilt from its [ppo] table: {e}") from e
    return path, payload, actor.eval()


def load_policy(source: str | Path) -> tuple[Path, dict[str, Any], FlatObsPolicy]:
    """The checkpoint's deterministic actor over flat observations, in eval mode on CPU."""
    path, payload, actor = load_actor(source)
    facts = payload["env"]
    return path, payload, FlatObsPolicy(actor, facts["proprio_dim"], tuple(facts["height_map_shape"])).eval()  # type: ignore[arg-type]


def sidecar(path: Path, payload: dict[str, Any], onnx_name: str) -> dict[str, Any]:
    """The policy's description (written as JSON beside the ONNX file and into its metadata)."""
    facts = payload["env"]
    return {
        "format": POLICY_FORMAT,
        "onnx": onnx_name,
        "input": {"name": "obs", "shape": ["batch", facts["obs_dim"]], "dtype": "float32"},
        "output": {"name": "actions", "shape": ["batch", facts["action_dim"]], "dtype": "float32"},
        "obs_layout": [{"name": n, "offset": o, "size": s} for n, o, s in facts["obs_layout"]],
        "obs_dim": facts["obs_dim"],
        "proprio_dim": facts["proprio_dim"],
        "height_map_shape": facts["height_map_shape"],
        "action_dim": facts["action_dim"],
        "action_scale": facts["action_scale"],
        "default_joint_pos": facts["default_joint_pos"],
        "joint_names": facts["joint_names"],
        "step_dt": facts["step_dt"],
        "obs_normalization_in_graph": bool(payload["ppo"].get("obs_normalization", False)),
        "source_checkpoint": str(path),
        "iteration": int(payload["iteration"]),
        "env_steps": int(payload["env_steps"]),
        "opset": OPSET,
        "config_toml": payload.get("config_toml", ""),
    }


def export_onnx(source: str | Path, out: str | Path, verify: bool = True) -> dict[str, Any]:
    """Write `out` (.onnx) and its sidecar `.json`; returns the sidecar dict (with `verify_max_abs_diff`
    when checked)."""
    out = Path(out)
    path, payload, policy = load_policy(source)
    return write_onnx(policy, sidecar(path, payload, out.name), out, verify)


def module_card(facts: dict[str, Any], onnx_name: str, source: str) -> dict[str, Any]:
    """The card of a policy that is a torch module over the env's flat observations rather than
    a checkpoint (`facts` as `runner.env_facts` gives them): no training config, iteration 0."""
    payload = {
        "env": facts,
        "ppo": {"obs_normalization": False},
        "iteration": 0,
        "env_steps": 0,
        "config_toml": "",
    }
    return sidecar(Path(source), payload, onnx_name)


def write_onnx(policy: torch.nn.Module, meta: dict[str, Any], out: str | Path, verify: bool = True) -> dict[str, Any]:
    """Export `policy` (flat observations `[batch, obs_dim]` -> actions `[batch, action_dim]`) to
    `out` with the card `meta` beside it and in its metadata; returns `meta`."""
    import onnx

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    dummy = torch.zeros(4, meta["obs_dim"])
    try:
        with torch.no_grad():
            got = policy(dummy)
    except RuntimeError as e:
        raise ValueError(f"the policy cannot take observations [batch, {meta['obs_dim']}]: {e}") from None
    if not isinstance(got, torch.Tensor) or tuple(got.shape) != (4, meta["action_dim"]):
        shape = tuple(got.shape) if isinstance(got, torch.Tensor) else type(got).__name__
        raise ValueError(
            f"the policy maps observations [batch, {meta['obs_dim']}] to {shape}; expected actions "
            f"[batch, {meta['action_dim']}] (one tensor)"
        )
    tmp = out.with_name(f".{out.name}.export-tmp")
    log = io.StringIO()
    try:
        # The exporter narrates each pass on stdout and warns about optional packages (torchvision)
        # and its own deprecations; keep all that out of the way unless something fails.
        quiet = logging.getLogger("torch.onnx._internal.exporter._registration")
        with contextlib.redirect_stdout(log), warnings.catch_warnings(), _level(quiet, logging.ERROR):
            warnings.simplefilter("ignore", FutureWarning)
            torch.onnx.export(
                policy,
                (dummy,),
                str(tmp),
                input_names=["obs"],
                output_names=["actions"],
                opset_version=OPSET,
                dynamo=True,
                dynamic_shapes={"obs": {0: torch.export.Dim("batch")}},
                external_data=False,
            )
        model = onnx.load(str(tmp))
    except Exception:
        sys.stderr.write(log.getvalue())
        raise
    finally:
        tmp.unlink(missing_ok=True)
    text = json.dumps(meta, indent=2)
    entry = model.metadata_props.add()
    entry.key, entry.value = METADATA_KEY, text
    onnx.checker.check_model(model)
    atomic_write_bytes(out, model.SerializeToString())
    atomic_write_text(out.with_suffix(".json"), text + "\n")
    if verify:
        meta["verify_max_abs_diff"] = max_abs_diff(out, policy, meta["obs_dim"])
    return meta


@contextlib.contextmanager
def _level(logger: logging.Logger, level: int):
    old = logger.level
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.setLevel(old)


def max_abs_diff(onnx_path: Path, policy: torch.nn.Module, obs_dim: int, batch: int = 64, seed: int = 0) -> float:
    """Largest |onnxruntime - torch| over a batch of random observations."""
    import onnxruntime as ort

    rng = np.random.default_rng(seed)
    obs = rng.standard_normal((batch, obs_dim), dtype=np.float32)
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    got = session.run(["actions"], {"obs": obs})[0]
    with torch.no_grad():
        want = policy(torch.from_numpy(obs)).numpy()
    return float(np.abs(got - want).max())


def main(argv: list[str] | None = None) -> int:
    """Run the command; returns the exit code."""
    p = argparse.ArgumentParser(prog="python -m stairdog.export", description=__doc__.split("\n")[0])
    p.add_argument("source", metavar="RUN_OR_CHECKPOINT", help="a run folder (its latest.pt) or a checkpoint file")
    p.add_argument("--out", help="output .onnx (default: policies/<run name>.onnx)")
    p.add_argument("--no-verify", action="store_true", help="skip the onnxruntime-vs-torch check")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        out = args.out
        if out is None:
            _, payload = load_checkpoint(args.source)
            out = Path("policies") / f"{payload['runner'].get('run_name') or 'policy'}.onnx"
        meta = export_onnx(args.source, out, verify=not args.no_verify)
    except CheckpointError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {out} and {Path(out).with_suffix('.json')} (iteration {meta['iteration']}, {meta['env_steps']} env steps)")
    if "verify_max_abs_diff" in meta:
        diff = meta["verify_max_abs_diff"]
        print(f"onnxruntime vs torch: max |diff| = {diff:.2e}")
        if not diff < VERIFY_TOLERANCE:
            print(f"error: exported graph disagrees with torch (tolerance {VERIFY_TOLERANCE})", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
