"""Open `eval` recordings in Rerun (checked with rerun-sdk 0.46.1, `pip install -e '.[viz]'`).

    python -m stairdog.analysis.rerun_view results/eval/mcap/straight_L3.mcap          # convert, check, open
    python -m stairdog.analysis.rerun_view FILE.mcap --out FILE.rrd --no-open          # convert and check only
    python -m stairdog.analysis.rerun_view --write-blueprint assets/rerun/stairdog_eval.rbl

Rerun reads our MCAP directly (`rerun FILE.mcap`), but names the recording after the file, so no
saved layout applies to it. This converts it with `rerun mcap convert --application-id
stairdog_eval`, checks what Rerun made of it (`check`), and opens it with the shipped blueprint
(`assets/rerun/stairdog_eval.rbl`: one 3D view of the robot, stairs, goal and centerline, and the
URDF text beside it).

What Rerun 0.46.1 decodes, and what it does not: the robot from `/robot_description` (its URDF
importer builds every link's visual and collision geometry under `/go2`), the `/tf`
FrameTransforms as `Transform3D` over time, the joint states; but not foxglove `SceneUpdate`, so
the stairs (`/scene`), goal and centerline stay raw messages there, visible in Foxglove only.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

APPLICATION_ID = "stairdog_eval"
"""The application id recordings are converted under; the blueprint is saved for it."""
BLUEPRINT = Path(__file__).resolve().parents[3] / "assets" / "rerun" / "stairdog_eval.rbl"
"""The shipped blueprint."""
RERUN_VERSION = "0.46.1"
"""The rerun-sdk version this was checked with (pinned in the `viz` extra)."""


class RerunError(RuntimeError):
    """Rerun is missing, or a conversion or check failed."""


def rerun_exe() -> str:
    """The `rerun` command of the installed rerun-sdk."""
    exe = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if exe is None:
        raise RerunError(f"the rerun command is not installed: pip install -e '.[viz]' (rerun-sdk=={RERUN_VERSION})")
    return exe


def convert(mcap: str | Path, out: str | Path) -> Path:
    """`rerun mcap convert` under our application id; returns the .rrd path."""
    mcap, out = Path(mcap), Path(out)
    if not mcap.is_file():
        raise RerunError(f"{mcap}: no such recording")
    proc = subprocess.run(
        [rerun_exe(), "mcap", "convert", str(mcap), "--application-id", APPLICATION_ID, "-o", str(out)],
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0 or not out.is_file():
        raise RerunError(f"rerun mcap convert {mcap} failed: {proc.stderr[-2000:]}")
    return out


def components(rrd: str | Path) -> Counter[tuple[str, str]]:
    """Rows per (entity path, archetype:component) in a .rrd, from `rerun rrd print -v`."""
    proc = subprocess.run([rerun_exe(), "rrd", "print", "-v", str(rrd)], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RerunError(f"rerun rrd print {rrd} failed: {proc.stderr[-2000:]}")
    rows: Counter[tuple[str, str]] = Counter()
    chunk = re.compile(r"with (\d+) rows .* - (\S+) - data columns: \[(.*)\]")
    for line in proc.stdout.splitlines():
        m = chunk.search(line)
        if not m:
            continue
        n, entity = int(m.group(1)), m.group(2)
        for col in m.group(3).split():
            _, _, comp = col.partition("@")
            rows[(entity, comp)] += n
    return rows


def check(rrd: str | Path) -> dict[str, int]:
    """What a converted recording holds; raises RerunError unless the robot, its transforms over
    time and the URDF text are there. Returns counts: robot geometry entities, Transform3D rows,
    joint-state rows, and stairs decoded as 3D boxes (0 with Rerun 0.46.1)."""
    rows = components(rrd)
    geometry = {e for e, c in rows if "_geometries/" in e and c.endswith((":half_sizes", ":radii", ":lengths"))}
    tf_rows = max((n for (e, c), n in rows.items() if e == "/tf" and c == "Transform3D:translation"), default=0)
    joints = sum(n for (e, c), n in rows.items() if e == "/joint_states" and "JointStates" in c)
    urdf = sum(n for (e, c), n in rows.items() if e == "/robot_description" and c == "TextDocument:text")
    stairs = sum(n for (e, c), n in rows.items() if e.startswith("/scene") and c.startswith("Boxes3D"))
    found = {"robot_geometry_entities": len(geometry), "transform_rows": tf_rows, "joint_state_rows": joints, "urdf_text": urdf,
             "stair_boxes": stairs}
    missing = [k for k in ("robot_geometry_entities", "transform_rows", "urdf_text") if found[k] == 0]
    if missing:
        raise RerunError(f"{rrd}: Rerun made nothing of {', '.join(missing)} ({found})")
    return found


def write_blueprint(path: str | Path = BLUEPRINT) -> Path:
    """Save the layout `open` applies: a 3D view of everything but the raw channels, the URDF text."""
    import rerun.blueprint as rrb

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    view = rrb.Spatial3DView(
        origin="/",
        name="Go2 on the stairs",
        contents=["/go2/**", "/tf/**", "/scene/**", "/goal/**", "/centerline/**"],
    )
    text = rrb.TextDocumentView(origin="/robot_description", name="URDF")
    rrb.Blueprint(rrb.Horizontal(view, text, column_shares=[3, 1]), collapse_panels=True).save(APPLICATION_ID, str(path))
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m stairdog.analysis.rerun_view", description=__doc__.splitlines()[0])
    p.add_argument("mcap", nargs="?", type=Path, help="an eval recording (.mcap)")
    p.add_argument("--out", type=Path, help="the .rrd to write (default: next to the .mcap)")
    p.add_argument("--no-open", action="store_true", help="convert and check only")
    p.add_argument("--write-blueprint", type=Path, metavar="RBL", help="write the blueprint to RBL and exit")
    args = p.parse_args(argv)
    try:
        if args.write_blueprint:
            print(write_blueprint(args.write_blueprint))
            return 0
        if args.mcap is None:
            p.error("give a recording, or --write-blueprint")
        rrd = convert(args.mcap, args.out or args.mcap.with_suffix(".rrd"))
        found = check(rrd)
        print(f"{rrd}: " + ", ".join(f"{k} {v}" for k, v in found.items()))
        if found["stair_boxes"] == 0:
            print("note: Rerun does not decode foxglove SceneUpdate: the stairs, goal and centerline show in Foxglove only")
        if not args.no_open:
            blueprint = BLUEPRINT if BLUEPRINT.is_file() else write_blueprint(rrd.with_suffix(".rbl"))
            subprocess.run([rerun_exe(), str(rrd), str(blueprint)], check=False)
    except RerunError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
