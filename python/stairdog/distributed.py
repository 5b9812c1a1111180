"""Data-parallel training on `torch.distributed`: one process per rank, each with its own envs.

    torchrun --standalone --nproc-per-node 2 -m stairdog.train --config configs/stage1_pyramid.toml

torchrun sets `RANK`, `WORLD_SIZE` (and `OMP_NUM_THREADS=1`); `init()` joins the group (gloo on
CPU, NCCL on CUDA). rsl_rl's PPO then does the rest of the data parallelism: it all-reduces the
gradients of every mini-batch and the KL of the adaptive learning rate, and the observation
normaliser's statistics; parameters are broadcast from rank 0 at the start. What is ours: each
rank's envs get their own seed; rank 0 alone writes the run folder, from the metrics of all ranks
merged (`stairdog.metrics.merge_rows`) and a checkpoint holding every rank's curriculum levels; a stop (Ctrl-C,
the SIGTERM torchrun turns it into, or a budget's SIGINT) is agreed at an iteration boundary so
every rank leaves the collectives at the same point; at the end the ranks check that their
weights are identical.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import torch


@dataclass(frozen=True)
class Dist:
    """This process's place in the group."""

    rank: int
    world: int

    @property
    def main(self) -> bool:
        """Rank 0: the one that writes."""
        return self.rank == 0

    def multi_gpu_cfg(self) -> dict[str, int]:
        """rsl_rl's `multi_gpu` config (its name; it is used for CPU ranks too)."""
        local = int(os.environ.get("LOCAL_RANK", self.rank))
        return {"global_rank": self.rank, "local_rank": local, "world_size": self.world}


def init(device: str) -> Dist | None:
    """Join the process group torchrun describes in the environment; None without torchrun
    (`WORLD_SIZE` unset or 1)."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return None
    rank = int(os.environ["RANK"])
    dev = torch.device(device)
    if dev.type == "cuda":
        local = int(os.environ.get("LOCAL_RANK", rank))
        torch.cuda.set_device(local)
    if not torch.distributed.is_initialized():
        torch.distributed.init_process_group(backend="nccl" if dev.type == "cuda" else "gloo", rank=rank, world_size=world)
    return Dist(rank=rank, world=world)


def rank_device(device: str, dist: Dist | None) -> str:
    """`cuda` becomes this rank's GPU (`cuda:<LOCAL_RANK>`); other devices are kept."""
    if dist is not None and device == "cuda":
        return f"cuda:{dist.multi_gpu_cfg()['local_rank']}"
    return device


def rank_seed(seed: int, dist: Dist | None) -> int:
    """The env seed of this rank: the run's for rank 0, a distinct one for each other rank."""
    if dist is None or dist.rank == 0:
        return seed
    return (seed + dist.rank * 0x2545F4914F6CDD1D) % (1 << 63)


def any_rank(flag: bool, dist: Dist) -> bool:
    """True on every rank if it is true on any (a collective: every rank must call it)."""
    t = torch.tensor([1.0 if flag else 0.0])
    torch.distributed.all_reduce(t, op=torch.distributed.ReduceOp.MAX)
    return bool(t.item() > 0)


def gather(obj: Any, dist: Dist) -> list[Any]:
    """Every rank's `obj`, in rank order, on every rank (a collective)."""
    out: list[Any] = [None] * dist.world
    torch.distributed.all_gather_object(out, obj)
    return out


def weights_digest(modules: list[torch.nn.Module]) -> list[float]:
    """A cheap fingerprint of the weights (per-tensor sums), to compare across ranks."""
    return [float(v.double().sum().item()) for m in modules for v in m.state_dict().values() if v.is_floating_point()]
