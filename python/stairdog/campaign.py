"""`python -m stairdog.campaign`: a training campaign that accumulates across machines.

A campaign is one training run carried on, chunk by chunk, on whatever machine is at hand: a
working day starts it in the background with a wall-clock budget and ends by snapshotting it into
the repository, and the next day, on a fresh clone, `start` picks it up from that snapshot.

    python -m stairdog.campaign start    [--campaign NAME] [--budget-s S] [--nice N] [--threads T]
    python -m stairdog.campaign status   [--campaign NAME]
    python -m stairdog.campaign snapshot [--campaign NAME] [--stop] [--check]
    python -m stairdog.campaign stop     [--campaign NAME]
    python -m stairdog.campaign branch   --campaign NAME --from SOURCE [--at ITERATION]
    python -m stairdog.campaign adopt    --campaign NAME --from DIR [--machine TEXT]

(`tools/campaign.sh` is the same.) A campaign is a file `campaigns/<NAME>.toml` (see
`CampaignCfg`); `campaigns/current` names the default. `start` continues, in this order:
the run in `runs/<run>/` if it has a checkpoint (same machine, later the same day); else the
committed snapshot (a fresh clone: the run folder is rebuilt from it); else a fresh run from the
campaign's config. Either way it is `python -m stairdog.train --resume`, so the run keeps its
iteration and step counts, curriculum levels, optimizer, learning rate and RNG, and appends to
the same `metrics.csv`. The budget ends with SIGINT (the trainer saves and exits), and SIGKILL
two minutes later if it has not.

`snapshot` copies into the campaign's snapshot folder (committed; small files only):
`latest.pt` (the run's newest checkpoint), `milestones/model_<iter>.pt` (the first checkpoint
past each `milestone_env_steps`), `metrics.csv` (rows through the checkpoint's iteration, so a
resume from it appends cleanly), `config.toml`, `command.txt`, `sessions.csv` (one row per
`start`: machine, start and end steps, wall-clock), `checks.csv` (the quick test-stairs checks),
`curve.png`, and `README.md` with the campaign's table. `--check` first runs the quick test-stairs
check (`eval`, 20 episodes a cell) on the snapshot's checkpoint if the last check is older than
`check_every_env_steps`.

`branch` makes an A/B arm: campaign NAME's run starts as a copy of campaign SOURCE's at an
iteration (its run folder's `model_<it>.pt`, or the snapshot's milestone or `latest.pt`): the
weights, optimizer, learning rate, curriculum levels and RNG of that iteration, the metrics
through it, the shared history's milestones, and NAME's own config resolved, with every key that
differs from SOURCE's run printed and written into `command.txt`. `start --campaign NAME` then
continues it, so the two arms differ only in those keys.

`adopt` takes back a chunk of the run trained elsewhere (the GPU host: `tools/device_chunk.sh`
brings back `<run>/latest.pt` and `<run>/metrics.csv`) from copies of the run folder: DIR's
`latest.pt` becomes the run's newest checkpoint and DIR's `metrics.csv` its metrics. The chunk
must continue this run: its metrics agree with the run's up to the iteration it started from, and
the run's checkpoints past that iteration (local progress made meanwhile) are dropped. A session
row (the machine named, the chunk's threads, the time of adoption: the chunk's own start is not
known) and a line in `command.txt` (envs, threads, device of the chunk's checkpoint) record it.
The local trainer is stopped first if it runs; `start` then continues from the adopted checkpoint.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import datetime as dt
import errno
import io
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stairdog.metrics import merge_rows
from stairdog.runs import RunDir, atomic_write_bytes, atomic_write_text, load_checkpoint

CAMPAIGNS_DIR = Path("campaigns")
KILL_AFTER_S = 120
"""After the budget's SIGINT, the trainer gets this long to save before SIGKILL."""


class CampaignError(RuntimeError):
    """A campaign file, run or snapshot that cannot be used (the message says which and why)."""


@dataclass
class CampaignCfg:
    """One campaign: `campaigns/<name>.toml`. Paths are relative to the repository root."""

    config: str
    """Training config of the run's first start (later starts resume the run's own config)."""
    run: str
    """Run name: the run lives in `runs/<run>/`."""
    snapshot: str
    """Committed snapshot folder, e.g. `policies/stage1_pyramid/campaign`."""
    description: str = ""
    """One line: what this campaign trains and why."""
    milestone_env_steps: int = 5_000_000
    """Keep the first checkpoint past every multiple of this many env steps in `milestones/`."""
    check_every_env_steps: int = 2_000_000
    """`snapshot --check` runs the quick test-stairs check when the last one is this old."""
    check_terrains: str = "pyramid,straight"
    """Stair types of the quick check (comma-separated, as `eval --terrain`)."""
    check_levels: str = "1-4"
    """Test levels of the quick check (as `eval --levels`)."""
    check_episodes: int = 20
    """Episodes per stair type and level in the quick check."""
    budget_s: int = 9000
    """Default wall-clock budget of one `start`, s."""
    threads: int = 0
    """Env and torch threads per process (0: all cores)."""
    ranks: int = 1
    """Data-parallel processes (`torchrun --nproc-per-node`); 1 is one process. On a 2-core
    machine, 2 ranks of 1 thread each outrun one process of 2 threads (docs/perf.md)."""
    num_envs: int = 0
    """Envs per process, overriding the run's `runner.num_envs` (0: the run's). With `ranks`,
    `num_envs * ranks` = the run's envs keeps its batch and curriculum state as they were."""
    nice: int = 10
    """Niceness of the trainer, so builds and tests on the same cores stay responsive."""
    name: str = ""
    """Set from the file name."""


