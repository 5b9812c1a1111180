"""The learner's part of a config file: the `[ppo]` and `[runner]` tables.

One TOML file configures a whole run. The Rust environment reads every table except `[ppo]` and
`[runner]` (it accepts and ignores exactly those two); this module types only those two. A file
may start with `base = "other.toml"` (relative to the file naming it): the Rust loader resolves
the chain, checks it for cycles and deep-merges it (`stairdog._native.config_chain`, one call
that returns each file's own tables and the merged document), so a file means the same thing to
both sides; this module checks each file's learner tables on their own first, so that an unknown
key or a wrongly typed value is an error naming the file that holds it and the key.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

LEARNER_TABLES = ("ppo", "runner")
"""The top-level tables this module owns; the Rust env ignores exactly these."""


class ConfigError(ValueError):
    """A config file could not be read or holds an unknown key or a wrongly typed value."""


@dataclass
class PpoCfg:
    """`[ppo]`: the PPO algorithm and the actor-critic networks.

    Algorithm defaults follow Isaac Lab's Unitree Go2 rough-terrain PPO config; network sizes follow
    the paper (shared CNN encoder giving 128 terrain features, MLPs of 128-128-64).
    """

    num_learning_epochs: int = 5
    """Passes over each rollout per update."""
    num_mini_batches: int = 4
    """Mini-batches per epoch (rollout size `num_envs * num_steps_per_env` is split evenly)."""
    clip_param: float = 0.2
    """PPO ratio clip epsilon (also clips the value update when `use_clipped_value_loss`)."""
    gamma: float = 0.99
    """Discount per control step."""
    lam: float = 0.95
    """GAE lambda."""
    value_loss_coef: float = 1.0
    """Weight of the value loss in the total loss."""
    entropy_coef: float = 0.01
    """Weight of the entropy bonus."""
    learning_rate: float = 1.0e-3
    """Initial Adam learning rate; with `schedule = "adaptive"` it is then adapted to `desired_kl`."""
    schedule: str = "adaptive"
    """`"adaptive"` (KL-driven learning rate) or `"fixed"`."""
    desired_kl: float = 0.01
    """Target KL divergence per mini-batch for the adaptive schedule."""
    max_grad_norm: float = 1.0
    """Gradient-norm clip (applied to the actor's and the critic's parameters)."""
    use_clipped_value_loss: bool = True
    """Clip the value update around the rollout's values."""
    normalize_advantage_per_mini_batch: bool = False
    """Normalise advantages per mini-batch instead of once over the rollout."""
    optimizer: str = "adam"
    """Optimizer name as rsl_rl resolves it: adam, adamw, sgd, rmsprop."""
    actor_hidden_dims: list[int] = field(default_factory=lambda: [128, 128, 64])
    """Hidden layer widths of the actor MLP (input: 80 proprioceptive values + CNN features)."""
    critic_hidden_dims: list[int] = field(default_factory=lambda: [128, 128, 64])
    """Hidden layer widths of the critic MLP (own weights; same inputs as the actor)."""
    activation: str = "elu"
    """Activation of the CNN and MLPs (rsl_rl names: elu, relu, tanh, ...)."""
    init_noise_std: float = 1.0
    """Initial standard deviation of the Gaussian action noise (in action units, before action_scale)."""
    noise_std_type: str = "scalar"
    """How the learnt std is parameterised: `"scalar"` or `"log"`."""
    encoder_bf16: str = "auto"
    """Run the height-map encoder under CPU bfloat16 autocast: "auto" (on CPUs with native
    bfloat16, AMX or AVX-512 BF16; off elsewhere and on CUDA), "on" or "off". Weights, losses,
    advantages and the optimizer stay float32."""
    obs_normalization: bool = False
    """Running mean/std normalisation of the 80 proprioceptive inputs (baked into the ONNX export)."""
    share_cnn_encoder: bool = True
    """Actor and critic share one height-map CNN encoder, as in the paper."""
    cnn_output_channels: list[int] = field(default_factory=lambda: [16, 32, 32])
    """Output channels of each conv layer of the height-map encoder."""
    cnn_kernel_sizes: list[int] = field(default_factory=lambda: [5, 3, 3])
    """Kernel size of each conv layer (no padding)."""
    cnn_strides: list[int] = field(default_factory=lambda: [1, 1, 1])
    """Stride of each conv layer."""
    cnn_max_pool: list[bool] = field(default_factory=lambda: [True, True, False])
    """Whether a 3x3 stride-2 max-pool follows each conv layer (21 -> 17 -> 9 -> 7 -> 4 -> 2)."""
    cnn_features: int = 128
    """Expected width of the flattened encoder output; start-up fails if the conv stack gives another."""
    symmetry_augmentation: bool = False
    """Ours: append the left-right mirrored twin of every sample to each PPO mini-batch (rsl_rl's
    `Symmetry` data augmentation; `stairdog.symmetry`), so that a turn learnt one way is learnt
    the other way too. Doubles the samples each update sees."""
    symmetry_mirror_loss_coef: float = 0.0
    """Ours: weight of rsl_rl's mirror loss, the mean squared difference between the actor's mean
    action and the mirror of its mean action on the mirrored observation, added to the PPO loss
    (a direct pull toward a left-right symmetric policy; the augmentation's mirrored samples carry
    the original samples' old log-probabilities, so where the policy is one-sided their ratios,
    and with them their gradients, are small). 0: off. >= 0; works with or without
    `symmetry_augmentation`."""


