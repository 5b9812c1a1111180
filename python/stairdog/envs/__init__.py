"""Environment adapters: stairdog envs seen through a learning library's contract."""

from stairdog.envs.rsl_adapter import HEIGHT_MAP, PROPRIO, RslEnvAdapter, check_layout

__all__ = ["HEIGHT_MAP", "PROPRIO", "RslEnvAdapter", "check_layout"]
