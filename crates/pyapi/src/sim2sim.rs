//! `Sim2SimCell`: one cell of the evaluation protocol whose physics Python runs in another
//! simulator (`stairdog.sim2sim`). Thin: `stairdog_rl::eval::ExternalCell` does the work.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use stairdog_rl::eval::{self, CellResult, EvalCfg, EvalError, ExternalCell, report};
use stairdog_sim::{NUM_BODIES, Pose, RobotModel, RobotState};
use stairdog_terrain::{PieceShape, Surface};
use std::path::PathBuf;
use std::sync::Arc;

use crate::evaluate::{config_choice, eval_err, parse_sets, terrain_kind};
use crate::typed;

/// One (stair type, test level) of `eval`'s protocol for one ONNX policy, stepped by the
/// caller's physics: the same envs, terrains, starts, goals, end rules and metrics as `eval`.
#[pyclass(module = "stairdog._native", unsendable)]
pub struct Sim2SimCell {
    inner: Option<ExternalCell>,
    /// Set by `finish`.
    result: Option<CellResult>,
    model: Arc<RobotModel>,
    obs_dim: usize,
}

impl Sim2SimCell {
    fn cell(&self) -> PyResult<&ExternalCell> {
        self.inner
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("the cell is finished"))
    }
    fn cell_mut(&mut self) -> PyResult<&mut ExternalCell> {
        self.inner
            .as_mut()
            .ok_or_else(|| PyRuntimeError::new_err("the cell is finished"))
    }
    fn env_index(&self, i: usize) -> PyResult<usize> {
        let n = self.cell()?.num_envs();
        if i >= n {
            return Err(PyIndexError::new_err(format!(
                "env {i} out of range: the cell has {n} envs"
            )));
        }
        Ok(i)
    }
}

fn array<const N: usize>(d: &Bound<'_, PyDict>, key: &str) -> PyResult<[f32; N]> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("state needs {key:?}")))?;
    let a = typed::<f32>(&v, &format!("state[{key:?}]"), "float32", &[N])?;
    let ro = a.readonly();
    let mut out = [0.0f32; N];
    out.copy_from_slice(ro.as_slice()?);
    Ok(out)
}

fn flags(d: &Bound<'_, PyDict>, key: &str) -> PyResult<[bool; 4]> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("state needs {key:?}")))?;
    let a = typed::<bool>(&v, &format!("state[{key:?}]"), "bool", &[4])?;
    let ro = a.readonly();
    let mut out = [false; 4];
    out.copy_from_slice(ro.as_slice()?);
    Ok(out)
}

fn item<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("state needs {key:?}")))
}