def repo_root() -> Path:
    """The repository root: the folder holding `campaigns/` above this package, else the cwd."""
    here = Path(__file__).resolve()
    for cand in [Path.cwd(), *here.parents]:
        if (cand / CAMPAIGNS_DIR).is_dir():
            return cand
    return Path.cwd()


def load_campaign(name: str | None, root: Path) -> CampaignCfg:
    """Read `campaigns/<name>.toml` (default: the name in `campaigns/current`); unknown keys and
    missing required ones are errors naming them."""
    folder = root / CAMPAIGNS_DIR
    if name is None:
        cur = folder / "current"
        if not cur.is_file():
            raise CampaignError(f"no --campaign given and no {cur} naming the current campaign")
        name = cur.read_text().strip()
    path = folder / f"{name}.toml"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []
        raise CampaignError(f"no campaign {name!r}: {path} does not exist (known: {', '.join(known) or 'none'})")
    try:
        doc = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: {e}") from e
    fields = {f.name: f for f in dataclasses.fields(CampaignCfg) if f.name != "name"}
    unknown = sorted(set(doc) - set(fields))
    if unknown:
        raise CampaignError(f"{path}: unknown key(s) {', '.join(unknown)} (known: {', '.join(fields)})")
    missing = [k for k in ("config", "run", "snapshot") if k not in doc]
    if missing:
        raise CampaignError(f"{path}: missing key(s) {', '.join(missing)}")
    for k, v in doc.items():
        want = type(getattr(CampaignCfg(config="", run="", snapshot=""), k))
        if not isinstance(v, want) or isinstance(v, bool) != (want is bool):
            raise CampaignError(f"{path}: {k} = {v!r} must be a {want.__name__}")
    cfg = CampaignCfg(**doc, name=name)
    for k in ("milestone_env_steps", "check_every_env_steps", "check_episodes", "budget_s"):
        if getattr(cfg, k) < 1:
            raise CampaignError(f"{path}: {k} must be >= 1, got {getattr(cfg, k)}")
    if cfg.threads < 0:
        raise CampaignError(f"{path}: threads must be >= 0, got {cfg.threads}")
    if cfg.ranks < 1:
        raise CampaignError(f"{path}: ranks must be >= 1, got {cfg.ranks}")
    if cfg.num_envs < 0:
        raise CampaignError(f"{path}: num_envs must be >= 0, got {cfg.num_envs}")
    return cfg


@dataclass
class Paths:
    """Where a campaign's files are."""

    root: Path
    cfg: CampaignCfg

    @property
    def run(self) -> RunDir:
        return RunDir(self.root / "runs" / self.cfg.run)

    @property
    def snap(self) -> Path:
        return self.root / self.cfg.snapshot

    @property
    def state(self) -> Path:
        """The campaign's own files on this machine, beside the run (a fresh run's folder must
        not exist before the trainer makes it)."""
        return self.root / "runs" / f"{self.cfg.run}.campaign"

    @property
    def pid_file(self) -> Path:
        return self.state / "pid"

    @property
    def log(self) -> Path:
        return self.state / "train.log"

    @property
    def sessions(self) -> Path:
        return self.state / "sessions.csv"


SESSION_COLUMNS = ["started_utc", "machine", "cores", "threads", "ranks", "budget_s", "start_iteration", "start_env_steps"]
CHECK_COLUMNS = ["iteration", "env_steps", "terrain", "level", "episodes", "success", "fall", "timeout"]


