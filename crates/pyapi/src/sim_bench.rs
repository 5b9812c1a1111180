//! `SimBatch`: the bare simulator (a `stairdog_sim::WorldBatch` in the `bench sim` scenario),
//! for timing it against other engines from Python. Converts arrays and errors only; the
//! scenario (starts, staircase, gait, fall test) is `stairdog_sim::fixtures::BenchScenario`.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use stairdog_sim::fixtures::{BenchScenario, BenchTerrain, Gait};
use stairdog_sim::{NUM_JOINTS, RobotModel, SimCfg, StepStatus, WorldBatch};

use crate::{leading_dim, typed};

/// N Go2 worlds of the physics benchmark, stepped in parallel in Rust with the default
/// `SimCfg` (the training settings). They start as `bench sim` starts them, at rest.
#[pyclass(module = "stairdog._native")]
pub(crate) struct SimBatch {
    batch: WorldBatch,
    scenario: BenchScenario,
    model: std::sync::Arc<RobotModel>,
    cfg: SimCfg,
}

/// A `[n, cols]` float32 array from `rows` of `cols` values.
fn rows_array<'py>(py: Python<'py>, cols: usize, flat: Vec<f32>) -> Bound<'py, PyArray2<f32>> {
    let n = flat.len() / cols;
    PyArray1::from_vec(py, flat)
        .reshape([n, cols])
        .expect("length is n * cols")
}

#[pymethods]
impl SimBatch {
    /// `worlds` worlds on `terrain` ("stairs" or "flat") stepped by `threads` threads; `gait`
    /// ("stand", "trot", "march") defaults to march on the stairs and trot on flat ground.
    #[new]
    #[pyo3(signature = (worlds, threads = 1, terrain = "stairs", gait = None))]
    fn new(
        py: Python<'_>,
        worlds: usize,
        threads: usize,
        terrain: &str,
        gait: Option<&str>,
    ) -> PyResult<Self> {
        if worlds == 0 {
            return Err(PyValueError::new_err("worlds must be at least 1"));
        }
        if threads == 0 {
            return Err(PyValueError::new_err("threads must be at least 1"));
        }
        let terrain: BenchTerrain = terrain.parse().map_err(PyValueError::new_err)?;
        let mut scenario = BenchScenario::new(terrain);
        if let Some(g) = gait {
            scenario.gait = g.parse::<Gait>().map_err(PyValueError::new_err)?;
        }
        let model = RobotModel::go2().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let cfg = SimCfg::default();
        let batch = py
            .detach(|| {
                let mut batch = WorldBatch::new(model.clone(), &cfg, worlds, threads)?;
                batch.set_terrain_all(&scenario.terrain_shapes()?);
                scenario.reset_batch(&mut batch);
                Ok::<_, stairdog_sim::SimError>(batch)
            })
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(SimBatch {
            batch,
            scenario,
            model,
            cfg,
        })
    }

