"""Run directories, atomic checkpoints, the metrics CSV and Ctrl-C handling.

A run lives in `runs/<name>/`:

    config.toml            the resolved config (env tables from the env + [ppo] + [runner])
    command.txt            the command lines that started and resumed the run, one per line
    metrics.csv            one row per completed iteration
    checkpoints/model_<iteration>.pt, checkpoints/latest.pt
    events.out.tfevents.*  TensorBoard

Every file that replaces another is written to a temporary file in the same folder, fsynced and
moved over the old one with `os.replace`, so a crash or a Ctrl-C leaves either the old or the new
file, never half of one.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import os
import shlex
import signal
import sys
import threading
from pathlib import Path
from typing import Any, Iterator

import torch

CHECKPOINT_FORMAT = "stairdog-checkpoint/1"
"""Value of a checkpoint's `format` key."""
CHECKPOINT_KEYS = ("actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iteration", "env_steps", "ppo", "env")
"""Keys every stairdog checkpoint has (beyond `format`)."""


class CheckpointError(RuntimeError):
    """A checkpoint is missing, unreadable or not a stairdog checkpoint."""


class RunError(RuntimeError):
    """A run directory is missing, already exists, or its files disagree with the run."""


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write `data` to `path` so that readers see the old file or the whole new one."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: Path, text: str) -> None:
    """`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _fsync_dir(folder: Path) -> None:
    # Makes the rename itself durable; not possible on every platform, hence best effort.
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def deferred_sigint(deliver: bool = True) -> Iterator[None]:
    """Hold off SIGINT inside the block. With `deliver`, one that arrived is passed to the old
    handler after the block; without, it is dropped (the caller is exiting anyway).

    Outside the main thread (where signal handlers cannot be set) this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame: Any) -> None:
        received.append(signum)
        print("\nCtrl-C: still writing the checkpoint, please wait", file=sys.stderr, flush=True)

    old = signal.signal(signal.SIGINT, hold)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if received and deliver:
            if callable(old):
                old(signal.SIGINT, None)
            elif old == signal.SIG_DFL:
                raise KeyboardInterrupt


class GracefulInterrupt:
    """SIGINT handler for the training loop: the first Ctrl-C asks to stop at the next safe point
    (after the current env step or update); a second one raises KeyboardInterrupt at once.

    The loop calls `check()`, which raises KeyboardInterrupt once a stop was asked, so a Ctrl-C
    and a KeyboardInterrupt from anywhere else take the same path (save, then exit).
    """

    def __init__(self, also_sigterm: bool = False) -> None:
        """Not installed until entered. `also_sigterm`: SIGTERM asks to stop too, and a second
        signal does not raise (data-parallel ranks: torchrun turns a Ctrl-C into SIGTERM for
        its workers, and every rank must stop at the same iteration)."""
        self.requested = False
        self.also_sigterm = also_sigterm
        self._old: Any = None
        self._old_term: Any = None
        self._installed = False

    def _handle(self, signum: int, frame: Any) -> None:
        if self.requested:
            if self.also_sigterm:
                return
            raise KeyboardInterrupt
        self.requested = True
        print("\nCtrl-C: stopping after this step and saving a checkpoint (Ctrl-C again to stop now)", file=sys.stderr, flush=True)

    def check(self) -> None:
        """Raise KeyboardInterrupt if a stop was requested."""
        if self.requested:
            raise KeyboardInterrupt

    def __enter__(self) -> GracefulInterrupt:
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)
            if self.also_sigterm:
                self._old_term = signal.signal(signal.SIGTERM, self._handle)
            self._installed = True
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._old)
            if self.also_sigterm:
                signal.signal(signal.SIGTERM, self._old_term)
            self._installed = False


def resolve_checkpoint_path(arg: str | Path) -> Path:
    """A checkpoint file as given, or `checkpoints/latest.pt` of a run directory."""
    p = Path(arg)
    if p.is_dir():
        for candidate in (p / "checkpoints" / "latest.pt", p / "latest.pt"):
            if candidate.is_file():
                return candidate
        raise CheckpointError(f"no checkpoint in {p}: expected {p / 'checkpoints' / 'latest.pt'}")
    return p


def save_checkpoint(ckpt_dir: Path, iteration: int, payload: dict[str, Any], deliver_sigint: bool = True) -> Path:
    """Write `model_<iteration>.pt` and `latest.pt` atomically, holding off Ctrl-C meanwhile
    (see `deferred_sigint` for `deliver_sigint`)."""
    payload = {"format": CHECKPOINT_FORMAT, **payload, "iteration": iteration}
    target = Path(ckpt_dir) / f"model_{iteration}.pt"
    with deferred_sigint(deliver_sigint):
        buf = io.BytesIO()
        torch.save(payload, buf)
        data = buf.getvalue()
        atomic_write_bytes(target, data)
        atomic_write_bytes(Path(ckpt_dir) / "latest.pt", data)
    return target


