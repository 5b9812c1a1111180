"""The actor-critic of the paper, built from rsl_rl's classes.

Actor and critic are rsl_rl `CNNModel`s over two observation groups: `proprio` (80 values, straight
into the MLP) and `height_map` (1x21x21, through a CNN encoder to 128 features). rsl_rl 5.5 can
share the encoder: with the algorithm option `share_cnn_encoders`, `PPO.construct_algorithm` hands
the actor's `cnns` ModuleDict to the critic, so both run the same modules and the critic's value
loss trains the encoder too. Each MLP (128-128-64) keeps its own weights, as the paper says.

The one thing rsl_rl gets wrong with a shared encoder is fixed by `SharedEncoderPPO` below, and
the work it does twice with one (the encoder run once for the actor and once for the critic on the
same observations) is done once (`ReusingCNN`).
"""

from __future__ import annotations

import contextlib
import io
import math
import warnings
from collections.abc import Iterator
from itertools import chain
from typing import Any

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import CNNModel
from rsl_rl.modules import CNN
from rsl_rl.utils import resolve_optimizer
from tensordict import TensorDict
from torch import nn

from stairdog.config import ConfigError, PpoCfg
from stairdog.envs.rsl_adapter import HEIGHT_MAP, PROPRIO

OBS_GROUPS = {"actor": [PROPRIO, HEIGHT_MAP], "critic": [PROPRIO, HEIGHT_MAP]}
"""rsl_rl `obs_groups`: which observation groups feed the actor and the critic."""


def unique_parameters(*modules: nn.Module) -> list[nn.Parameter]:
    """The parameters of `modules`, each once, in first-seen order."""
    seen: dict[int, nn.Parameter] = {}
    for p in chain.from_iterable(m.parameters() for m in modules):
        seen.setdefault(id(p), p)
    return list(seen.values())