    #[getter]
    fn num_worlds(&self) -> usize {
        self.batch.len()
    }
    #[getter]
    fn num_threads(&self) -> usize {
        self.batch.num_threads()
    }
    #[getter]
    fn terrain(&self) -> &'static str {
        self.scenario.terrain.name()
    }
    #[getter]
    fn gait(&self) -> &'static str {
        self.scenario.gait.name()
    }
    /// Physics time step, s.
    #[getter]
    fn dt_s(&self) -> f32 {
        self.cfg.dt_s
    }
    /// Physics steps per control step.
    #[getter]
    fn decimation(&self) -> u32 {
        self.cfg.decimation
    }
    /// PD stiffness, N m/rad.
    #[getter]
    fn kp(&self) -> f32 {
        self.cfg.kp
    }
    /// PD damping, N m s/rad.
    #[getter]
    fn kd(&self) -> f32 {
        self.cfg.kd
    }
    /// DC-motor torque at zero speed, N m.
    #[getter]
    fn torque_saturation_nm(&self) -> f32 {
        self.cfg.torque_saturation_nm
    }
    /// DC-motor no-load speed, rad/s.
    #[getter]
    fn velocity_limit_rad_s(&self) -> f32 {
        self.cfg.velocity_limit_rad_s
    }
    /// Coulomb friction of every collider.
    #[getter]
    fn friction(&self) -> f32 {
        self.cfg.friction
    }
    /// Gravity along -z, m/s^2.
    #[getter]
    fn gravity_m_s2(&self) -> f32 {
        self.cfg.gravity_m_s2
    }
    /// URDF effort limits of the 12 joints, N m.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, self.model.effort_limits())
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }
    /// The robot's URDF (the text the simulator loaded).
    #[getter]
    fn urdf_text(&self) -> &str {
        self.model.urdf_text()
    }

    /// The terrain's boxes as `(half_extents, position, quat_xyzw)` tuples, metres.
    fn terrain_boxes(&self) -> Vec<([f32; 3], [f32; 3], [f32; 4])> {
        self.scenario
            .boxes()
            .into_iter()
            .map(|(h, pose)| (h, pose.translation, pose.rotation))
            .collect()
    }

    /// Joint targets float32 [num_worlds, 12] of every world at control step `k`.
    fn targets<'py>(&self, py: Python<'py>, k: usize) -> Bound<'py, PyArray2<f32>> {
        let mut out = vec![0.0; NUM_JOINTS * self.batch.len()];
        self.scenario
            .fill_targets(&self.model, k, self.cfg.control_dt_s(), &mut out);
        rows_array(py, NUM_JOINTS, out)
    }

    /// One control step (`decimation` physics steps) with joint targets float32
    /// [num_worlds, 12], GIL released; returns how many worlds are stopped on a non-finite state.
    fn step(&mut self, py: Python<'_>, targets: &Bound<'_, PyAny>) -> PyResult<usize> {
        let t = typed::<f32>(
            targets,
            "targets",
            "float32",
            &[self.batch.len(), NUM_JOINTS],
        )?;
        let ro = t.readonly();
        let t = ro.as_slice()?;
        let batch = &mut self.batch;
        let stopped = py.detach(|| {
            batch
                .step(t)
                .iter()
                .filter(|s| **s == StepStatus::NonFinite)
                .count()
        });
        Ok(stopped)
    }

    /// Base origins float32 [num_worlds, 3], world frame, metres.
    fn base_pos<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let flat = self.batch.states().flat_map(|s| s.base_pos).collect();
        rows_array(py, 3, flat)
    }

    /// Base orientations float32 [num_worlds, 4], quaternions `[x, y, z, w]`.
    fn base_quat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let flat = self.batch.states().flat_map(|s| s.base_quat).collect();
        rows_array(py, 4, flat)
    }

    /// Joint angles float32 [num_worlds, 12], rad, in `joint_names` order.
    fn joint_pos<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let flat = self.batch.states().flat_map(|s| s.q).collect();
        rows_array(py, NUM_JOINTS, flat)
    }

    /// Whether each base origin of float32 [n, 3] `base_pos` is less than 0.15 m above the
    /// terrain under it (the fall test any engine can answer): bool [n].
    fn is_down<'py>(
        &self,
        py: Python<'py>,
        base_pos: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let p = typed::<f32>(base_pos, "base_pos", "float32", &[leading_dim(base_pos), 3])?;
        let ro = p.readonly();
        let down: Vec<bool> = ro
            .as_slice()?
            .chunks_exact(3)
            .map(|b| self.scenario.is_down([b[0], b[1], b[2]]))
            .collect();
        Ok(PyArray1::from_vec(py, down))
    }

    /// Whether each world has fallen as `bench sim` counts it (trunk or head touched the
    /// terrain in the last control step, or the base is down): bool [num_worlds].
    fn fallen<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = self
            .batch
            .states()
            .map(|s| self.scenario.fallen(s))
            .collect();
        PyArray1::from_vec(py, v)
    }
}