fn number(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f32> {
    item(d, key)?.extract::<f32>()
}

fn flag(d: &Bound<'_, PyDict>, key: &str) -> PyResult<bool> {
    item(d, key)?.extract::<bool>()
}

/// A `RobotState` from the dict of `Sim2SimCell.step` (world-frame values; the base-frame
/// velocities and gravity are derived as the Rapier world derives them).
fn robot_state(d: &Bound<'_, PyDict>) -> PyResult<RobotState> {
    let feet: [f32; 12] = array(d, "foot_pos")?;
    let mut s = RobotState {
        base_pos: array(d, "base_pos")?,
        base_quat: array(d, "base_quat")?,
        lin_vel_w: array(d, "lin_vel_w")?,
        ang_vel_w: array(d, "ang_vel_w")?,
        q: array(d, "q")?,
        qd: array(d, "qd")?,
        tau: array(d, "tau")?,
        qdd: array(d, "qdd")?,
        foot_pos: std::array::from_fn(|leg| std::array::from_fn(|k| feet[3 * leg + k])),
        power_w: number(d, "power_w")?,
        abs_power_w: number(d, "abs_power_w")?,
        tau_sq: number(d, "tau_sq")?,
        non_finite: false,
        ..RobotState::default()
    };
    let c = &mut s.contact;
    c.feet = flags(d, "feet")?;
    c.calves = flags(d, "calves")?;
    c.thighs = flags(d, "thighs")?;
    c.hips = flags(d, "hips")?;
    c.base = flag(d, "base")?;
    c.head = flag(d, "head")?;
    c.wall = flag(d, "wall")?;
    s.derive_base_frame();
    Ok(s)
}

/// The optional "bodies" of a step's state dict: float32 [NUM_BODIES, 7], each row a body's
/// world position (x, y, z, m) and orientation (x, y, z, w), in `body_names` order.
fn body_poses(d: &Bound<'_, PyDict>) -> PyResult<Option<[Pose; NUM_BODIES]>> {
    let Some(v) = d.get_item("bodies")? else {
        return Ok(None);
    };
    let a = typed::<f32>(&v, "state[\"bodies\"]", "float32", &[NUM_BODIES, 7])?;
    let ro = a.readonly();
    let x = ro.as_slice()?;
    Ok(Some(std::array::from_fn(|b| {
        let r = &x[7 * b..7 * b + 7];
        Pose {
            translation: [r[0], r[1], r[2]],
            rotation: [r[3], r[4], r[5], r[6]],
        }
    })))
}

fn state_dict<'py>(py: Python<'py>, s: &RobotState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("base_pos", PyArray1::from_slice(py, &s.base_pos))?;
    d.set_item("base_quat", PyArray1::from_slice(py, &s.base_quat))?;
    d.set_item("lin_vel_w", PyArray1::from_slice(py, &s.lin_vel_w))?;
    d.set_item("ang_vel_w", PyArray1::from_slice(py, &s.ang_vel_w))?;
    d.set_item("q", PyArray1::from_slice(py, &s.q))?;
    d.set_item("qd", PyArray1::from_slice(py, &s.qd))?;
    let feet: Vec<f32> = s.foot_pos.iter().flatten().copied().collect();
    d.set_item("foot_pos", PyArray1::from_vec(py, feet))?;
    Ok(d)
}

