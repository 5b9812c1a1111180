"""Sim-to-sim: the shipped policies in MuJoCo, under `eval`'s protocol.

    python -m stairdog.sim2sim [--policy FILE.onnx] [--terrain straight,lshaped,spiral]
        [--levels 1-6] [--episodes 50] [--seed 0] [--timestep 0.002]
        [--integrator implicitfast] [--cone elliptic] [--out results/sim2sim] [--compare DIR]
        [--record K] [--with-rapier]

Only the physics changes. The cells, terrains, episode starts and goals, the observation, the
end rules (fall, time-out, goal reached) and the six metrics are `eval`'s own, from the Rust
crates through `stairdog._native.Sim2SimCell`: each control step, MuJoCo integrates the robot
(the project's URDF, compiled by MuJoCo) on the terrain's own collider pieces (boxes, and convex
hulls as MuJoCo meshes) with the policy's PD law and DC-motor torque-speed clip (the Rust
actuator, called every MuJoCo step), and the resulting state goes back to the Rust env for the
observation, reward, end rules and statistics. `--compare DIR` puts the results next to an
`eval` result (its metrics.csv) with each side's 95 % interval and the difference.
`--record K` writes each cell's first K episodes to `OUT/mcap/<type>_L<level>.mcap` with
`eval --record`'s topics and MuJoCo's body poses (with `--with-rapier`, eval's own recordings of
the same episodes go to `OUT/rapier/<type>/mcap/`), so the two replays open side by side in
Foxglove.

Without `--policy`, each stair type gets what `eval` gives it: `policies/stage2_<type>.onnx`
where it exists, else `policies/stage1_pyramid.onnx`. Needs `pip install 'stairdog[bench]'`
(mujoco).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from stairdog.bench import import_mujoco, mujoco_robot_spec, terrain_friction
from stairdog.evaluation import ALL_TERRAINS as DEFAULT_TERRAINS
from stairdog.evaluation import parse_levels

GROUPS = ("base", "head", "hip", "thigh", "calf", "foot")
"""Contact groups, in the order of the codes of `RobotGeoms.group` (`-1`: not the robot)."""



@dataclass(frozen=True)
class PhysicsOptions:
    """MuJoCo's side of the comparison."""

    timestep_s: float = 0.002
    """MuJoCo time step, s; must divide the 20 ms control step."""
    integrator: str = "implicitfast"
    """`euler`, `implicit`, `implicitfast` or `rk4`."""
    cone: str = "elliptic"
    """Friction cone: `elliptic` (with impratio 100, MuJoCo Menagerie's Go2 setting) or
    `pyramidal` (MuJoCo's default; feet creep under sideways load, see stairdog.bench)."""

    def substeps(self, control_dt_s: float) -> int:
        """MuJoCo steps per control step."""
        k = round(control_dt_s / self.timestep_s)
        if k < 1 or abs(k * self.timestep_s - control_dt_s) > 1e-6:
            raise ValueError(
                f"--timestep {self.timestep_s} s does not divide the control step of {control_dt_s} s"
            )
        return k


@dataclass
class RobotGeoms:
    """How MuJoCo's geoms map to the robot's contact groups."""

    group: np.ndarray
    """int [ngeom]: index into GROUPS, or -1 for terrain geoms."""
    leg: np.ndarray
    """int [ngeom]: leg 0-3, or -1 (trunk, head, terrain)."""
    wall: np.ndarray
    """bool [ngeom]: a terrain wall piece."""
    feet: list[int]
    """The foot sphere geom of each leg."""


class Scene:
    """MuJoCo's model of one terrain of a `Sim2SimCell` with the robot, and where the robot's
    joints, actuators and feet are in it (shared by every episode on that terrain)."""

    def __init__(self, cell: Any, env: int, opts: PhysicsOptions) -> None:
        mujoco = import_mujoco()
        self.mujoco = mujoco
        self.model = build_model(cell, env, opts)
        self.geoms = robot_geoms(self.model, cell)
        names = cell.joint_names
        self.qadr = np.array([self.model.joint(n).qposadr[0] for n in names])
        self.vadr = np.array([self.model.joint(n).dofadr[0] for n in names])
        self.act = np.array([self.model.actuator(n).id for n in names])
        self.base = self.model.body("base").id
        self.bodies = np.array([self.model.body(n).id for n in cell.body_names])
        self.substeps = opts.substeps(cell.step_dt)
        self.control_dt = float(cell.step_dt)


