"""Where and when a policy falls in the training env: `python tools/falls.py CHECKPOINT CONFIG`.

Runs the checkpoint's deterministic actor in the training env of CONFIG (training starts and
goals, levels spread evenly over the envs), drops every env's first episode (it began at the
env's initial level, before the spread), and prints per level: episodes, falls, and for the falls
the median time since the start, the share within 2 s, the median distance to the goal and
speed at the fall, and the causes (b trunk, h head, t tilt, w a wall touched) of falls that ended
alone in their control step (the env reports causes per step, not per episode).
"""

from __future__ import annotations

import argparse
import collections
import math

import numpy as np
import torch

import stairdog
from stairdog.export import load_policy


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("checkpoint")
    p.add_argument("config")
    p.add_argument("--envs", type=int, default=100)
    p.add_argument("--steps", type=int, default=2000, help="control steps (50 a second)")
    p.add_argument("--seed", type=int, default=123)
    a = p.parse_args()
    torch.set_num_threads(1)
    _, _, policy = load_policy(a.checkpoint)
    env = stairdog.VecEnv(a.config, a.envs, seed=a.seed, threads=1)
    layout = {name: (off, size) for name, off, size in env.obs_layout}
    goal, vel = layout["goal"][0], layout["base_lin_vel"][0]
    obs = env.reset()
    env.set_levels(np.arange(a.envs) % env.num_levels)
    t = np.zeros(a.envs, int)
    first = np.ones(a.envs, bool)
    falls: dict[int, list[tuple[float, float, float, str]]] = collections.defaultdict(list)
    ended: collections.Counter[int] = collections.Counter()
    for _ in range(a.steps):
        with torch.no_grad():
            act = policy(torch.from_numpy(obs)).numpy()
        levels = env.levels().copy()
        obs, _, term, trunc, info = env.step(act)
        t += 1
        done = term | trunc
        if done.any():
            idx, final = env.final_observations()
            final_of = dict(zip(idx.tolist(), final))
            ep = info["episode"]
            alone = int(ep["count"]) == 1
            for i in np.nonzero(done)[0]:
                if first[i]:
                    continue
                ended[int(levels[i])] += 1
                if not term[i]:
                    continue
                o = final_of[int(i)]
                cause = "".join(c[0] for c in ("base", "head", "tilt", "wall") if alone and ep.get(f"episode/fall_{c}", 0) > 0)
                falls[int(levels[i])].append((t[i] * env.step_dt, math.hypot(o[goal], o[goal + 1]), math.hypot(o[vel], o[vel + 1]), cause))
            t[done] = 0
            first[done] = False
    print("| level | episodes | falls | median t, s | within 2 s | median d_goal, m | median speed, m/s | causes |")
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for lv in sorted(ended):
        f = falls.get(lv, [])
        if f:
            ts, ds, vs = (np.array([x[k] for x in f]) for k in range(3))
            causes = dict(collections.Counter(x[3] for x in f if x[3]))
            print(f"| L{lv} | {ended[lv]} | {len(f)} | {np.median(ts):.2f} | {np.mean(ts < 2):.2f} | {np.median(ds):.2f} | {np.median(vs):.2f} | {causes} |")
        else:
            print(f"| L{lv} | {ended[lv]} | 0 | | | | | |")


if __name__ == "__main__":
    main()