#[pymethods]
impl Sim2SimCell {
    /// The cell `terrain` x `level` (1-based) of the protocol for the ONNX policy at `policy`,
    /// `episodes` episodes for `seed`, with `eval`'s choice of env config (the card's, else
    /// `fallback_config`; or `config`) and `sets` ("KEY=VALUE") applied.
    #[new]
    #[pyo3(signature = (policy, terrain, level, episodes=300, seed=0, episode_s=20.0,
        config=None, fallback_config="configs/eval.toml".to_string(), sets=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        policy: PathBuf,
        terrain: &str,
        level: usize,
        episodes: usize,
        seed: u64,
        episode_s: f32,
        config: Option<PathBuf>,
        fallback_config: String,
        sets: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let kind = terrain_kind(terrain)?;
        let sets = parse_sets(sets)?;
        let cfg = EvalCfg {
            terrains: vec![kind],
            levels: vec![level],
            episodes,
            seed,
            threads: 1,
            episode_length_s: (episode_s != 0.0).then_some(episode_s),
            ..EvalCfg::default()
        };
        let model =
            RobotModel::go2().map_err(|e| PyRuntimeError::new_err(format!("robot model: {e}")))?;
        let choice = config_choice(config, fallback_config);
        let loaded = eval::load_policy(&policy, &choice, &sets, &model).map_err(eval_err)?;
        let obs_dim = loaded.policy.obs_dim();
        let inner = ExternalCell::new(&loaded, &model, &cfg, kind, level).map_err(eval_err)?;
        Ok(Sim2SimCell {
            inner: Some(inner),
            result: None,
            model,
            obs_dim,
        })
    }

    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.cell()?.num_envs())
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// (segment name, offset, size) of each observation segment, as `VecEnv.obs_layout`.
    #[getter]
    fn obs_layout(&self) -> Vec<(&'static str, usize, usize)> {
        crate::obs_layout()
    }
    /// Riser height of the level, m.
    #[getter]
    fn riser_m(&self) -> PyResult<f32> {
        Ok(self.cell()?.riser_m())
    }
    /// Control step, s.
    #[getter]
    fn step_dt(&self) -> PyResult<f32> {
        Ok(self.cell()?.shared().cfg.step_dt_s())
    }
    /// Ground friction coefficient of the policy's physics.
    #[getter]
    fn friction(&self) -> PyResult<f32> {
        Ok(self.cell()?.shared().cfg.sim.friction)
    }
    /// Gravity, m/s^2.
    #[getter]
    fn gravity_m_s2(&self) -> PyResult<f32> {
        Ok(self.cell()?.shared().cfg.sim.gravity_m_s2)
    }
    /// The robot's URDF text (what the Rapier model was built from).
    #[getter]
    fn urdf_text(&self) -> String {
        self.model.urdf_text().to_string()
    }
    /// The simulated bodies (URDF links owning a body frame), in the order of a step's
    /// "bodies" rows; base first.
    #[getter]
    fn body_names(&self) -> Vec<String> {
        self.model.links().iter().map(|l| l.name.clone()).collect()
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }
    /// (URDF link, contact group, leg or -1) of every link with a collision shape; groups are
    /// "base", "head", "hip", "thigh", "calf", "foot".
    #[getter]
    fn link_groups(&self) -> Vec<(String, String, i64)> {
        let mut out = Vec::new();
        for link in self.model.links() {
            for s in &link.shapes {
                let group = format!("{:?}", s.group).to_ascii_lowercase();
                let leg = s.leg.map(|l| l as i64).unwrap_or(-1);
                let row = (s.source_link.clone(), group, leg);
                if !out.contains(&row) {
                    out.push(row);
                }
            }
        }
        out
    }

    /// Episodes env `i` still has to run (0: done).
    fn remaining(&self, i: usize) -> PyResult<usize> {
        let i = self.env_index(i)?;
        Ok(self.cell()?.remaining(i))
    }
    /// Episode number (in the cell) of env `i`'s current episode.
    fn episode_index(&self, i: usize) -> PyResult<usize> {
        let i = self.env_index(i)?;
        Ok(self.cell()?.episode_index(i))
    }
    /// An id of env `i`'s current terrain (equal ids: the same colliders).
    fn terrain_id(&self, i: usize) -> PyResult<usize> {
        let i = self.env_index(i)?;
        Ok(Arc::as_ptr(&self.cell()?.env(i).slot().shapes) as *const () as usize)
    }
    /// The colliders of env `i`'s current terrain: dicts with "shape" ("box" with
    /// "half_extents", or "hull" with "points" [K, 3]), "pos", "quat" (x, y, z, w) and "wall".
    fn terrain_pieces<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyList>> {
        let i = self.env_index(i)?;
        let out = PyList::empty(py);
        for p in &self.cell()?.env(i).slot().terrain.pieces {
            let d = PyDict::new(py);
            match &p.shape {
                PieceShape::Cuboid { half_extents } => {
                    d.set_item("shape", "box")?;
                    d.set_item("half_extents", half_extents.to_vec())?;
                }
                PieceShape::ConvexHull { points } => {
                    d.set_item("shape", "hull")?;
                    d.set_item(
                        "points",
                        points.iter().map(|p| p.to_vec()).collect::<Vec<_>>(),
                    )?;
                }
                PieceShape::TriMesh { .. } => {
                    return Err(PyValueError::new_err(
                        "a triangle-mesh terrain piece has no convex MuJoCo counterpart",
                    ));
                }
            }
            d.set_item("pos", p.pose.translation.to_vec())?;
            d.set_item("quat", p.pose.rotation.to_vec())?;
            d.set_item("wall", p.surface == Surface::Wall)?;
            out.append(d)?;
        }
        Ok(out)
    }
    /// Terrain height under (x, y), m (the function the observation samples).
    fn height_at(&self, i: usize, x: f32, y: f32) -> PyResult<f32> {
        let i = self.env_index(i)?;
        Ok(self.cell()?.env(i).slot().terrain.height_at(x, y))
    }
    /// Env `i`'s current state as a dict (base_pos, base_quat x-y-z-w, lin_vel_w, ang_vel_w,
    /// q, qd, foot_pos [12]): after a reset, the episode's spawn.
    fn state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let i = self.env_index(i)?;
        state_dict(py, self.cell()?.env(i).state())
    }
    /// Env `i`'s goal (x, y, yaw).
    fn goal(&self, i: usize) -> PyResult<(f32, f32, f32)> {
        let i = self.env_index(i)?;
        let g = self.cell()?.env(i).goal();
        Ok((g.x, g.y, g.yaw))
    }
    /// Observation float32 [obs_dim] of env `i`'s current state.
    fn observe<'py>(&mut self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let i = self.env_index(i)?;
        let mut obs = vec![0.0f32; self.obs_dim];
        self.cell_mut()?.observe(i, &mut obs);
        Ok(PyArray1::from_vec(py, obs))
    }
    /// Observation of a given state dict (as for `step`) on env `i`'s terrain and goal, with
    /// env `i`'s last action; env `i` is left as it was. For checking another simulator's state.
    fn observe_state<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        state: &Bound<'py, PyDict>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let i = self.env_index(i)?;
        let s = robot_state(state)?;
        let mut obs = vec![0.0f32; self.obs_dim];
        self.cell_mut()?.observe_state(i, s, &mut obs);
        Ok(PyArray1::from_vec(py, obs))
    }
    /// Joint targets float32 [12] (rad) that `action` float32 [12] sets.
    fn targets<'py>(
        &self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let a = typed::<f32>(action, "action", "float32", &[12])?;
        let t = self.cell()?.targets(a.readonly().as_slice()?);
        Ok(PyArray1::from_slice(py, &t))
    }
    /// PD torques float32 [12] (N m) for targets, q, qd (float32 [12] each): the policy's Kp/Kd
    /// clipped by the DC-motor torque-speed curve.
    fn torques<'py>(
        &self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let get = |x: &Bound<'py, PyAny>, name: &str| -> PyResult<[f32; 12]> {
            let a = typed::<f32>(x, name, "float32", &[12])?;
            let mut out = [0.0f32; 12];
            out.copy_from_slice(a.readonly().as_slice()?);
            Ok(out)
        };
        let (t, q, qd) = (get(targets, "targets")?, get(q, "q")?, get(qd, "qd")?);
        Ok(PyArray1::from_slice(py, &self.cell()?.torques(&t, &q, &qd)))
    }
    /// One control step of env `i` with `action` float32 [12], `state` the robot after it
    /// (a dict of float32 arrays: base_pos 3, base_quat 4 (x, y, z, w), lin_vel_w 3,
    /// ang_vel_w 3 (world frame), q, qd, tau, qdd 12, foot_pos 12 (4 x xyz); bool [4] feet,
    /// calves, thighs, hips; bools base, head, wall; floats power_w, abs_power_w, tau_sq; and
    /// while recorded, bodies [NUM_BODIES, 7]: position and x-y-z-w orientation per body).
    /// Returns (next observation, reward, terminated, truncated, episode): episode is None
    /// unless a counted episode ended, else a dict of its statistics ("fall_cause" as in
    /// episodes.csv: `base+tilt`, empty unless a fall); after an end the
    /// observation and `state(i)` are the next episode's spawn.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        action: &Bound<'py, PyAny>,
        state: &Bound<'py, PyDict>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f32,
        bool,
        bool,
        Option<Bound<'py, PyDict>>,
    )> {
        let i = self.env_index(i)?;
        let a = typed::<f32>(action, "action", "float32", &[12])?;
        let a: Vec<f32> = a.readonly().as_slice()?.to_vec();
        let s = robot_state(state)?;
        let bodies = body_poses(state)?;
        let mut obs = vec![0.0f32; self.obs_dim];
        let (out, ended) = self
            .cell_mut()?
            .step(i, &a, s, bodies.as_ref(), &mut obs)
            .map_err(|e| match e {
                // The caller's action, so a bad argument (eval itself treats it as a failure
                // met while running: there the policy made it).
                EvalError::NonFiniteAction { .. } => PyValueError::new_err(e.to_string()),
                e => eval_err(e),
            })?;
        let ep = match ended {
            Some(st) => {
                let d = PyDict::new(py);
                d.set_item("reason", format!("{:?}", st.reason))?;
                d.set_item("success", st.success)?;
                d.set_item("duration_s", st.duration_s)?;
                d.set_item("pos_error_m", st.pos_error_m)?;
                d.set_item("heading_error_rad", st.heading_error_rad)?;
                d.set_item("mean_power_w", st.mean_power_w)?;
                d.set_item("fall_cause", st.fall.label())?;
                Some(d)
            }
            None => None,
        };
        Ok((
            PyArray1::from_vec(py, obs),
            out.reward,
            out.terminated,
            out.truncated,
            ep,
        ))
    }
    /// Record the cell's first `episodes` episodes to the MCAP file `path` (`eval --record`'s
    /// topics); before the first step. While env `i`'s episode is recorded (`records(i)`),
    /// its step states need "bodies".
    fn record(&mut self, path: PathBuf, episodes: usize) -> PyResult<()> {
        self.cell_mut()?.record(path, episodes).map_err(eval_err)
    }
    /// Whether env `i`'s current episode is recorded.
    fn records(&self, i: usize) -> PyResult<bool> {
        let i = self.env_index(i)?;
        Ok(self.cell()?.records(i))
    }
    /// Path of the finished cell's recording, if it recorded.
    #[getter]
    fn recording(&self) -> Option<PathBuf> {
        self.result.as_ref().and_then(|r| r.recording.clone())
    }
    /// Whether every env has run its share.
    fn is_done(&self) -> PyResult<bool> {
        Ok(self.cell()?.is_done())
    }
    /// End the cell (an error if episodes are missing): its result as JSON, the object of
    /// `metrics.json`'s "cells". The cell takes no more steps; pass it to `write_sim2sim`.
    fn finish(&mut self) -> PyResult<String> {
        self.cell()?.check_done().map_err(eval_err)?;
        let cell = self
            .inner
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the cell is finished"))?;
        let r = cell.finish().map_err(eval_err)?;
        let json = report::cell_json(&r).to_string();
        self.result = Some(r);
        Ok(json)
    }
}