class MujocoRobot:
    """One episode's robot in a `Scene`."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.data = scene.mujoco.MjData(scene.model)

    def place(self, state: dict[str, np.ndarray]) -> None:
        """Set the robot to a state of `Sim2SimCell.state` (world-frame velocities)."""
        sc, d = self.scene, self.data
        mj, m = sc.mujoco, sc.model
        mj.mj_resetData(m, d)
        x, y, z, w = (float(v) for v in state["base_quat"])
        d.qpos[0:3] = state["base_pos"]
        d.qpos[3:7] = [w, x, y, z]
        d.qpos[sc.qadr] = state["q"]
        # A free joint's velocity: linear of the body origin in the world frame, angular in the
        # body frame (the world angular velocity turned by the inverse orientation).
        inverse = np.zeros(4)
        mj.mju_negQuat(inverse, np.array([w, x, y, z]))
        d.qvel[0:3] = state["lin_vel_w"]
        mj.mju_rotVecQuat(d.qvel[3:6], np.asarray(state["ang_vel_w"], dtype=np.float64), inverse)
        d.qvel[sc.vadr] = state["qd"]
        mj.mj_forward(m, d)

    def body_poses(self) -> np.ndarray:
        """float32 [bodies, 7]: world position and x-y-z-w orientation of each body frame of
        `Sim2SimCell.body_names` (what a recorded step carries)."""
        d, ids = self.data, self.scene.bodies
        q = d.xquat[ids]
        return np.concatenate([d.xpos[ids], q[:, 1:4], q[:, 0:1]], axis=1).astype(np.float32)

    def refresh(self) -> None:
        """Bring the body frames, geom positions and body velocities up to the current qpos and
        qvel: `mj_step` computes them before it integrates, so after a step they are one MuJoCo
        step old (2 ms; the base position by up to 3.1 mm in tests/test_sim2sim.py's recorded cell)."""
        sc, d = self.scene, self.data
        sc.mujoco.mj_kinematics(sc.model, d)
        sc.mujoco.mj_comPos(sc.model, d)
        sc.mujoco.mj_comVel(sc.model, d)

    def read(self) -> dict[str, Any]:
        """The base pose, velocities (world frame, of the base frame origin), joints and feet,
        all of the current state (`control_step` refreshes the frames after its last step)."""
        sc, d = self.scene, self.data
        mj = sc.mujoco
        vel = np.zeros(6)
        mj.mj_objectVelocity(sc.model, d, mj.mjtObj.mjOBJ_XBODY, sc.base, vel, 0)  # the body frame, not its inertial one
        w, x, y, z = d.qpos[3:7]
        f32 = np.float32
        return {
            "base_pos": d.qpos[0:3].astype(f32),
            "base_quat": np.array([x, y, z, w], dtype=f32),
            "lin_vel_w": vel[3:6].astype(f32),
            "ang_vel_w": vel[0:3].astype(f32),
            "q": d.qpos[sc.qadr].astype(f32),
            "qd": d.qvel[sc.vadr].astype(f32),
            "foot_pos": d.geom_xpos[sc.geoms.feet].reshape(-1).astype(f32),
        }

    def control_step(self, cell: Any, targets: np.ndarray) -> dict[str, Any]:
        """Run one control step towards `targets` (the Rust actuator's torque at every MuJoCo
        step); returns the state dict `Sim2SimCell.step` takes: contacts OR'ed over the steps,
        power and squared torque averaged, as the Rapier world reports them."""
        sc, d = self.scene, self.data
        mj, m, g = sc.mujoco, sc.model, sc.geoms
        qd0 = d.qvel[sc.vadr].astype(np.float32)
        touched = np.zeros((len(GROUPS), 4), dtype=bool)
        wall = False
        power = abs_power = tau_sq = 0.0
        tau = np.zeros(12, dtype=np.float32)
        finite = True
        for _ in range(sc.substeps):
            q = d.qpos[sc.qadr].astype(np.float32)
            qd = d.qvel[sc.vadr].astype(np.float32)
            tau = cell.torques(targets, q, qd)
            d.ctrl[sc.act] = tau
            mj.mj_step(m, d)
            if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
                finite = False
                break
            t64 = tau.astype(np.float64)
            p = t64 * d.qvel[sc.vadr]
            power += float(p.sum())
            abs_power += float(np.abs(p).sum())
            tau_sq += float(t64 @ t64)
            for k in range(d.ncon):
                a, b = d.contact.geom1[k], d.contact.geom2[k]
                r, t = (a, b) if g.group[a] >= 0 else (b, a)
                if g.group[r] < 0 or g.group[t] >= 0:
                    continue
                touched[g.group[r], max(g.leg[r], 0)] = True
                wall |= bool(g.wall[t])
        k = float(sc.substeps)
        self.refresh()
        s = self.read()
        if not finite:
            s["base_pos"] = np.full(3, np.nan, dtype=np.float32)
        s.update(
            tau=tau.astype(np.float32),
            qdd=((s["qd"] - qd0) / sc.control_dt).astype(np.float32),
            power_w=power / k,
            abs_power_w=abs_power / k,
            tau_sq=tau_sq / k,
            feet=touched[GROUPS.index("foot")].copy(),
            calves=touched[GROUPS.index("calf")].copy(),
            thighs=touched[GROUPS.index("thigh")].copy(),
            hips=touched[GROUPS.index("hip")].copy(),
            base=bool(touched[GROUPS.index("base")].any()),
            head=bool(touched[GROUPS.index("head")].any()),
            wall=wall,
        )
        return s


def build_model(cell: Any, env: int, opts: PhysicsOptions) -> Any:
    """MuJoCo's model of env `env`'s current terrain with the robot: the URDF text the Rapier
    model was built from, one body per URDF link (so every geom keeps its link's contact group),
    inertias as written, a free base, a torque motor per joint, and every terrain piece; robot
    geoms collide with the terrain only, as in Rapier."""
    mujoco = import_mujoco()
    spec = mujoco_robot_spec(
        cell.urdf_text, opts.timestep_s, cell.gravity_m_s2, cell.friction, fuse_static=False,
        integrator=opts.integrator, cone=opts.cone,
    )
    friction = terrain_friction(cell.friction)
    for k, p in enumerate(cell.terrain_pieces(env)):
        x, y, z, w = p["quat"]
        common = dict(pos=list(p["pos"]), quat=[w, x, y, z], contype=0, conaffinity=1, friction=friction)
        name = f"{'wall' if p['wall'] else 'ground'}_{k}"
        if p["shape"] == "box":
            spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=list(p["half_extents"]), **common)
        else:
            mesh = spec.add_mesh(name=f"hull_{k}")
            mesh.uservert = [float(c) for pt in p["points"] for c in pt]
            spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"hull_{k}", **common)
    for name in cell.joint_names:
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gainprm[0] = 1.0  # ctrl is the joint torque, N m (computed by the Rust actuator)
    model = spec.compile()
    if model.nu != 12 or model.nv != 18:
        raise RuntimeError(f"MuJoCo model has nu={model.nu}, nv={model.nv}; expected 12 and 18")
    return model


