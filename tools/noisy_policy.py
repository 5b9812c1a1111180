"""Export a checkpoint's *stochastic* policy, for `eval`: the mean action plus the policy's own
Gaussian noise (its learned std, times `--scale`), so that a cell can be run the way training runs
it rather than with the mean action (docs/training.md, Log, twenty-fifth session).

    python tools/noisy_policy.py policies/stage2_spiral.pt /tmp/spiral_noisy.onnx [--scale 1.0]
    target/release/eval --policy /tmp/spiral_noisy.onnx --terrain spiral --levels 5 --episodes 100

The eval binary's ONNX runtime (tract) refused the exported `RandomNormalLike` (it wants a static
shape), and whether its `RandomNormal` draws anew at every call was not checked; so the noise is a
pseudo-random function of the observation, which changes at every control step: two uniforms
u = frac(K * sin(obs @ W + c)) (fixed random W, seed `--seed`) through Box-Muller. Over random
observations and over an env's own observations it has mean ~0 and std ~1 per joint (printed at
export; tests/test_noisy_policy.py); it is not independent of the state in the statistical sense, which
for a diagnostic of "does the mean action stall where sampling would not" is enough.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import torch

from stairdog.export import load_actor, sidecar, write_onnx
from stairdog.models import FlatObsPolicy


class NoisyPolicy(torch.nn.Module):
    """`policy(obs) + std * z(obs)`, z ~ N(0, 1) per action dim from an observation hash."""

    def __init__(self, policy: torch.nn.Module, std: torch.Tensor, obs_dim: int, seed: int = 1):
        super().__init__()
        self.policy = policy
        g = torch.Generator().manual_seed(seed)
        n = std.numel()
        self.register_buffer("std", std.detach().clone().float())
        self.register_buffer("w1", torch.randn(obs_dim, n, generator=g) * 37.0)
        self.register_buffer("w2", torch.randn(obs_dim, n, generator=g) * 41.0)

    def noise(self, obs: torch.Tensor) -> torch.Tensor:
        x1 = torch.sin(obs @ self.w1 + 0.1) * 43758.5453
        x2 = torch.sin(obs @ self.w2 + 0.7) * 24634.6345
        u1 = (x1 - torch.floor(x1)).clamp(1e-6, 1.0)
        u2 = x2 - torch.floor(x2)
        return torch.sqrt(-2.0 * torch.log(u1)) * torch.cos(2.0 * math.pi * u2)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.policy(obs) + self.std * self.noise(obs)


def export_noisy(source: str | Path, out: str | Path, scale: float = 1.0, seed: int = 1) -> dict:
    """Write the noisy policy of checkpoint `source` to `out` (.onnx, card beside it); returns
    the card plus the noise's mean and std over 4096 random observations."""
    out = Path(out)
    path, payload, actor = load_actor(source)
    facts = payload["env"]
    # The std the trainer samples with: the distribution's own (clamped, scalar or log
    # parameterised), which for rsl_rl's Gaussian does not depend on the mean it is given.
    actor.distribution.update(torch.zeros(1, int(facts["action_dim"])))
    std = actor.output_std.detach().reshape(-1) * scale
    policy = FlatObsPolicy(actor, facts["proprio_dim"], tuple(facts["height_map_shape"])).eval()
    noisy = NoisyPolicy(policy, std, int(facts["obs_dim"]), seed).eval()
    with torch.no_grad():
        z = noisy.noise(torch.randn(4096, int(facts["obs_dim"])))
    card = write_onnx(noisy, sidecar(path, payload, out.name), out, verify=False)
    return {**card, "noise_mean": float(z.mean()), "noise_std": float(z.std()), "std_scale": scale}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("checkpoint")
    ap.add_argument("out")
    ap.add_argument("--scale", type=float, default=1.0, help="multiplies the learned std (default 1)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the hash's projections (default 1)")
    args = ap.parse_args(argv)
    card = export_noisy(args.checkpoint, args.out, args.scale, args.seed)
    print(f"wrote {args.out}: iteration {card['iteration']}, std x {args.scale}, noise over random observations mean {card['noise_mean']:.3f} std {card['noise_std']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