def machine() -> str:
    """CPU model of this machine, for the campaign table."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def running_pid(p: Paths) -> int | None:
    """The trainer's pid if the campaign's trainer is alive."""
    try:
        pid = int(p.pid_file.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        return pid
    # A reused pid belongs to another program: check that it is our trainer.
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return pid
    return pid if "stairdog.train" in cmd else None


def restore_from_snapshot(p: Paths) -> dict[str, Any] | None:
    """Rebuild `runs/<run>/` from the committed snapshot; its checkpoint, or None when there is
    none."""
    snap = p.snap
    if not (snap / "latest.pt").is_file():
        return None
    _, payload = load_checkpoint(snap / "latest.pt")  # a corrupt snapshot fails here, not mid-training
    run = p.run
    run.checkpoints.mkdir(parents=True, exist_ok=True)
    for name in ("config.toml", "command.txt", "metrics.csv"):
        if (snap / name).is_file():
            shutil.copyfile(snap / name, run.root / name)
    p.state.mkdir(parents=True, exist_ok=True)
    if (snap / "sessions.csv").is_file():
        shutil.copyfile(snap / "sessions.csv", p.sessions)
    if not run.config.is_file():
        raise CampaignError(f"snapshot {snap} has latest.pt but no config.toml")
    atomic_write_bytes(run.latest, (snap / "latest.pt").read_bytes())
    return payload


def autogroup_nice(path: str = "/proc/self/autogroup") -> int | None:
    """The niceness of a process's scheduler autogroup, read from `/proc/<pid>/autogroup`
    (`/autogroup-59 nice 0`); None where there is no such file or it says nothing we can read
    (kernels without autogroups, or sandboxes whose /proc shows the file empty)."""
    try:
        words = Path(path).read_text(encoding="ascii").split()
    except (OSError, UnicodeDecodeError):
        return None
    if len(words) == 3 and words[1] == "nice":
        try:
            return int(words[2])
        except ValueError:
            return None
    return None


def set_autogroup_nice(nice: int, path: str = "/proc/self/autogroup") -> bool:
    """Give the scheduler autogroup of a process (`/proc/<pid>/autogroup`) the niceness `nice`;
    whether it could. With autogroups (`kernel.sched_autogroup_enabled`) the CPU is shared between
    sessions before niceness counts, so a trainer in a session of its own needs its group niced,
    not only itself (docs/training.md, "Campaigns"). No such file: no autogroups, nothing to do.
    The kernel takes one such write per 100 ms from a process without CAP_SYS_ADMIN (EAGAIN), so a
    refused write is retried a few times. A group that cannot be read (`autogroup_nice` None) is
    left alone."""
    if autogroup_nice(path) is None:
        return False
    for _ in range(5):
        try:
            with open(path, "w", encoding="ascii") as f:
                f.write(f"{nice}\n")
            return True
        except OSError as e:
            if e.errno != errno.EAGAIN:
                return False
            time.sleep(0.12)
    return False


def start(
    p: Paths, budget_s: int, nice: int, threads: int, python: str = sys.executable, detach: bool = True
) -> subprocess.Popen[bytes]:
    """Start or continue the campaign's run in the background; returns the trainer's process
    (`timeout` around `python -m stairdog.train`)."""
    if (pid := running_pid(p)) is not None:
        raise CampaignError(f"campaign {p.cfg.name} is already running (pid {pid}); `status` shows it, `stop` ends it")
    run = p.run
    payload = None
    if run.latest.is_file():
        how = f"continuing {run.root} (local checkpoint)"
        _, payload = load_checkpoint(run.latest)
    elif (payload := restore_from_snapshot(p)) is not None:
        how = f"continuing from the snapshot {p.snap}"
    else:
        how = f"fresh run from {p.cfg.config}"
    if payload is not None:
        it, steps = int(payload["iteration"]), int(payload["env_steps"])
        train = ["-m", "stairdog.train", "--resume", str(run.root)]
    else:
        if not (p.root / p.cfg.config).is_file():
            raise CampaignError(f"campaign {p.cfg.name}: config {p.cfg.config} not found")
        if run.root.exists():
            # A fresh start that never reached its first checkpoint: start it over.
            shutil.rmtree(run.root)
        it, steps = 0, 0
        train = ["-m", "stairdog.train", "--config", p.cfg.config, "--run-name", p.cfg.run, "--runs-dir", str(p.root / "runs")]
    if threads:
        train += ["--threads", str(threads)]
    if p.cfg.num_envs:
        train += ["--num-envs", str(p.cfg.num_envs)]
    train += ["--max-iterations", str(10**9)]
    p.state.mkdir(parents=True, exist_ok=True)
    _append_csv(
        p.sessions,
        SESSION_COLUMNS,
        {
            "started_utc": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "machine": machine(),
            "cores": os.cpu_count(),
            "threads": threads or os.cpu_count(),
            "ranks": p.cfg.ranks,
            "budget_s": budget_s,
            "start_iteration": it,
            "start_env_steps": steps,
        },
    )
    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    if threads:
        env["OMP_NUM_THREADS"] = str(threads)
    # --foreground: timeout signals only the trainer, once (in its default mode it signals the
    # trainer and then the whole process group, and a second SIGINT stops the trainer mid-update).
    launch = [python]
    if p.cfg.ranks > 1:
        launch = [python, "-m", "torch.distributed.run", "--standalone", f"--nproc-per-node={p.cfg.ranks}"]
    cmd = ["nice", "-n", str(nice), "timeout", "--foreground", "--signal=INT", f"--kill-after={KILL_AFTER_S}", str(budget_s), *launch, *train]
    with open(p.log, "a", encoding="utf-8") as log:  # the trainer keeps its own copy of the fd
        log.write(f"\n== {dt.datetime.now().isoformat(timespec='seconds')} {how}: {' '.join(cmd)}\n")
        log.flush()
        proc = subprocess.Popen(
            cmd,
            cwd=p.root,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=detach,
        )
    if detach:  # the new session's group, which the trainer forked by `timeout` shares
        set_autogroup_nice(nice, f"/proc/{proc.pid}/autogroup")
    atomic_write_text(p.pid_file, f"{proc.pid}\n")
    print(f"campaign {p.cfg.name}: {how}; pid {proc.pid}, budget {budget_s} s; log {p.log}")
    return proc


def trainer_pid(pid: int) -> int:
    """The python trainer under `timeout`'s pid (`pid` itself when it has no child)."""
    try:
        kids = [int(k) for t in Path(f"/proc/{pid}/task").iterdir() for k in (t / "children").read_text().split()]
    except OSError:
        kids = []
    return kids[0] if kids else pid


