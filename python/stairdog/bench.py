"""Physics throughput of the stairdog simulator, alone or side by side with MuJoCo.

    python -m stairdog.bench [--vs-mujoco] [--worlds 256] [--threads 2] [--steps 200]
                             [--warmup 25] [--terrain stairs|flat] [--gait stand|trot|march]
                             [--repeat 1] [--mujoco-elliptic] [--mujoco-plane-floor] [--json]

Our side is `stairdog._native.SimBatch`: the worlds, start states, staircase and open-loop gait
of `cargo run --release --bin bench -- sim`, stepped by Rapier with the training settings.
With `--vs-mujoco` (`pip install 'stairdog[bench]'`), MuJoCo gets the same scenario: the robot
from the same URDF text (fixed links merged), the terrain's boxes, the same start states, dt,
PD gains, torque limit at rest and joint targets, and steps the same number of worlds with the
same number of threads through `mujoco.rollout` (open-loop, multithreaded, the whole run in one
C call). Differences that remain are listed in `MODEL_DIFFERENCES` and printed with the table;
MuJoCo keeps its default solver settings unless `--mujoco-elliptic` asks for Menagerie's friction.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

MUJOCO_HINT = "the MuJoCo comparison needs mujoco: pip install 'stairdog[bench]'"

# What is not the same in the two models, stated with every comparison.
MODEL_DIFFERENCES = (
    "actuator: ours clips PD by a DC-motor torque-speed curve (23.5 N m at rest, falling to 0 at "
    "30 rad/s in the direction of motion, up to the URDF effort when braking); MuJoCo's position "
    "actuator clips to a fixed +-23.5 N m (our limit at rest)",
    "contacts: Rapier's impulse (PGS) contacts, 1 iteration, no stabilisation iterations, its "
    "default softness; MuJoCo's soft contacts (solref 0.02), Newton solver up to 100 iterations",
    "joint limits: Rapier constraint only while a joint is past its limit; MuJoCo soft limits",
    "precision: ours f32, MuJoCo f64; integrator semi-implicit Euler in both (explicit PD)",
)

# MuJoCo's default friction (pyramidal cones, impratio 1) lets feet creep under a steady sideways
# load: standing on flat ground its Go2 splays its hips to 0.26-0.33 rad within 3 s where ours
# holds 0.11. Elliptic cones with impratio 100 (MuJoCo Menagerie's Go2 setting) hold them as we do.
PYRAMIDAL_NOTE = "friction: MuJoCo pyramidal cones, impratio 1 (its default): feet creep where ours stick"
ELLIPTIC_NOTE = "friction: MuJoCo elliptic cones, impratio 100 (--mujoco-elliptic, Menagerie's Go2 setting)"
PLANE_NOTE = "floor: a MuJoCo plane in place of our 1 m slab (--mujoco-plane-floor)"


@dataclass
class EngineRun:
    """One engine's timed run."""

    engine: str
    worlds: int
    threads: int
    terrain: str
    gait: str
    control_steps: int
    seconds: float
    physics_steps_per_s: float
    control_steps_per_s: float
    us_per_physics_step_per_thread: float
    fallen: int
    non_finite: int


def _sim_batch_class() -> Any:
    try:
        from stairdog._native import SimBatch
    except ImportError as e:
        raise ImportError(
            "stairdog.bench needs the compiled extension stairdog._native: build it with "
            f"`maturin develop --release` or `pip install .` ({e})"
        ) from e
    return SimBatch


def import_mujoco() -> Any:
    """The mujoco module, or an ImportError saying how to install it."""
    try:
        import mujoco
        from mujoco import rollout  # noqa: F401  (the multithreaded stepping used below)
    except ImportError as e:
        raise ImportError(f"{MUJOCO_HINT} ({e})", name="mujoco") from e
    return mujoco


def _run(engine: str, sim: Any, seconds: float, steps: int, threads: int, fallen: int, non_finite: int) -> EngineRun:
    """An `EngineRun` of `steps` control steps of every world of `sim` in `seconds`."""
    control = sim.num_worlds * steps / seconds
    physics = control * sim.decimation
    return EngineRun(
        engine=engine,
        worlds=sim.num_worlds,
        threads=threads,
        terrain=sim.terrain,
        gait=sim.gait,
        control_steps=steps,
        seconds=seconds,
        physics_steps_per_s=physics,
        control_steps_per_s=control,
        us_per_physics_step_per_thread=1e6 * threads / physics,
        fallen=fallen,
        non_finite=non_finite,
    )