/// Write finished cells as `eval` writes its protocol into `out`: metrics.csv, episodes.csv and
/// metrics.json (`meta`, a JSON object describing the simulator, plus "cells"); returns the
/// Markdown table.
#[pyfunction]
pub fn write_sim2sim(
    cells: Vec<PyRef<'_, Sim2SimCell>>,
    out: PathBuf,
    meta: &str,
) -> PyResult<String> {
    let results: Vec<CellResult> = cells
        .iter()
        .map(|c| {
            c.result
                .clone()
                .ok_or_else(|| PyValueError::new_err("every cell must be finished first"))
        })
        .collect::<PyResult<_>>()?;
    let mut doc: serde_json::Value = serde_json::from_str(meta)
        .map_err(|e| PyValueError::new_err(format!("meta is not JSON: {e}")))?;
    if !doc.is_object() {
        return Err(PyValueError::new_err("meta must be a JSON object"));
    }
    doc["cells"] = results.iter().map(report::cell_json).collect();
    std::fs::create_dir_all(&out)
        .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", out.display())))?;
    let w = |name: &str, text: &str| report::write_atomic(&out.join(name), text).map_err(eval_err);
    w("metrics.csv", &report::metrics_csv(&results))?;
    w("episodes.csv", &report::episodes_csv(&results))?;
    let text = serde_json::to_string_pretty(&doc).expect("JSON serialises");
    w("metrics.json", &(text + "\n"))?;
    Ok(report::metrics_markdown(&results))
}