def stop(p: Paths, wait_s: float = KILL_AFTER_S) -> bool:
    """SIGINT the trainer once (it finishes the env step or update it is in, saves a checkpoint
    and exits) and wait for it; False if it was not running."""
    pid = running_pid(p)
    if pid is None:
        return False
    # Signal the trainer itself, not `timeout`, which would pass the signal on twice.
    os.kill(trainer_pid(pid), signal.SIGINT)
    t0 = time.monotonic()
    while time.monotonic() - t0 < wait_s and running_pid(p) is not None:
        time.sleep(1.0)
    if running_pid(p) is not None:
        raise CampaignError(f"trainer pid {pid} did not stop within {wait_s:.0f} s")
    return True


def _read_csv(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _append_csv(path: Path, columns: list[str], row: dict[str, Any]) -> None:
    """Append `row`; a file written with fewer columns is rewritten with these (old rows get
    empty cells for the new ones)."""
    if path.is_file():
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            header, old = reader.fieldnames or [], list(reader)
        if header != columns:
            out = io.StringIO()
            w = csv.DictWriter(out, fieldnames=columns, restval="")
            w.writeheader()
            w.writerows({k: r.get(k, "") for k in columns} for r in old)
            atomic_write_text(path, out.getvalue())
    new = not path.is_file()
    with path.open("a", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        if new:
            w.writeheader()
        w.writerow(row)


def metrics_through(path: Path, iteration: int) -> str:
    """The text of `metrics.csv` with complete rows through `iteration` only (a row being written
    by the live trainer, or rows past the checkpoint, are left out)."""
    text = path.read_text(encoding="utf-8")
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return ""
    header, body = rows[0], rows[1:]
    idx = header.index("iteration")
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(header)
    w.writerows(r for r in body if r and int(r[idx]) <= iteration)
    return out.getvalue()


def snapshot(p: Paths, check: bool = False, eval_bin: str | None = None) -> dict[str, Any]:
    """Copy the run's newest checkpoint, metrics and curve into the snapshot folder; returns what
    was written (iteration, env steps, files)."""
    run = p.run
    if not run.latest.is_file():
        raise CampaignError(f"campaign {p.cfg.name}: no checkpoint in {run.checkpoints} to snapshot")
    data = run.latest.read_bytes()
    _, payload = load_checkpoint(run.latest)
    it, steps = int(payload["iteration"]), int(payload["env_steps"])
    snap = p.snap
    (snap / "milestones").mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(snap / "latest.pt", data)
    atomic_write_text(snap / "metrics.csv", metrics_through(run.metrics, it))
    for src in (run.config, run.command, p.sessions):
        if src.is_file():
            shutil.copyfile(src, snap / src.name)
    _keep_milestones(p, snap / "milestones")
    if check:
        run_check_if_due(p, it, steps, eval_bin)
    from stairdog.analysis.curve import plot_curve

    plot_curve(snap / "metrics.csv", snap / "curve.png", title=f"campaign {p.cfg.name}: {p.cfg.run}", window=10)
    atomic_write_text(snap / "README.md", campaign_table(p))
    return {"iteration": it, "env_steps": steps, "snapshot": str(snap)}


def _keep_milestones(p: Paths, out: Path) -> None:
    """Copy, for each multiple of `milestone_env_steps` reached, the first checkpoint past it
    (env steps per iteration read from metrics.csv: they change when ranks or envs do)."""
    steps_at = {int(r["iteration"]): int(float(r["env_steps"])) for r in _read_csv(p.run.metrics)}
    have = {f.name for f in out.glob("model_*.pt")}
    # Multiples already kept (a fresh clone has the snapshot's milestones, not their run files).
    covered = {steps_at[it] // p.cfg.milestone_env_steps for it in (_iteration(n) for n in have) if it in steps_at}
    best: dict[int, tuple[int, Path]] = {}
    for f in p.run.checkpoints.glob("model_*.pt"):
        it = _iteration(f.name)
        if it not in steps_at:
            continue
        k = steps_at[it] // p.cfg.milestone_env_steps
        if k >= 1 and k not in covered and (k not in best or it < best[k][0]):
            best[k] = (it, f)
    for _, (it, f) in sorted(best.items()):
        if f.name not in have:
            atomic_write_bytes(out / f.name, f.read_bytes())


def _flat(doc: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in doc.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def config_diff(old_text: str, new_text: str) -> list[str]:
    """`key: old -> new` for every key of two resolved configs that differs (missing: `-`), the
    run's own name and folder left out."""
    a, b = _flat(tomllib.loads(old_text)), _flat(tomllib.loads(new_text))
    keys = (set(a) | set(b)) - {"runner.run_name", "runner.runs_dir"}
    return [f"{k}: {a.get(k, '-')!r} -> {b.get(k, '-')!r}" for k in sorted(keys) if a.get(k) != b.get(k)]


def _branch_source(src: Paths, at: int | None) -> Path:
    """The source campaign's checkpoint of iteration `at` (None: its newest): from its run folder
    on this machine, else from its committed snapshot."""
    if at is None:
        for cand in (src.run.latest, src.snap / "latest.pt"):
            if cand.is_file():
                return cand
        raise CampaignError(f"campaign {src.cfg.name}: no checkpoint in {src.run.checkpoints} or {src.snap}")
    for cand in (src.run.checkpoints / f"model_{at}.pt", src.snap / "milestones" / f"model_{at}.pt"):
        if cand.is_file():
            return cand
    # A snapshot's latest.pt is the only copy of its iteration on a fresh clone.
    for cand in (src.run.latest, src.snap / "latest.pt"):
        if cand.is_file() and int(load_checkpoint(cand)[1]["iteration"]) == at:
            return cand
    have = sorted({_iteration(f.name) for d in (src.run.checkpoints, src.snap / "milestones") for f in d.glob("model_*.pt")})
    raise CampaignError(f"campaign {src.cfg.name}: no checkpoint of iteration {at} (have: {', '.join(map(str, have)) or 'none'})")


def branch(p: Paths, src: Paths, at: int | None = None) -> dict[str, Any]:
    """Start campaign `p`'s run as a branch of campaign `src`'s at iteration `at` (None: its
    newest checkpoint): the same weights, optimizer, learning rate, curriculum levels and RNG,
    the metrics through that iteration, and `p`'s own config, so that `start` continues it and
    the A/B arms differ only in what the two configs do. Returns the iteration, env steps and the
    config keys that differ from the source run's."""
    if p.run.root.exists():
        raise CampaignError(f"campaign {p.cfg.name}: its run {p.run.root} already exists; a branch makes a new run")
    if p.cfg.name == src.cfg.name or p.cfg.run == src.cfg.run:
        raise CampaignError(f"campaign {p.cfg.name}: a branch needs another campaign and run than its source")
    ckpt = _branch_source(src, at)
    _, payload = load_checkpoint(ckpt)
    it, steps = int(payload["iteration"]), int(payload["env_steps"])
    metrics = next((m for m in (src.run.metrics, src.snap / "metrics.csv") if m.is_file()), None)
    if metrics is None:
        raise CampaignError(f"campaign {src.cfg.name}: no metrics.csv in {src.run.root} or {src.snap}")
    text = metrics_through(metrics, it)
    body = list(csv.DictReader(io.StringIO(text)))
    last = body[-1].get("iteration", "") if body else ""
    if last != str(it):
        raise CampaignError(f"{metrics}: ends at iteration {last or 'none'}, not the branch point {it}")
    src_config = next((c for c in (src.run.config, src.snap / "config.toml") if c.is_file()), None)
    if src_config is None:
        raise CampaignError(f"campaign {src.cfg.name}: no config.toml in {src.run.root} or {src.snap}")

    # The branch's config, resolved as the trainer resolves a fresh run's (the env writes its
    # tables, then the learner's), with the source's run folder.
    from stairdog.config import ConfigError, load_config, resolved_config_text
    from stairdog.train import native_env

    cfg_path = p.root / p.cfg.config
    try:
        cfg = load_config(cfg_path)
        env = native_env(str(cfg.path), 1, seed=0, threads=1)
    except (ConfigError, ValueError) as e:
        raise CampaignError(f"campaign {p.cfg.name}: {e}") from e
    old_text = src_config.read_text(encoding="utf-8")
    # What `start` and the command line set on the source run (its folder, iteration cap, threads,
    # device) carries over; every other key comes from the branch's config.
    src_runner = tomllib.loads(old_text).get("runner", {})
    carried = {k: src_runner[k] for k in ("runs_dir", "max_iterations", "threads", "device") if k in src_runner}
    runner = dataclasses.replace(cfg.runner, run_name=p.cfg.run, **carried)
    new_text = resolved_config_text(env.config_toml, cfg.ppo, runner)
    # The source's config resolved by this code too, so that a key added since it was written
    # (there at its default) is not listed as a difference.
    try:
        src_cfg = load_config(src_config)
        src_env = native_env(str(src_config), 1, seed=0, threads=1)
    except (ConfigError, ValueError) as e:
        raise CampaignError(f"campaign {src.cfg.name}: {src_config}: {e}") from e
    diff = config_diff(resolved_config_text(src_env.config_toml, src_cfg.ppo, src_cfg.runner), new_text)

    run = p.run
    run.checkpoints.mkdir(parents=True)
    data = ckpt.read_bytes()
    atomic_write_bytes(run.checkpoints / f"model_{it}.pt", data)
    atomic_write_bytes(run.latest, data)
    # The shared history's milestones, so that the branch's snapshot keeps them too.
    for m in (src.snap / "milestones").glob("model_*.pt"):
        if 0 < _iteration(m.name) < it:
            shutil.copyfile(m, run.checkpoints / m.name)
    atomic_write_text(run.metrics, text)
    atomic_write_text(run.config, new_text)
    lines = [f"# branched from campaign {src.cfg.name} ({ckpt}) at iteration {it}, {steps} env steps, by `python -m stairdog.campaign branch`"]
    lines += [f"#   {d}" for d in diff] or ["#   (no config key differs: a replicate)"]
    atomic_write_text(run.command, "\n".join(lines) + "\n")
    return {"iteration": it, "env_steps": steps, "from": str(ckpt), "run": str(run.root), "differs": diff}


def shared_history_end(ours: list[dict[str, str]], theirs: list[dict[str, str]]) -> int:
    """The last iteration up to which two metrics.csv histories are the same row for row (0 if
    none): where a chunk trained elsewhere began. Whole rows are compared, not env steps alone,
    since a local run with the chunk's env count makes the same env steps per iteration (the
    512-env arm of 2026-12-24, whose adoption was first logged as starting 6 iterations late)."""
    mine = {r["iteration"]: r for r in ours}
    end = 0
    for r in theirs:
        if mine.get(r["iteration"]) != r:
            break
        end = int(r["iteration"])
    return end


def adopt(p: Paths, src: Path, machine_text: str = "elsewhere") -> dict[str, Any]:
    """Make the checkpoint and metrics of a chunk trained elsewhere (`src/latest.pt`,
    `src/metrics.csv`) the run's own; returns the chunk's first and last iterations and the local
    checkpoints dropped. Stops the local trainer first if it is running, and snapshots the
    adopted state (`snapshot`) for an immediate commit."""
    ckpt, metrics = src / "latest.pt", src / "metrics.csv"
    for f in (ckpt, metrics):
        if not f.is_file():
            raise CampaignError(f"adopt: {f} not found (expected latest.pt and metrics.csv of the chunk)")
    run = p.run
    if not run.metrics.is_file() or not run.latest.is_file():
        raise CampaignError(f"campaign {p.cfg.name}: no run in {run.root} to adopt a chunk into")
    try:
        _, payload = load_checkpoint(ckpt)
    except Exception as e:
        raise CampaignError(f"adopt: {e}") from e
    it, steps = int(payload["iteration"]), int(payload["env_steps"])
    text = metrics_through(metrics, it)
    theirs = list(csv.DictReader(io.StringIO(text)))
    if not theirs or theirs[-1].get("iteration") != str(it):
        raise CampaignError(f"adopt: {metrics} does not reach the checkpoint's iteration {it}")
    start_it = shared_history_end(_read_csv(run.metrics), theirs)
    if start_it == 0 or start_it >= it:
        raise CampaignError(
            f"adopt: {metrics} does not continue {run.metrics} (shared history ends at iteration {start_it}, the chunk's checkpoint is {it})"
        )
    start_steps = int(next(r["env_steps"] for r in theirs if int(r["iteration"]) == start_it))
    if stop(p):  # after the checks: a chunk that does not fit leaves the local trainer running
        print(f"campaign {p.cfg.name}: stopped the local trainer")
    dropped = sorted(f.name for f in run.checkpoints.glob("model_*.pt") if _iteration(f.name) > start_it)
    for name in dropped:
        (run.checkpoints / name).unlink()
    data = ckpt.read_bytes()
    atomic_write_bytes(run.checkpoints / f"model_{it}.pt", data)
    atomic_write_bytes(run.latest, data)
    atomic_write_text(run.metrics, text)
    chunk_runner = payload.get("runner") or {}
    envs, threads, device = (chunk_runner.get(k, "") for k in ("num_envs", "threads", "device"))
    with run.command.open("a", encoding="utf-8") as f:
        f.write(
            f"# iterations {start_it + 1}-{it} trained on {machine_text} ({envs} envs, {threads} threads, device {device}), "
            f"adopted from {src} by `python -m stairdog.campaign adopt`\n"
        )
    p.state.mkdir(parents=True, exist_ok=True)
    _append_csv(
        p.sessions,
        SESSION_COLUMNS,
        {
            "started_utc": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "machine": machine_text,
            "cores": "",
            "threads": threads,
            "ranks": 1,
            "budget_s": "",
            "start_iteration": start_it,
            "start_env_steps": start_steps,
        },
    )
    # The chunk is the campaign's costliest state (minutes of a GPU host), so it goes into the
    # snapshot at once: a commit now keeps it should this machine go before the session's last
    # snapshot (the twenty-sixth session's chunk was lost that way).
    snap = snapshot(p)
    return {
        "from_iteration": start_it,
        "iteration": it,
        "env_steps": steps,
        "num_envs": envs,
        "dropped": dropped,
        "snapshot": snap["snapshot"],
    }


def _iteration(name: str) -> int:
    """`model_<it>.pt` -> it (-1 for another name)."""
    try:
        return int(Path(name).stem.split("_")[1])
    except (IndexError, ValueError):
        return -1


def run_check_if_due(p: Paths, it: int, steps: int, eval_bin: str | None) -> bool:
    """The quick test-stairs check on the snapshot's checkpoint, when due; appends to checks.csv."""
    checks = _read_csv(p.snap / "checks.csv")
    last = max((int(r["env_steps"]) for r in checks), default=-(10**18))
    if checks and steps - last < p.cfg.check_every_env_steps:
        return False
    tmp = p.state / "check"
    tmp.mkdir(exist_ok=True)
    onnx = tmp / f"model_{it}.onnx"
    exp = subprocess.run([sys.executable, "-m", "stairdog.export", str(p.snap / "latest.pt"), "--out", str(onnx)], cwd=p.root,
                         capture_output=True, text=True)
    if exp.returncode != 0:
        raise CampaignError(f"the quick check's export failed: {exp.stderr.strip()[-1500:]}")
    out = tmp / f"eval_{it}"
    cmd = [eval_bin] if eval_bin else ["cargo", "run", "--release", "--quiet", "--bin", "eval", "--"]
    cmd += [
        "--policy",
        str(onnx),
        "--terrain",
        p.cfg.check_terrains,
        "--levels",
        p.cfg.check_levels,
        "--episodes",
        str(p.cfg.check_episodes),
        "--record",
        "0",
        "--out",
        str(out),
    ]
    proc = subprocess.run(["nice", "-n", "5", *cmd], cwd=p.root, capture_output=True, text=True)
    if proc.returncode != 0:
        hint = " (an eval binary older than the run's config? rebuild it: cargo build --release --bin eval)"
        raise CampaignError(f"the quick check's eval failed{hint}: {proc.stderr.strip()[-1500:]}")
    rows = _read_csv(out / "metrics.csv")
    if not rows:
        raise CampaignError(f"eval wrote no rows to {out / 'metrics.csv'}")
    for r in rows:
        n = int(r["episodes"])
        _append_csv(
            p.snap / "checks.csv",
            CHECK_COLUMNS,
            {
                "iteration": it,
                "env_steps": steps,
                "terrain": r["terrain"],
                "level": r["level"],
                "episodes": n,
                "success": r["success_rate"],
                "fall": f"{int(r['falls']) / n:.3f}",
                "timeout": f"{int(r['timeouts']) / n:.3f}",
            },
        )
    return True


def _f(s: str | None) -> float:
    try:
        return float(s) if s not in (None, "") else float("nan")
    except ValueError:
        return float("nan")


def campaign_table(p: Paths) -> str:
    """The campaign's README: its sessions, and per ~window of env steps the mean level, the goal
    and fall rates of ended episodes per level, and the quick checks."""
    cfg = p.cfg
    rows = _read_csv(p.snap / "metrics.csv")
    sessions = _read_csv(p.snap / "sessions.csv")
    checks = _read_csv(p.snap / "checks.csv")
    out = [f"# Campaign `{cfg.name}`: run `{cfg.run}`", ""]
    if cfg.description:
        out += [cfg.description, ""]
    out += [
        f"Config of the first start: `{cfg.config}`. Continue it with `tools/campaign.sh start` "
        f"(`campaigns/{cfg.name}.toml`); this folder is written by `tools/campaign.sh snapshot`.",
        "",
        "## Sessions",
        "",
        "| started (UTC) | machine | threads x ranks | budget, s | from iteration | from env steps | to env steps | wall-clock, s |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    ends = [int(s["start_env_steps"]) for s in sessions[1:]] + [int(_f(rows[-1]["env_steps"])) if rows else 0]
    for s, end in zip(sessions, ends):
        it0 = int(s["start_iteration"])
        seg = [r for r in rows if it0 < int(r["iteration"]) and _f(r["env_steps"]) <= end]
        wall = (_f(seg[-1]["wall_s"]) - (_f(rows[it0 - 1]["wall_s"]) if it0 >= 1 and len(rows) >= it0 else 0.0)) if seg else 0.0
        out.append(
            f"| {s['started_utc']} | {s['machine']} | {s['threads']} x {s.get('ranks') or 1} | {s['budget_s']} | {it0} | "
            f"{int(s['start_env_steps']):,} | {end:,} | {wall:,.0f} |"
        )
    if rows:
        levels = sorted(int(c.rsplit("_", 1)[1]) for c in rows[0] if c.startswith("curriculum/ended_level_"))
        out += ["", "## Training, per window of env steps", ""]
        out.append(
            "Ended episodes in the window, the share that reached the goal and that fell, the mean level at the "
            "window's end, and per level goals / falls (share of that level's ended episodes; blank: none ended)."
        )
        out.append("")
        head = "| env steps (M) | wall, h | episodes | goals | falls | level | " + " | ".join(f"L{lv}" for lv in levels) + " |"
        out += [head, "|" + "---|" * (6 + len(levels))]
        window = max(1, round(len(rows) / 12))
        for a in range(0, len(rows), window):
            seg = rows[a : a + window]
            m = _merged(seg)
            cells = [
                f"{m[f'curriculum/success_level_{lv}']:.2f} / {m[f'curriculum/fall_level_{lv}']:.2f}"
                if m[f"curriculum/ended_level_{lv}"] > 0
                else ""
                for lv in levels
            ]
            x0 = _f(rows[a - 1]["env_steps"]) / 1e6 if a else 0.0  # the window starts where the last ended
            x1 = _f(seg[-1]["env_steps"]) / 1e6
            out.append(
                f"| {x0:.2f}-{x1:.2f} | {_f(seg[-1]['wall_s']) / 3600:.2f} | {m['episode/count']:.0f} | "
                f"{m['episode/success']:.2f} | {m['episode/fall']:.2f} | "
                f"{_f(seg[-1]['curriculum/mean_level']):.2f} | " + " | ".join(cells) + " |"
            )
    out += ["", "## Quick test-stairs checks", ""]
    if checks:
        out.append(
            f"`eval --terrain {cfg.check_terrains} --levels {cfg.check_levels} --episodes {cfg.check_episodes}` on the "
            "checkpoint of that moment: success / falls per cell."
        )
        out.append("")
        cells = sorted({(r["terrain"], int(r["level"])) for r in checks})
        out.append("| env steps (M) | " + " | ".join(f"{t} L{lv}" for t, lv in cells) + " |")
        out.append("|" + "---|" * (1 + len(cells)))
        for steps in sorted({int(r["env_steps"]) for r in checks}):
            at = {(r["terrain"], int(r["level"])): r for r in checks if int(r["env_steps"]) == steps}
            vals = [f"{_f(at[c]['success']):.0%} / {_f(at[c]['fall']):.0%}" if c in at else "" for c in cells]
            out.append(f"| {steps / 1e6:.1f} | " + " | ".join(vals) + " |")
    else:
        out.append("None yet (`tools/campaign.sh snapshot --check`).")
    out += ["", "![curve](curve.png)", ""]
    return "\n".join(out)


def _merged(rows: list[dict[str, str]]) -> dict[str, Any]:
    """metrics.csv rows (text) as one: `stairdog.metrics.merge_rows`, episode-weighted."""
    return merge_rows([{k: _f(v) for k, v in r.items()} for r in rows])


def status(p: Paths) -> dict[str, Any]:
    """Whether the trainer runs, and the run's last metrics row."""
    pid = running_pid(p)
    rows = _read_csv(p.run.metrics)
    last = rows[-1] if rows else {}
    recent = _merged(rows[-20:]) if rows else {}
    return {
        "campaign": p.cfg.name,
        "run": str(p.run.root),
        "running": pid is not None,
        "pid": pid,
        "iteration": int(last["iteration"]) if last else None,
        "env_steps": int(last["env_steps"]) if last else None,
        "env_steps_per_s": round(_f(last.get("perf/env_steps_per_s")), 1) if last else None,
        "mean_level": round(_f(last.get("curriculum/mean_level")), 3) if last else None,
        "goal_rate_last_20": round(recent["episode/success"], 3) if rows else None,
        "fall_rate_last_20": round(recent["episode/fall"], 3) if rows else None,
        "snapshot": str(p.snap),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m stairdog.campaign", description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=["start", "status", "snapshot", "stop", "branch", "adopt"])
    ap.add_argument("--campaign", help="campaigns/<NAME>.toml (default: the name in campaigns/current)")
    ap.add_argument("--budget-s", type=int, help="start: wall-clock budget, s (default: the campaign's budget_s)")
    ap.add_argument("--nice", type=int, help="start: niceness (default: the campaign's)")
    ap.add_argument("--threads", type=int, help="start: env and torch threads (default: the campaign's; 0 all cores)")
    ap.add_argument("--stop", action="store_true", help="snapshot: stop the trainer first (it saves a checkpoint)")
    ap.add_argument("--check", action="store_true", help="snapshot: run the quick test-stairs check when due")
    ap.add_argument("--eval-bin", help="snapshot --check: the eval binary (default: cargo run --release --bin eval)")
    ap.add_argument("--foreground", action="store_true", help="start: wait for the trainer (for tests and scripts)")
    ap.add_argument("--from", dest="source", help="branch: the source campaign whose run --campaign's run branches from; adopt: the folder with the chunk's latest.pt and metrics.csv")
    ap.add_argument("--machine", default="elsewhere", help="adopt: where the chunk ran, for sessions.csv (default: elsewhere)")
    ap.add_argument("--at", type=int, help="branch: the source's iteration (default: its newest checkpoint)")
    args = ap.parse_args(argv)
    try:
        root = repo_root()
        p = Paths(root, load_campaign(args.campaign, root))
        if args.action == "start":
            budget = args.budget_s if args.budget_s is not None else p.cfg.budget_s
            if budget < 1:
                raise CampaignError(f"--budget-s must be >= 1, got {budget}")
            threads = p.cfg.threads if args.threads is None else args.threads
            proc = start(p, budget, p.cfg.nice if args.nice is None else args.nice, threads, detach=not args.foreground)
            if args.foreground:
                return proc.wait()
        elif args.action == "status":
            print(json.dumps(status(p), indent=2))
        elif args.action == "stop":
            print("stopped" if stop(p) else "not running")
        elif args.action == "adopt":
            if not args.source:
                raise CampaignError("adopt needs --from DIR (the chunk's latest.pt and metrics.csv)")
            info = adopt(p, Path(args.source), args.machine)
            print(json.dumps(info, indent=2))
            print(f"snapshot written; commit it now: git add {info['snapshot']} && git commit", file=sys.stderr)
        elif args.action == "branch":
            if not args.source:
                raise CampaignError("branch needs --from SOURCE_CAMPAIGN")
            print(json.dumps(branch(p, Paths(root, load_campaign(args.source, root)), args.at), indent=2))
        else:
            if args.stop:
                stop(p)
            print(json.dumps(snapshot(p, check=args.check, eval_bin=args.eval_bin), indent=2))
    except CampaignError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