def all_targets(sim: Any, steps: int) -> np.ndarray:
    """The scenario's joint targets float32 [steps, worlds, 12], control step by control step."""
    return np.stack([sim.targets(k) for k in range(steps)])


def run_ours(sim: Any, targets: np.ndarray, warmup: int) -> tuple[EngineRun, np.ndarray]:
    """Steps `sim` through `targets` (the first `warmup` untimed); the run and final base positions."""
    for k in range(warmup):
        sim.step(targets[k])
    start = time.perf_counter()
    stopped = 0
    for k in range(warmup, len(targets)):
        stopped = sim.step(targets[k])
    seconds = time.perf_counter() - start
    base = sim.base_pos()
    fallen = int(sim.is_down(base).sum())
    run = _run("stairdog (Rapier)", sim, seconds, len(targets) - warmup, sim.num_threads, fallen, stopped)
    return run, base


def _is_floor_slab(half: Any, pos: Any) -> bool:
    """Whether a terrain box is the floor: a wide slab whose top is z = 0."""
    return min(half[0], half[1]) >= 10.0 and abs(pos[2] + half[2]) < 1e-6


MUJOCO_INTEGRATORS = ("euler", "implicit", "implicitfast", "rk4")
"""MuJoCo integrators by the names `mujoco_robot_spec` takes."""


def terrain_friction(mu: float) -> list[float]:
    """MuJoCo's friction triple for Coulomb coefficient `mu` (only the first, sliding, is used
    with condim 3)."""
    return [float(mu), 0.005, 0.0001]


def mujoco_robot_spec(
    urdf_text: str,
    timestep_s: float,
    gravity_m_s2: float,
    friction: float,
    fuse_static: bool,
    integrator: str = "euler",
    cone: str = "pyramidal",
) -> Any:
    """An `MjSpec` of the robot as our simulator builds it, for `bench` and `sim2sim` to add
    terrain and actuators to: the URDF text (inertias as written, visuals dropped), a free base,
    every robot geom colliding with the terrain only (contype 1, conaffinity 0; terrain geoms
    take contype 0, conaffinity 1) at Coulomb coefficient `friction`. `fuse_static` merges fixed
    links into their parents (`bench`); without it each URDF link keeps its own body, so every geom
    keeps its link's contact group (`sim2sim`). `cone`: "pyramidal" (MuJoCo's default) or
    "elliptic" (with impratio 100)."""
    mujoco = import_mujoco()
    if integrator not in MUJOCO_INTEGRATORS:
        raise ValueError(f"integrator {integrator!r}: expected one of {', '.join(MUJOCO_INTEGRATORS)}")
    if cone not in ("pyramidal", "elliptic"):
        raise ValueError(f"cone {cone!r}: expected elliptic or pyramidal")
    spec = mujoco.MjSpec.from_string(urdf_text)
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.balanceinertia = False
    spec.compiler.fusestatic = fuse_static
    spec.compiler.discardvisual = True
    spec.option.timestep = float(timestep_s)
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    if cone == "elliptic":
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 100.0
    spec.option.gravity = [0.0, 0.0, -float(gravity_m_s2)]
    spec.body("base").add_freejoint()
    mu = terrain_friction(friction)
    for geom in spec.geoms:
        geom.contype, geom.conaffinity, geom.friction = 1, 0, mu
    return spec


def build_mujoco_model(sim: Any, plane_floor: bool = False, elliptic: bool = False) -> Any:
    """MuJoCo's model of `sim`'s scenario: the robot from the URDF text `sim` loaded, fixed links
    merged and inertias as written, a free base, foot spheres and every other collision primitive
    colliding with the terrain only, the terrain's boxes, and one position actuator per joint.
    `plane_floor` swaps the floor slab for a MuJoCo plane (its usual floor; not our geometry);
    `elliptic` uses elliptic friction cones with impratio 100 instead of MuJoCo's defaults."""
    mujoco = import_mujoco()
    spec = mujoco_robot_spec(
        sim.urdf_text, sim.dt_s, sim.gravity_m_s2, sim.friction, fuse_static=True,
        cone="elliptic" if elliptic else "pyramidal",
    )
    friction = terrain_friction(sim.friction)
    for half, pos, (x, y, z, w) in sim.terrain_boxes():
        if plane_floor and _is_floor_slab(half, pos):
            plane = mujoco.mjtGeom.mjGEOM_PLANE
            size = [half[0], half[1], 1.0]
            spec.worldbody.add_geom(type=plane, size=size, contype=0, conaffinity=1, friction=friction)
            continue
        spec.worldbody.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(half),
            pos=list(pos),
            quat=[w, x, y, z],
            contype=0,
            conaffinity=1,
            friction=friction,
        )
    limit = np.minimum(sim.torque_saturation_nm, sim.effort_limits)
    for name, tau_max in zip(sim.joint_names, limit):
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        # force = kp (ctrl - q) - kv qd, clipped; explicit under the Euler integrator, like ours.
        act.set_to_position(kp=sim.kp, kv=sim.kd)
        act.forcelimited = True
        act.forcerange = [-float(tau_max), float(tau_max)]
    model = spec.compile()
    if model.nu != len(sim.joint_names) or model.nv != 6 + len(sim.joint_names):
        raise RuntimeError(f"MuJoCo model has nu={model.nu}, nv={model.nv}; expected 12 and 18")
    return model


