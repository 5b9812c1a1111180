"""Named tasks and config overrides, shared by `train`, `campaign` and `make_vec`.

A task is a name for a shipped config (`Stairdog-Straight-v0` is `configs/stage2_straight.toml`);
everything that takes a config takes a task name or a path. Overrides (`--set key=value` on the
command line, a dict from Python) are written as a small TOML file whose `base` is the config,
so they go through the same loaders as the file itself: an unknown key or a bad value is the
same error, naming the key.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import tomllib
from pathlib import Path
from typing import Any, Iterator, Mapping

from stairdog.config import ConfigError, _toml_value


def configs_dir() -> Path:
    """The shipped `configs/` folder (the repository's, next to the package source)."""
    here = Path(__file__).resolve()
    for cand in (here.parents[2] / "configs", Path.cwd() / "configs"):
        if cand.is_dir():
            return cand
    raise ConfigError(f"cannot find the shipped configs/ folder (looked next to {here.parents[2]} and in {Path.cwd()})")


def tasks() -> dict[str, str]:
    """Task name -> file in `configs/`, from `configs/tasks.toml` (the registry the eval binary
    reads too): stage 1 on pyramids, stage 2 per indoor stair type, the evaluation's settings."""
    path = configs_dir() / "tasks.toml"
    try:
        doc = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise ConfigError(f"cannot read the task registry {path}: {e}") from None
    table = doc.get("tasks")
    if not isinstance(table, dict) or not all(isinstance(v, str) for v in table.values()):
        raise ConfigError(f"{path}: expected a [tasks] table of name = \"file.toml\"")
    return dict(table)


def resolve_task(name_or_path: str | os.PathLike[str]) -> Path:
    """A task name's config file, or the given path; an unknown name that is no file is an error
    listing the tasks."""
    s = str(name_or_path)
    p = Path(s)
    if p.is_file():
        return p
    known = tasks()
    if s in known:
        return configs_dir() / known[s]
    raise ConfigError(f"{s!r} is neither a task ({', '.join(known)}) nor a config file")


def parse_sets(items: list[str]) -> dict[str, Any]:
    """`["reward.weights.termination=-100", "runner.device=cuda"]` -> the nested tables they
    stand for (`{"reward": {"weights": {"termination": -100}}, "runner": {"device": "cuda"}}`),
    each item read by the Rust loader's `--set` parser (`eval --set` reads it the same way): the
    value as TOML, else as a bare string."""
    from stairdog import _native

    out: dict[str, Any] = {}
    for item in items:
        try:
            table = tomllib.loads(_native.parse_override(item))
        except ValueError as e:
            raise ConfigError(str(e)) from None
        _merge(out, table)
    return out


def _merge(into: dict[str, Any], table: Mapping[str, Any]) -> None:
    for k, v in table.items():
        if isinstance(v, Mapping) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v


def nest(overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted keys (`{"a.b": 1}`) and nested dicts (`{"a": {"b": 1}}`) as one nested dict."""
    out: dict[str, Any] = {}
    for key, value in overrides.items():
        parts = str(key).split(".")
        cur = out
        for i, part in enumerate(parts[:-1]):
            nxt = cur.setdefault(part, {})
            if not isinstance(nxt, dict):
                raise ConfigError(f"override {'.'.join(parts[: i + 1])} is both a value and a table")
            cur = nxt
        if isinstance(value, Mapping):
            sub = nest(value)
            if isinstance(cur.get(parts[-1]), dict):
                cur[parts[-1]].update(sub)
            else:
                cur[parts[-1]] = sub
        else:
            cur[parts[-1]] = value
    return out


def _key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "_-" for c in k) else _toml_value(k)


def overrides_toml(base: Path, overrides: Mapping[str, Any]) -> str:
    """A TOML document `base = <base>` with one dotted-key line per override
    (`reward.weights.termination = -100.0`), which TOML reads as the nested tables."""
    lines = [f"base = {_toml_value(str(Path(base).resolve()))}"]

    def emit(table: dict[str, Any], keys: list[str]) -> None:
        for k, v in table.items():
            if isinstance(v, dict):
                emit(v, [*keys, _key(k)])
                continue
            try:
                lines.append(f"{'.'.join([*keys, _key(k)])} = {_toml_value(v)}")
            except TypeError as e:
                raise ConfigError(f"override {'.'.join([*keys, k])} = {v!r}: {e}") from None

    tree = nest(overrides)
    for k, v in tree.items():
        if not isinstance(v, dict):
            raise ConfigError(f"override {k} = {v!r}: top-level keys are tables (e.g. runner.num_envs), not values")
    emit(tree, [])
    return "\n".join(lines) + "\n"


@contextlib.contextmanager
def overridden(config: str | os.PathLike[str], overrides: Mapping[str, Any] | None) -> Iterator[Path]:
    """The task's or file's config with `overrides` applied, as a file that exists inside the
    block (the config itself when there are none)."""
    path = resolve_task(config)
    if not overrides:
        yield path
        return
    with tempfile.TemporaryDirectory(prefix="stairdog-set-") as d:
        out = Path(d) / f"{path.stem}+overrides.toml"
        out.write_text(overrides_toml(path, overrides))
        yield out