@dataclass
class RunnerCfg:
    """`[runner]`: the rollout loop, run directory, checkpoints and logging."""

    run_name: str = ""
    """Name of `runs/<name>/`; empty: `<config stem>-<YYYYmmdd-HHMMSS>`. `--run-name` overrides."""
    runs_dir: str = "runs"
    """Folder holding run directories, relative to the working directory."""
    num_envs: int = 4096
    """Parallel environments. `--num-envs` overrides."""
    num_steps_per_env: int = 24
    """Control steps per env per iteration (rollout length)."""
    max_iterations: int = 1500
    """Training stops when the run has completed this many iterations in total (a resumed run
    counts the iterations it already has). `--max-iterations` overrides."""
    save_interval: int = 50
    """Write `checkpoints/model_<iter>.pt` every this many iterations (and at the end or on Ctrl-C)."""
    seed: int = 0
    """Seed of torch and of the env. A resumed run seeds the env from (seed, iteration)."""
    threads: int = 0
    """Env worker threads; 0: the env picks (all cores)."""
    device: str = "auto"
    """Torch device for the networks and rollout storage: `auto` (cuda when available), `cpu`, `cuda`, `cuda:1`."""
    init_from: str = ""
    """Checkpoint (or run directory) whose policy initialises a fresh run, e.g. stage 2 from stage 1.
    `--init-from` overrides; ignored by `--resume`."""
    init_critic: bool = True
    """With `init_from`, also copy the critic's weights (the actor and the shared encoder always are)."""
    check_for_nan: bool = True
    """Fail on NaN in observations or rewards (costs a reduction per step)."""
    progress_bar: bool = True
    """Show a tqdm progress bar on stderr."""


@dataclass
class TrainConfig:
    """The learner's resolved config plus where it came from."""

    path: Path
    """The file that was loaded (its `base` chain resolved)."""
    ppo: PpoCfg
    """The `[ppo]` table."""
    runner: RunnerCfg
    """The `[runner]` table."""


_CLASSES: dict[str, type] = {"ppo": PpoCfg, "runner": RunnerCfg}


def load_config(path: str | Path) -> TrainConfig:
    """Read `[ppo]` and `[runner]` from `path`, its `base` chain resolved by the Rust loader;
    validate every key of every file of the chain."""
    from stairdog import _native

    path = Path(path)
    try:
        layers, document = _native.config_chain(str(path))
    except ValueError as e:
        raise ConfigError(str(e)) from None
    for file, text in layers:
        data = tomllib.loads(text)
        for name in LEARNER_TABLES:
            table = data.get(name, {})
            if not isinstance(table, dict):
                raise ConfigError(f"{file}: '{name}' must be a table")
            # Per file, so the error names the file that holds the bad key.
            _build(_CLASSES[name], table, file, name)
    merged = tomllib.loads(document)
    ppo = _build(PpoCfg, merged.get("ppo", {}), str(path), "ppo")
    runner = _build(RunnerCfg, merged.get("runner", {}), str(path), "runner")
    return TrainConfig(path=path, ppo=ppo, runner=runner)


def _build(cls: type, table: dict[str, Any], origin: str, name: str) -> Any:
    defaults = cls()
    known = {f.name for f in dataclasses.fields(cls)}
    values = {}
    for key, value in table.items():
        if key not in known:
            raise ConfigError(f"{origin}: unknown key '{name}.{key}' (known keys: {', '.join(sorted(known))})")
        values[key] = _coerce(value, getattr(defaults, key), f"{origin}: '{name}.{key}'")
    return cls(**values)


def _coerce(value: Any, default: Any, where: str) -> Any:
    """`value` checked against the type of the field's default (an int is accepted for a float)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be a boolean, got {value!r}")
        return value
    if isinstance(default, int):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ConfigError(f"{where} must be an integer, got {value!r}")
        return value
    if isinstance(default, float):
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise ConfigError(f"{where} must be a number, got {value!r}")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {value!r}")
        return value
    if isinstance(default, list):
        if not isinstance(value, list):
            raise ConfigError(f"{where} must be an array, got {value!r}")
        return [_coerce(v, default[0], f"{where}[{i}]") for i, v in enumerate(value)]
    raise TypeError(f"{where}: unsupported field type {type(default).__name__}")


def table_dict(cfg: Any) -> dict[str, Any]:
    """A config dataclass as a plain dict (for checkpoints and TOML)."""
    return dataclasses.asdict(cfg)


def dump_table(name: str, values: dict[str, Any]) -> str:
    """One flat TOML table (scalars and arrays of scalars) as text."""
    lines = [f"[{name}]"]
    for key, value in values.items():
        lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        # JSON string escapes are valid TOML basic-string escapes.
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to TOML")


def resolved_config_text(env_toml: str, ppo: PpoCfg, runner: RunnerCfg) -> str:
    """The run's full config: the env's resolved TOML followed by the learner tables.

    If the env's text already carries `[ppo]`/`[runner]` they must equal ours (then it is written
    as is); a file with `base` in it is refused, since the saved config must stand alone.
    """
    try:
        env_data = tomllib.loads(env_toml)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"env.config_toml is not valid TOML: {e}") from None
    if "base" in env_data:
        raise ConfigError("env.config_toml still has a 'base' key; it must be the fully resolved config")
    ours = {"ppo": table_dict(ppo), "runner": table_dict(runner)}
    present = [t for t in LEARNER_TABLES if t in env_data]
    if present:
        if any(env_data[t] != ours[t] for t in present):
            raise ConfigError(f"env.config_toml carries learner tables {present} that differ from the learner's")
        return env_toml
    text = env_toml if env_toml.endswith("\n") or not env_toml else env_toml + "\n"
    return text + "\n" + dump_table("ppo", ours["ppo"]) + "\n" + dump_table("runner", ours["runner"])