def mujoco_start_states(model: Any, sim: Any) -> np.ndarray:
    """MuJoCo full-physics states [worlds, nstate] equal to `sim`'s current (at rest) states."""
    mujoco = import_mujoco()
    data = mujoco.MjData(model)
    kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states = np.empty((sim.num_worlds, mujoco.mj_stateSize(model, kind)))
    qadr = [model.joint(n).qposadr[0] for n in sim.joint_names]
    for i, (pos, (x, y, z, w), q) in enumerate(zip(sim.base_pos(), sim.base_quat(), sim.joint_pos())):
        mujoco.mj_resetData(model, data)
        data.qpos[0:3] = pos
        data.qpos[3:7] = [w, x, y, z]
        data.qpos[qadr] = q
        mujoco.mj_getState(model, data, states[i], kind)
    return states


def run_mujoco(
    model: Any, sim: Any, targets: np.ndarray, warmup: int, threads: int
) -> tuple[EngineRun, np.ndarray]:
    """Rolls MuJoCo out from `sim`'s start states through `targets` (each held for `decimation`
    physics steps; the first `warmup` control steps untimed); the run and the final qpos [worlds, nq]
    (free base: position, quaternion `[w, x, y, z]`, then the joints in MuJoCo's order)."""
    mujoco = import_mujoco()
    from mujoco import rollout

    start_states = mujoco_start_states(model, sim)
    # [steps, worlds, 12] -> per world and physics step [worlds, steps * decimation, 12].
    ctrl = np.repeat(targets.transpose(1, 0, 2).astype(np.float64), sim.decimation, axis=1)
    split = warmup * sim.decimation
    datas = [mujoco.MjData(model) for _ in range(threads)]
    # nthread 0: no pool, the calling thread steps every world (as our one-thread batch does).
    with rollout.Rollout(nthread=threads if threads > 1 else 0) as pool:
        if split > 0:
            state, _ = pool.rollout(model, datas, start_states, ctrl[:, :split])
            start_states = state[:, -1]
        timed = np.ascontiguousarray(ctrl[:, split:])
        start = time.perf_counter()
        state, _ = pool.rollout(model, datas, start_states, timed)
        seconds = time.perf_counter() - start
    final = state[:, -1]
    qpos = final[:, 1 : 1 + model.nq]  # a full-physics state starts with time, then qpos
    finite = np.isfinite(final).all(axis=1)
    fallen, non_finite = int(sim.is_down(_base(qpos)).sum()), int((~finite).sum())
    run = _run(f"MuJoCo {mujoco.__version__}", sim, seconds, len(targets) - warmup, threads, fallen, non_finite)
    return run, qpos


def _base(qpos: np.ndarray) -> np.ndarray:
    """Base positions float32 [worlds, 3] from MuJoCo qpos rows."""
    return np.ascontiguousarray(qpos[:, 0:3], dtype=np.float32)


