"""stairdog: a Rust simulator and a PPO learner teaching a Unitree Go2 to climb stairs.

`from stairdog import VecEnv` gives the Rust environment (`stairdog._native.VecEnv`);
`stairdog.make_vec("Stairdog-Straight-v0", num_envs=64)` the same as a Gymnasium vector env
(stairdog.vector). The
extension is imported only when `VecEnv` is first asked for, so the pure-Python modules (config,
analysis, export) work without it; asking for `VecEnv` without a built extension raises an
ImportError that says how to build it.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

__all__ = ["VecEnv", "evaluate", "make_vec", "__version__"]

_BUILD_HINT = (
    "stairdog.VecEnv needs the compiled extension stairdog._native, which is not built or not importable. "
    "Build it from the repository root with `pip install -e '.[train]'` (or `maturin develop --release`)."
)


def __getattr__(name: str) -> Any:
    if name == "evaluate":
        from stairdog.evaluation import evaluate

        globals()["evaluate"] = evaluate
        return evaluate
    if name == "make_vec":
        from stairdog.vector import make_vec

        globals()["make_vec"] = make_vec
        return make_vec
    if name == "VecEnv":
        try:
            from stairdog._native import VecEnv
        except ImportError as e:
            raise ImportError(f"{_BUILD_HINT} ({e})", name="stairdog._native") from e
        globals()["VecEnv"] = VecEnv
        return VecEnv
    raise AttributeError(f"module 'stairdog' has no attribute {name!r}")