class ReusingCNN(CNN):
    """rsl_rl's CNN encoder that, inside a `reuse()` scope, answers a repeated call on the very same
    input tensor with the output of the first call.

    With a shared encoder rsl_rl's PPO runs it twice on the same observations: for the actor and
    then for the critic, in `act` at every rollout step and in every mini-batch of `update`. Both
    calls compute the same thing (same weights, same input), so the second one is skipped. In
    `update` the one output then feeds both heads, and the backward pass sums the two heads'
    gradients before it goes through the encoder once: the same gradient as two passes, up to
    float rounding. The layers (and so the `state_dict` keys) are exactly `CNN`'s.

    Outside a scope every call computes. Inside one, an output is reused only for the same tensor
    object, unchanged since (its version counter, where it has one), with the same weights (their
    version counters) and the same grad mode; the scope's end drops what it kept. A scope must not
    span a change of the input made without torch knowing (numpy writes into shared memory, as the
    env adapter's buffers get at every step): `SharedEncoderPPO` opens one per `act` and per
    `update` only.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        """As `CNN.__init__`."""
        super().__init__(*args, **kwargs)
        self.autocast_bf16 = False
        """Run the encoder under CPU bfloat16 autocast (weights, output and gradients stay
        float32); set by `build_algorithm`."""
        self._reusing = False
        self._last: tuple[torch.Tensor, tuple[Any, ...], torch.Tensor] | None = None
        self.reused = 0
        """How many calls were answered from the last output (for tests and profiling)."""

    @contextlib.contextmanager
    def reuse(self) -> Iterator[None]:
        """A scope in which a repeated call on the same input reuses the last output."""
        self._reusing, self._last = True, None
        try:
            yield
        finally:
            self._reusing, self._last = False, None

    def _key(self, x: torch.Tensor) -> tuple[Any, ...]:
        version = None if x.is_inference() else x._version
        weights = tuple(p._version for p in self.parameters())
        return (version, weights, torch.is_grad_enabled(), torch.is_inference_mode_enabled())

    def _encode(self, x: torch.Tensor) -> torch.Tensor:
        if not self.autocast_bf16:
            return super().forward(x)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            out = super().forward(x)
        return out.float()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """`CNN.forward`, or inside a scope the last output again for the same input."""
        if not self._reusing:
            return self._encode(x)
        key = self._key(x)
        last = self._last
        if last is not None and last[0] is x and last[1] == key:
            self.reused += 1
            return last[2]
        out = self._encode(x)
        self._last = (x, key, out)
        return out


class SharedEncoderPPO(PPO):
    """rsl_rl's PPO with an optimizer that holds each parameter once.

    rsl_rl 5.5.1 builds its optimizer over `chain(actor.parameters(), critic.parameters())`. With a
    shared CNN encoder the encoder's parameters are in both, so they appear twice in one parameter
    group: torch only warns, and Adam then applies two updates to the encoder per mini-batch (and
    counts two steps in its bias correction). This subclass rebuilds the optimizer over the
    de-duplicated parameters; everything else (GAE, losses, adaptive learning rate, save/load) is
    rsl_rl's. Known remaining quirk, kept as rsl_rl does it: gradient clipping runs once over the
    actor's and once over the critic's parameters, so the encoder's gradient can be scaled by both.
    Data-parallel (rsl_rl's `multi_gpu_cfg`, gloo on CPU too): the gradients are all-reduced over
    the same de-duplicated parameters, so a shared encoder's are averaged once, not twice.
    The symmetry extension, where configured, is `stairdog.symmetry.TwinOnlyMirrorLoss` (rsl_rl's
    `Symmetry` with a cheaper mirror loss: the same loss and gradient).
    """

    def __init__(self, actor: nn.Module, critic: nn.Module, storage: Any, **kwargs: Any) -> None:
        """As `PPO.__init__`; then the optimizer is rebuilt over unique parameters."""
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="optimizer contains a parameter group with duplicate parameters")
            super().__init__(actor, critic, storage, **kwargs)
        optimizer = kwargs.get("optimizer", "adam")
        self.optimizer = resolve_optimizer(optimizer)(unique_parameters(self.actor, self.critic), lr=self.learning_rate)
        if self.symmetry is not None:
            from stairdog.symmetry import TwinOnlyMirrorLoss

            s = self.symmetry
            self.symmetry = TwinOnlyMirrorLoss(
                env=s.env,
                data_augmentation_func=s.data_augmentation_func,
                use_data_augmentation=s.use_data_augmentation,
                use_mirror_loss=s.use_mirror_loss,
                mirror_loss_coeff=s.mirror_loss_coeff,
            )

    def reduce_parameters(self) -> None:
        """Average every parameter's gradient over the ranks, each parameter once, in one
        all-reduce (the network is ~0.1 M parameters). rsl_rl's bucketed version views each
        gradient flat, which fails for the channels-last encoder's."""
        grads = [p.grad for p in unique_parameters(self.actor, self.critic) if p.grad is not None]
        if not grads:
            return
        flat = torch.cat([g.reshape(-1) for g in grads])
        torch.distributed.all_reduce(flat, op=torch.distributed.ReduceOp.SUM)
        flat /= self.gpu_world_size
        offset = 0
        for g in grads:
            n = g.numel()
            g.copy_(flat[offset : offset + n].view(g.shape))
            offset += n

    @contextlib.contextmanager
    def _reuse_encoders(self) -> Iterator[None]:
        """Open a `ReusingCNN.reuse` scope on each of the actor's encoders (the critic's, if shared)."""
        with contextlib.ExitStack() as stack:
            for cnn in self.actor.cnns.values():
                if isinstance(cnn, ReusingCNN):
                    stack.enter_context(cnn.reuse())
            yield

    def act(self, obs: TensorDict) -> torch.Tensor:
        """rsl_rl's `act`; a shared encoder runs once for actor and critic."""
        with self._reuse_encoders():
            return super().act(obs)

    def update(self) -> dict[str, float]:
        """rsl_rl's `update`; a shared encoder runs once per mini-batch for actor and critic."""
        with self._reuse_encoders():
            return super().update()


def cnn_cfg(ppo: PpoCfg) -> dict[str, Any]:
    """rsl_rl `CNN` arguments of the height-map encoder."""
    n = len(ppo.cnn_output_channels)
    for name in ("cnn_kernel_sizes", "cnn_strides", "cnn_max_pool"):
        if len(getattr(ppo, name)) != n:
            raise ValueError(f"ppo.{name} has {len(getattr(ppo, name))} entries, ppo.cnn_output_channels has {n}")
    return {
        "output_channels": list(ppo.cnn_output_channels),
        "kernel_size": list(ppo.cnn_kernel_sizes),
        "stride": list(ppo.cnn_strides),
        "max_pool": list(ppo.cnn_max_pool),
        "activation": ppo.activation,
        "flatten": True,
    }


def actor_cfg(ppo: PpoCfg) -> dict[str, Any]:
    """rsl_rl model config of the actor: CNNModel with a Gaussian head."""
    return {
        "class_name": CNNModel,
        "hidden_dims": list(ppo.actor_hidden_dims),
        "activation": ppo.activation,
        "obs_normalization": ppo.obs_normalization,
        "distribution_cfg": {
            "class_name": "rsl_rl.modules.distribution:GaussianDistribution",
            "init_std": ppo.init_noise_std,
            "std_type": ppo.noise_std_type,
        },
        "cnn_cfg": cnn_cfg(ppo),
    }


def rsl_train_cfg(ppo: PpoCfg, num_steps_per_env: int, multi_gpu: dict[str, int] | None = None) -> dict[str, Any]:
    """The config dict rsl_rl's `PPO.construct_algorithm` expects (`multi_gpu`: data-parallel
    ranks, see stairdog.distributed)."""
    critic = {
        "class_name": CNNModel,
        "hidden_dims": list(ppo.critic_hidden_dims),
        "activation": ppo.activation,
        "obs_normalization": ppo.obs_normalization,
        "cnn_cfg": cnn_cfg(ppo),  # ignored by rsl_rl when the encoder is shared
    }
    algorithm = {
        "class_name": SharedEncoderPPO,
        "num_learning_epochs": ppo.num_learning_epochs,
        "num_mini_batches": ppo.num_mini_batches,
        "clip_param": ppo.clip_param,
        "gamma": ppo.gamma,
        "lam": ppo.lam,
        "value_loss_coef": ppo.value_loss_coef,
        "entropy_coef": ppo.entropy_coef,
        "learning_rate": ppo.learning_rate,
        "max_grad_norm": ppo.max_grad_norm,
        "optimizer": ppo.optimizer,
        "use_clipped_value_loss": ppo.use_clipped_value_loss,
        "schedule": ppo.schedule,
        "desired_kl": ppo.desired_kl,
        "normalize_advantage_per_mini_batch": ppo.normalize_advantage_per_mini_batch,
        "share_cnn_encoders": ppo.share_cnn_encoder,
    }
    return {
        "num_steps_per_env": num_steps_per_env,
        "obs_groups": {k: list(v) for k, v in OBS_GROUPS.items()},
        "algorithm": algorithm,
        "actor": actor_cfg(ppo),
        "critic": critic,
        "multi_gpu": multi_gpu,
    }


def check_encoder(model: CNNModel, ppo: PpoCfg) -> None:
    """Fail unless the height-map encoder gives `ppo.cnn_features` features."""
    width = int(model.cnns[HEIGHT_MAP].output_dim)
    if width != ppo.cnn_features:
        raise ValueError(
            f"the CNN encoder gives {width} features, ppo.cnn_features expects {ppo.cnn_features}; "
            "change cnn_output_channels / cnn_kernel_sizes / cnn_strides / cnn_max_pool"
        )


def cpu_has_bf16() -> bool:
    """Whether this CPU computes bfloat16 natively (AMX or AVX-512 BF16; Linux flags)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("flags"):
                    flags = set(line.split(":", 1)[1].split())
                    return bool(flags & {"amx_bf16", "avx512_bf16"})
    except OSError:
        pass
    return False


def resolve_encoder_bf16(setting: str, device: str) -> bool:
    """`ppo.encoder_bf16` ("auto", "on", "off") for a device: auto is on for a CPU with native
    bfloat16 and off elsewhere (CUDA trains in float32; emulated bfloat16 is slower)."""
    if setting not in ("auto", "on", "off"):
        raise ConfigError(f"ppo.encoder_bf16 must be 'auto', 'on' or 'off', got {setting!r}")
    if torch.device(device).type != "cpu":
        if setting == "on":
            raise ConfigError("ppo.encoder_bf16 = 'on' is for CPU training (CPU autocast)")
        return False
    return setting == "on" or (setting == "auto" and cpu_has_bf16())


def build_algorithm(
    obs: TensorDict,
    env: Any,
    ppo: PpoCfg,
    num_steps_per_env: int,
    device: str,
    reuse_encoder: bool = True,
    channels_last: bool | None = None,
    encoder_bf16: bool | None = None,
    multi_gpu: dict[str, int] | None = None,
) -> SharedEncoderPPO:
    """PPO with actor, critic and rollout storage, built by rsl_rl from our config.

    `reuse_encoder`: with a shared encoder, run it once where actor and critic see the same
    observations (`ReusingCNN`). `channels_last`: keep the encoders' weights in the channels-last
    layout; `None` means on CPU only, where it runs the convolutions and pooling faster (measured
    in docs/perf.md, "End-to-end training"). Both change speed, not the computation; they are
    arguments so that `python -m stairdog.bench_learner` can measure each against rsl_rl as is.
    `encoder_bf16`: run the shared encoder under CPU bfloat16 autocast (needs `reuse_encoder`);
    `None` means `ppo.encoder_bf16` (auto: on CPUs with native bfloat16). This one changes the
    computation, to bfloat16 rounding inside the encoder (tests/test_models.py bounds it).
    """
    cfg = rsl_train_cfg(ppo, num_steps_per_env, multi_gpu)
    coef = float(ppo.symmetry_mirror_loss_coef)
    if not math.isfinite(coef) or coef < 0.0:
        raise ValueError(f"ppo.symmetry_mirror_loss_coef must be a finite number >= 0, got {coef!r}")
    if ppo.symmetry_augmentation or coef > 0.0:
        from stairdog.symmetry import make_augmentation

        cfg["algorithm"]["symmetry_cfg"] = {
            "use_data_augmentation": bool(ppo.symmetry_augmentation),
            "use_mirror_loss": coef > 0.0,
            "mirror_loss_coeff": coef,
            "data_augmentation_func": make_augmentation(getattr(env, "env", env)),
        }
    if encoder_bf16 is None:
        encoder_bf16 = resolve_encoder_bf16(ppo.encoder_bf16, device)
    if encoder_bf16 and not (ppo.share_cnn_encoder and reuse_encoder):
        raise ValueError("bfloat16 encoder autocast needs the shared, reusing encoder (ppo.share_cnn_encoder = true)")
    if channels_last is None:
        channels_last = torch.device(device).type == "cpu"
    if ppo.share_cnn_encoder and reuse_encoder:
        # Built here, where CNNModel would build its own first (same init, same RNG draws).
        _, channels, height, width = obs[HEIGHT_MAP].shape
        cnn = ReusingCNN(input_dim=(height, width), input_channels=channels, **cfg["actor"]["cnn_cfg"])
        cnn.autocast_bf16 = bool(encoder_bf16)
        cfg["actor"]["cnns"] = nn.ModuleDict({HEIGHT_MAP: cnn})
    # rsl_rl prints its models and obs sets while building; keep the console for our progress bar.
    with contextlib.redirect_stdout(io.StringIO()):
        alg = SharedEncoderPPO.construct_algorithm(obs, env, cfg, device)
    if channels_last:
        # In place: the parameters stay the objects the optimizer holds.
        for model in (alg.actor, alg.critic):
            model.cnns.to(memory_format=torch.channels_last)
    check_encoder(alg.actor, ppo)
    return alg  # type: ignore[return-value]


def build_actor(ppo: PpoCfg, proprio_dim: int, height_map_shape: tuple[int, int, int], num_actions: int) -> CNNModel:
    """A stand-alone actor with the training architecture (to load a checkpoint's weights into)."""
    obs = TensorDict(
        {PROPRIO: torch.zeros(1, proprio_dim), HEIGHT_MAP: torch.zeros(1, *height_map_shape)}, batch_size=[1]
    )
    kwargs = dict(actor_cfg(ppo))
    kwargs.pop("class_name")
    actor = CNNModel(obs, {k: list(v) for k, v in OBS_GROUPS.items()}, "actor", num_actions, **kwargs)
    check_encoder(actor, ppo)
    return actor


class FlatObsPolicy(nn.Module):
    """Deterministic actor over the flat `[B, obs_dim]` observation, for ONNX export.

    Splits the flat observation into the two groups the way the adapter does and runs rsl_rl's
    export copy of the actor (`as_onnx`: normaliser, CNN, MLP, mean action).
    """

    def __init__(self, actor: CNNModel, proprio_dim: int, height_map_shape: tuple[int, int, int]) -> None:
        """Wrap a copy of `actor` (the original is not modified)."""
        super().__init__()
        if actor.obs_groups != [PROPRIO] or actor.obs_groups_2d != [HEIGHT_MAP]:
            raise ValueError(f"unexpected actor groups {actor.obs_groups} / {actor.obs_groups_2d}")
        self.inner = actor.as_onnx()
        self.proprio_dim = proprio_dim
        self.height_map_shape = tuple(height_map_shape)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """`obs` `[B, proprio_dim + C*H*W]` -> mean actions `[B, num_actions]`."""
        c, h, w = self.height_map_shape
        proprio = obs[:, : self.proprio_dim]
        height = obs[:, self.proprio_dim :].reshape(-1, c, h, w)
        return self.inner(proprio, height)