def compare(
    worlds: int,
    threads: int,
    steps: int,
    warmup: int = 25,
    terrain: str = "stairs",
    gait: str | None = None,
    vs_mujoco: bool = True,
    repeat: int = 1,
    plane_floor: bool = False,
    elliptic: bool = False,
) -> dict[str, Any]:
    """Times our simulator (and MuJoCo) `repeat` times, alternating; the median run of each engine,
    every run, and how far apart the two engines' final base positions are."""
    sim_cls = _sim_batch_class()
    if vs_mujoco:
        import_mujoco()
    if min(steps, repeat) < 1 or warmup < 0:
        raise ValueError(f"steps and repeat must be >= 1 and warmup >= 0, got {steps}, {repeat}, {warmup}")
    runs: dict[str, list[EngineRun]] = {"ours": [], "mujoco": []}
    gap_m: list[float] = []
    for _ in range(repeat):
        # Fresh worlds every time: both engines start from the same states.
        sim = sim_cls(worlds, threads, terrain, gait)
        targets = all_targets(sim, warmup + steps)
        if vs_mujoco:
            mj, mj_qpos = run_mujoco(build_mujoco_model(sim, plane_floor, elliptic), sim, targets, warmup, threads)
            runs["mujoco"].append(mj)
        ours, base = run_ours(sim, targets, warmup)
        runs["ours"].append(ours)
        if vs_mujoco:
            gap_m.append(float(np.median(np.linalg.norm(base - _base(mj_qpos), axis=1))))
    # The median run by physics rate (the upper one of an even count).
    median = {k: sorted(rs, key=lambda r: r.physics_steps_per_s)[len(rs) // 2] for k, rs in runs.items() if rs}
    report: dict[str, Any] = {
        "results": [asdict(r) for r in median.values()],
        "runs": [asdict(r) for rs in runs.values() for r in rs],
    }
    if vs_mujoco:
        ratio = median["mujoco"].physics_steps_per_s / median["ours"].physics_steps_per_s
        report["ratio_mujoco_over_ours"] = ratio
        report["median_final_base_gap_m"] = statistics.median(gap_m)
        notes = [ELLIPTIC_NOTE if elliptic else PYRAMIDAL_NOTE] + ([PLANE_NOTE] if plane_floor else [])
        report["differences"] = list(MODEL_DIFFERENCES) + notes
    return report


def format_table(report: dict[str, Any]) -> str:
    """The report as a Markdown table, with the ratio and the model differences under it."""
    head = (
        "engine",
        "worlds",
        "threads",
        "terrain",
        "gait",
        "physics steps/s",
        "control steps/s",
        "us/physics step/thread",
        "fallen",
    )
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * 2 + "---|---|" + "---:|" * 4]
    for r in report["results"]:
        lines.append(
            f"| {r['engine']} | {r['worlds']} | {r['threads']} | {r['terrain']} | {r['gait']} "
            f"| {r['physics_steps_per_s']:,.0f} | {r['control_steps_per_s']:,.0f} "
            f"| {r['us_per_physics_step_per_thread']:.1f} | {r['fallen']} |"
        )
    if "ratio_mujoco_over_ours" in report:
        lines.append("")
        lines.append(f"MuJoCo / stairdog physics steps/s: {report['ratio_mujoco_over_ours']:.2f}")
        gap = report["median_final_base_gap_m"]
        lines.append(f"median distance between the engines' final base positions: {gap:.3f} m")
        lines.append("what differs:")
        lines.extend(f"- {d}" for d in report["differences"])
    return "\n".join(lines)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m stairdog.bench", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--vs-mujoco", action="store_true", help="also step the same scenario in MuJoCo (pip install 'stairdog[bench]')"
    )
    p.add_argument("--worlds", type=int, default=256, help="number of worlds (default 256)")
    p.add_argument("--threads", type=int, default=2, help="threads of each engine (default 2)")
    p.add_argument("--steps", type=int, default=200, help="timed control steps (default 200; 4 physics steps each)")
    p.add_argument("--warmup", type=int, default=25, help="untimed control steps first (default 25)")
    p.add_argument("--terrain", choices=("stairs", "flat"), default="stairs")
    p.add_argument("--gait", choices=("stand", "trot", "march"), help="default: march on stairs, trot on flat")
    p.add_argument("--repeat", type=int, default=1, help="alternate the engines this many times, report medians")
    p.add_argument(
        "--mujoco-plane-floor",
        action="store_true",
        help="give MuJoCo a plane instead of our floor slab (its usual floor, not the same geometry)",
    )
    p.add_argument(
        "--mujoco-elliptic",
        action="store_true",
        help="MuJoCo with elliptic friction cones and impratio 100 (no foot creep; slower) instead of its defaults",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        report = compare(
            args.worlds,
            args.threads,
            args.steps,
            args.warmup,
            args.terrain,
            args.gait,
            args.vs_mujoco,
            args.repeat,
            args.mujoco_plane_floor,
            args.mujoco_elliptic,
        )
    except (ImportError, ValueError) as e:
        print(f"stairdog.bench: {e}", file=sys.stderr)
        return 2
    print(json.dumps(report) if args.json else format_table(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
