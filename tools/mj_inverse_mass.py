"""Independent check of the Go2 model: MuJoCo's joint-space inverse mass matrix.

Loads assets/go2/go2.urdf with MuJoCo's own URDF importer (which merges the fixed links
itself), gives the base a free joint, and prints, for each configuration pinned in
crates/sim/tests/mass_matrix.rs, the diagonal of M(q)^-1 for the 12 leg joints and the
total mass. The Rust test records these numbers and checks Rapier's multibody against them.

    python3 -m venv /tmp/mjvenv && /tmp/mjvenv/bin/pip install mujoco numpy
    /tmp/mjvenv/bin/python tools/mj_inverse_mass.py
"""

import pathlib

import mujoco
import numpy as np

URDF = pathlib.Path(__file__).resolve().parent.parent / "assets" / "go2" / "go2.urdf"

JOINTS = [f"{leg}_{part}_joint" for leg in ("FL", "FR", "RL", "RR") for part in ("hip", "thigh", "calf")]

# Joint configurations (rad), in JOINTS order. The base sits level at the origin: the diagonal
# of M^-1 for the leg joints does not depend on where the base is or how it is turned.
CONFIGS = {
    "default_pose": [0.1, 0.8, -1.5, -0.1, 0.8, -1.5, 0.1, 1.0, -1.5, -0.1, 1.0, -1.5],
    "crouch_twist": [0.3, 1.2, -2.2, -0.2, 0.4, -1.0, 0.0, 1.5, -2.5, 0.25, 0.6, -0.9],
}


def load_model() -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(URDF))
    # URDF importer settings: keep the inertias exactly as written, never derive them from the
    # collision geoms (links without <inertial> stay massless), merge fixed links.
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.balanceinertia = False
    spec.compiler.fusestatic = True
    spec.body("base").add_freejoint()
    return spec.compile()


def inverse_mass_diagonal(model: mujoco.MjModel, q: list[float]) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, 0.5, 1, 0, 0, 0]
    for name, value in zip(JOINTS, q):
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    inv = np.linalg.inv(full)
    return np.array([inv[model.joint(n).dofadr[0], model.joint(n).dofadr[0]] for n in JOINTS])


def main() -> None:
    model = load_model()
    print(f"mujoco {mujoco.__version__}, {URDF.name}: nbody={model.nbody} nv={model.nv}")
    print(f"total mass: {sum(model.body_mass):.6f} kg")
    for name, q in CONFIGS.items():
        diag = inverse_mass_diagonal(model, q)
        print(f"{name}: diag(M^-1) for {', '.join(JOINTS[:3])}, ... (1/(kg m^2))")
        print("  [" + ", ".join(f"{v:.6g}" for v in diag) + "]")


if __name__ == "__main__":
    main()