def robot_geoms(model: Any, cell: Any) -> RobotGeoms:
    """Contact group, leg and wall flag of every geom of `model`, from the cell's link table."""
    mujoco = import_mujoco()
    by_link = {link: (GROUPS.index(group), leg) for link, group, leg in cell.link_groups}
    n = model.ngeom
    group = np.full(n, -1, dtype=np.int64)
    leg = np.full(n, -1, dtype=np.int64)
    wall = np.zeros(n, dtype=bool)
    feet = [-1] * 4
    for g in range(n):
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) or ""
        if model.geom_bodyid[g] == 0:
            wall[g] = (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith("wall_")
            continue
        if body not in by_link:
            raise RuntimeError(f"MuJoCo geom {g} on link {body!r}, which has no collision shape in our model")
        group[g], leg[g] = by_link[body]
        if group[g] == GROUPS.index("foot"):
            feet[leg[g]] = g
    if min(feet) < 0:
        raise RuntimeError(f"MuJoCo model: no foot geom for legs {[i for i, f in enumerate(feet) if f < 0]}")
    return RobotGeoms(group=group, leg=leg, wall=wall, feet=feet)


def run_cell(policy: Any, cell: Any, opts: PhysicsOptions, progress: Any = None) -> str:
    """Run every episode of `cell` in MuJoCo, all envs in lockstep (one policy batch a control
    step); returns the cell's JSON (`Sim2SimCell.finish`)."""
    scenes: dict[int, Scene] = {}

    def robot_for(i: int) -> MujocoRobot:
        tid = cell.terrain_id(i)
        if tid not in scenes:
            scenes[tid] = Scene(cell, i, opts)
        r = MujocoRobot(scenes[tid])
        r.place(cell.state(i))
        return r

    active = [i for i in range(cell.num_envs) if cell.remaining(i) > 0]
    robots = {i: robot_for(i) for i in active}
    obs = {i: cell.observe(i) for i in active}
    while active:
        actions = policy.act(np.stack([obs[i] for i in active]).astype(np.float32))
        still = []
        for row, i in enumerate(active):
            a = np.ascontiguousarray(actions[row])
            state = robots[i].control_step(cell, cell.targets(a))
            if cell.records(i):
                state["bodies"] = robots[i].body_poses()
            obs[i], _reward, terminated, truncated, episode = cell.step(i, a, state)
            if episode is not None and progress is not None:
                progress()
            if terminated or truncated:
                if cell.remaining(i) == 0:
                    continue
                robots[i] = robot_for(i)
            still.append(i)
        active = still
    return cell.finish()


def write_text_atomic(path: Path, text: str) -> None:
    """Write `text` to `path` through a temporary file and a rename."""
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    tmp.replace(path)


def read_metrics(path: Path) -> dict[tuple[str, int], dict[str, str]]:
    """Rows of an `eval`/`sim2sim` metrics.csv by (terrain, level)."""
    if not path.exists():
        raise FileNotFoundError(f"{path}: no metrics.csv (run eval with --out first)")
    with path.open(newline="") as f:
        return {(r["terrain"], int(r["level"])): r for r in csv.DictReader(f)}


def compare_markdown(ours: dict[tuple[str, int], dict[str, str]], other: dict[tuple[str, int], dict[str, str]]) -> str:
    """Success per cell in each simulator, with 95 % intervals and the difference."""
    lines = [
        "| stair type | level | riser (cm) | Rapier (eval) | MuJoCo (sim2sim) | MuJoCo - Rapier | falls R / M |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for key in ours:  # the order of the run
        m = ours[key]
        e = other.get(key)
        if e is None:
            continue

        def cell(r: dict[str, str]) -> str:
            return f"{100 * float(r['success_rate']):.1f} [{100 * float(r['success_ci_low']):.1f}, {100 * float(r['success_ci_high']):.1f}] (n={r['episodes']})"

        diff = 100 * (float(m["success_rate"]) - float(e["success_rate"]))
        riser = 100 * float(m["riser_m"])
        falls = f"{e['falls']} / {m['falls']}"
        lines.append(f"| {key[0]} | {key[1]} | {riser:.0f} | {cell(e)} | {cell(m)} | {diff:+.1f} | {falls} |")
    return "\n".join(lines) + "\n"


def run_rapier(used: dict[str, str], levels: list[int], args: argparse.Namespace, out: Path) -> dict[tuple[str, int], dict[str, str]]:
    """`eval`'s protocol in our simulator on the same cells (policy per stair type, episodes,
    seed, time-out, settings); writes OUT/metrics.csv (all stair types) and returns its rows."""
    from stairdog import _native

    rows: dict[tuple[str, int], dict[str, str]] = {}
    header = ""
    for terrain, policy in used.items():
        part = out / terrain
        _native.evaluate(
            policy, [terrain], levels, episodes=args.episodes, seed=args.seed, threads=1,
            episode_s=args.episode_s, fallback_config=args.fallback_config, sets=args.sets, out=str(part),
            record=args.record,
        )
        header = (part / "metrics.csv").read_text().splitlines()[0]
        rows.update(read_metrics(part / "metrics.csv"))
        print(f"{terrain}: eval (Rapier) done", file=sys.stderr)
    with (out / "metrics.csv.partial").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header.split(","))
        w.writeheader()
        for key in sorted(rows):
            w.writerow(rows[key])
    (out / "metrics.csv.partial").replace(out / "metrics.csv")
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m stairdog.sim2sim", description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", help="one ONNX policy for every stair type (default: eval's choice per type)")
    ap.add_argument("--policies", default="policies", help="folder of the shipped policies (default policies)")
    ap.add_argument("--terrain", default=DEFAULT_TERRAINS, help=f"stair types (default {DEFAULT_TERRAINS})")
    ap.add_argument("--levels", default="1-6", help="test levels, e.g. 1-6 or 1,3 (default 1-6)")
    ap.add_argument("--episodes", type=int, default=50, help="episodes per cell (default 50; the paper's 300)")
    ap.add_argument("--seed", type=int, default=0, help="protocol seed: terrains, starts and goals (default 0)")
    ap.add_argument("--episode-s", type=float, default=20.0, help="time-out, s (default 20, eval's)")
    ap.add_argument("--timestep", type=float, default=0.002, help="MuJoCo time step, s (default 0.002)")
    ap.add_argument("--integrator", default="implicitfast", help="euler, implicit, implicitfast (default) or rk4")
    ap.add_argument("--cone", default="elliptic", help="friction cone: elliptic (default) or pyramidal")
    ap.add_argument("--fallback-config", default="configs/eval.toml", help="env config of a policy without one in its card")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE", help="override an env config key (repeatable)")
    ap.add_argument("--out", default="results/sim2sim", help="output folder (default results/sim2sim)")
    ap.add_argument("--compare", help="an eval output folder (its metrics.csv) to compare with")
    ap.add_argument(
        "--record", type=int, default=0, metavar="K",
        help="record each cell's first K episodes to OUT/mcap/<type>_L<level>.mcap (default 0: none)",
    )
    ap.add_argument(
        "--with-rapier",
        action="store_true",
        help="also run eval's own protocol (Rapier) on the same cells into OUT/rapier and compare with it",
    )
    args = ap.parse_args(argv)
    if args.record < 0:
        ap.error(f"--record {args.record}: must be >= 0")

    mujoco = import_mujoco()
    from stairdog import _native

    opts = PhysicsOptions(timestep_s=args.timestep, integrator=args.integrator, cone=args.cone)
    terrains = [t.strip() for t in args.terrain.split(",") if t.strip()]
    levels = parse_levels(args.levels)
    out = Path(args.out)
    if args.compare and args.with_rapier:
        ap.error("--compare and --with-rapier both name what to compare with: give one")
    other = read_metrics(Path(args.compare) / "metrics.csv") if args.compare else None
    cells = []
    started = time.perf_counter()
    used: dict[str, str] = {}
    if args.policy:
        chosen = [(t, args.policy, None) for t in terrains]
    else:
        try:
            chosen = _native.default_policies(args.policies, terrains)  # eval's own choice rule
        except ValueError as e:
            ap.error(str(e))
    for terrain, file, note in chosen:
        path = Path(file)
        if note:
            print(f"note: {note}", file=sys.stderr)
        policy = _native.OnnxPolicy(str(path))
        used[terrain] = str(path)
        for level in levels:
            cell = _native.Sim2SimCell(
                str(path), terrain, level, episodes=args.episodes, seed=args.seed, episode_s=args.episode_s,
                fallback_config=args.fallback_config, sets=args.sets,
            )
            if args.record > 0:
                cell.record(str(out / "mcap" / f"{terrain}_L{level}.mcap"), args.record)
            t0 = time.perf_counter()
            result = json.loads(run_cell(policy, cell, opts))
            print(
                f"{terrain} level {level} ({path.name}): success {100 * result['success_rate']:.1f} %, "
                f"falls {result['falls']}, time-outs {result['timeouts']} ({time.perf_counter() - t0:.0f} s)",
                file=sys.stderr,
            )
            cells.append(cell)
    meta = {
        "simulator": f"MuJoCo {mujoco.__version__}",
        "timestep_s": opts.timestep_s,
        "integrator": opts.integrator,
        "cone": opts.cone,
        "impratio": 100.0 if opts.cone == "elliptic" else 1.0,
        "episodes": args.episodes,
        "seed": args.seed,
        "episode_s": args.episode_s,
        "policies": used,
        "sets": args.sets,
        "wall_s": time.perf_counter() - started,
    }
    table = _native.write_sim2sim(cells, str(out), json.dumps(meta))
    if args.with_rapier:
        other = run_rapier(used, levels, args, out / "rapier")
    header = (
        f"MuJoCo {mujoco.__version__}, {1000 * opts.timestep_s:g} ms {opts.integrator}, {opts.cone} cones; "
        f"{args.episodes} episodes a cell, seed {args.seed}\n\n"
    )
    write_text_atomic(out / "table.md", header + table)
    print(header + table)
    if other is not None:
        cmp = compare_markdown(read_metrics(out / "metrics.csv"), other)
        write_text_atomic(out / "compare.md", header + cmp)
        print(cmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