def load_checkpoint(arg: str | Path, map_location: str | torch.device = "cpu") -> tuple[Path, dict[str, Any]]:
    """Read a stairdog checkpoint (file or run directory); errors name the file."""
    path = resolve_checkpoint_path(arg)
    if not path.is_file():
        raise CheckpointError(f"checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as e:  # torch raises a zoo of types for truncated or foreign files
        raise CheckpointError(f"cannot read checkpoint {path}: {type(e).__name__}: {e}") from e
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path} is not a stairdog checkpoint (format key missing or not {CHECKPOINT_FORMAT!r})")
    missing = [k for k in CHECKPOINT_KEYS if k not in payload]
    if missing:
        raise CheckpointError(f"{path} is missing {missing}")
    return path, payload


class RunDir:
    """Paths of one run directory."""

    def __init__(self, root: Path) -> None:
        """`root` is `runs/<name>`; nothing is created."""
        self.root = Path(root)
        self.config = self.root / "config.toml"
        self.command = self.root / "command.txt"
        self.metrics = self.root / "metrics.csv"
        self.checkpoints = self.root / "checkpoints"
        self.latest = self.checkpoints / "latest.pt"

    @property
    def name(self) -> str:
        """The run's name (its folder name)."""
        return self.root.name

    @classmethod
    def create(cls, runs_dir: str | Path, name: str) -> RunDir:
        """Make a new run directory; an existing one is an error (use --resume to continue it)."""
        run = cls(Path(runs_dir) / name)
        if run.root.exists():
            raise RunError(f"run directory {run.root} already exists; pass --resume {run.root} to continue it or pick another --run-name")
        run.checkpoints.mkdir(parents=True)
        return run

    @classmethod
    def find(cls, arg: str | Path, runs_dir: str | Path) -> RunDir:
        """An existing run: a path to its folder, or a name under `runs_dir`."""
        for candidate in (Path(arg), Path(runs_dir) / arg):
            if (candidate / "config.toml").is_file():
                return cls(candidate)
        raise RunError(f"no run found at {arg} (nor {Path(runs_dir) / arg}): expected a folder with config.toml")

    def append_command(self, argv: list[str]) -> None:
        """Record a command line (appended; a resumed run gets one line per invocation)."""
        with open(self.command, "a", encoding="utf-8") as f:
            f.write(shlex.join(argv) + "\n")


class CsvLog:
    """`metrics.csv`: a header, then one row per completed iteration, flushed per row.

    Opened for a resumed run (`keep_through=N`), rows after iteration N are dropped first (they
    belong to iterations whose checkpoint was never written), and the header must be unchanged,
    or differ by name only: columns added since, anywhere, are left empty in the old rows, and
    columns the old rows have that this run lacks (a branch without one of its source's reward
    terms) are kept after this run's, empty in the new rows, so no logged value is dropped. A
    header with a repeated name is an error.
    """

    def __init__(self, path: Path, columns: list[str], keep_through: int | None = None) -> None:
        """Open (or create) the CSV with these columns."""
        self.path = Path(path)
        self.columns = list(columns)
        if keep_through is not None and self.path.exists():
            self._truncate(keep_through)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._file = open(self.path, "a", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file)
        if new:
            self._writer.writerow(self.columns)
            self._file.flush()

    def _truncate(self, keep_through: int) -> None:
        with open(self.path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
        if not rows:
            return
        header, body = rows[0], rows[1:]
        repeated = sorted({c for c in header if header.count(c) > 1})
        if repeated:
            raise RunError(f"{self.path} has columns that differ from this run's: its header repeats {repeated}")
        if header != self.columns:
            # A run started before columns were added (the per-level curriculum columns at the
            # end; a reward term among the others, in a run branched from another with one more
            # term), or a branch with one term fewer than its source: its rows are laid out by
            # name, with empty cells for the new columns, and the columns only they have follow.
            self.columns += [c for c in header if c not in self.columns]
            where = {c: i for i, c in enumerate(header)}
            body = [[r[where[c]] if c in where and where[c] < len(r) else "" for c in self.columns] for r in body]
            header = list(self.columns)
        idx = header.index("iteration")
        kept = [r for r in body if r and int(r[idx]) <= keep_through]
        out = io.StringIO()
        w = csv.writer(out)
        w.writerow(header)
        w.writerows(kept)
        atomic_write_text(self.path, out.getvalue())

    def append(self, row: dict[str, Any]) -> None:
        """Write one row (missing or NaN values are left empty) and flush it."""
        self._writer.writerow([_cell(row.get(c)) for c in self.columns])
        self._file.flush()

    def close(self) -> None:
        """Close the file."""
        self._file.close()


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):  # numpy floats too: repr(np.float64(x)) is "np.float64(x)", so cast
        return "" if math.isnan(value) else repr(float(value))
    return str(value)
