//! Thin pyo3 skin over `stairdog_rl::VecEnv`, `stairdog_rl::policy::OnnxPolicy` and, for
//! benchmarks, `stairdog_sim::WorldBatch` (`SimBatch`): converts arrays and errors, adds no logic.

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stairdog_rl::{EnvError, StepInfo};
use stairdog_sim::NUM_JOINTS;

mod sim_bench;

mod evaluate;

mod sim2sim;

/// (env indices, their last observations) of `VecEnv.final_observations`.
type FinalObs<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<f32>>);

fn to_py(e: EnvError) -> PyErr {
    match e {
        EnvError::BadLength { .. } | EnvError::NonFiniteAction { .. } | EnvError::Config(_) => {
            PyValueError::new_err(e.to_string())
        }
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// Length of the first axis of `obj` if it is a float32 array, else 0 (so that [`typed`] then
/// reports the real problem: the dtype, or the shape it expected).
fn leading_dim(obj: &Bound<'_, PyAny>) -> usize {
    obj.cast::<PyArrayDyn<f32>>()
        .ok()
        .and_then(|a| a.shape().first().copied())
        .unwrap_or(0)
}

/// Check that `obj` is a C-contiguous numpy array of `T` with `shape`; a ValueError names what
/// was expected otherwise.
pub(crate) fn typed<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let arr = obj.cast::<PyArrayDyn<T>>().map_err(|_| {
        let got = obj
            .getattr("dtype")
            .map(|d| d.to_string())
            .unwrap_or_else(|_| {
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            });
        PyValueError::new_err(format!(
            "{name} must be a numpy array of {dtype} with shape {shape:?}, got {got}"
        ))
    })?;
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape {shape:?}, got {:?}",
            arr.shape()
        )));
    }
    if !arr.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name} must be C-contiguous (use numpy.ascontiguousarray)"
        )));
    }
    Ok(arr.clone())
}

/// Borrow an output array for writing; a read-only or already-borrowed array is a ValueError.
fn writable<'py, T: numpy::Element>(
    arr: &Bound<'py, PyArrayDyn<T>>,
    name: &str,
) -> PyResult<numpy::PyReadwriteArrayDyn<'py, T>> {
    arr.try_readwrite().map_err(|e| {
        PyValueError::new_err(format!(
            "{name} must be a writeable array not shared with another argument ({e})"
        ))
    })
}

/// N stair-climbing environments stepped in parallel in Rust.
#[pyclass(module = "stairdog._native")]
struct VecEnv {
    inner: stairdog_rl::VecEnv,
    config_toml: String,
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (config, num_envs, seed = 0, threads = 0))]
    fn new(
        py: Python<'_>,
        config: std::path::PathBuf,
        num_envs: usize,
        seed: u64,
        threads: usize,
    ) -> PyResult<Self> {
        let cfg =
            stairdog_rl::load_config(&config).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let config_toml = cfg.to_toml();
        let inner = py
            .detach(|| stairdog_rl::VecEnv::new(cfg, num_envs, seed, threads))
            .map_err(to_py)?;
        Ok(VecEnv { inner, config_toml })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }
    #[getter]
    fn action_dim(&self) -> usize {
        NUM_JOINTS
    }
    #[getter]
    fn num_threads(&self) -> usize {
        self.inner.num_threads()
    }
    #[getter]
    fn proprio_dim(&self) -> usize {
        self.inner.layout().proprio_dim()
    }
    #[getter]
    fn height_map_shape(&self) -> (usize, usize, usize) {
        let s = stairdog_rl::obs::layout::GRID_SIDE;
        (1, s, s)
    }
    #[getter]
    fn obs_layout(&self) -> Vec<(&'static str, usize, usize)> {
        obs_layout()
    }
    #[getter]
    fn step_dt(&self) -> f32 {
        self.inner.shared().cfg.step_dt_s()
    }
    #[getter]
    fn max_episode_length(&self) -> u32 {
        self.inner.shared().cfg.max_episode_steps()
    }
    #[getter]
    fn action_scale(&self) -> f32 {
        self.inner.shared().cfg.action.scale
    }
    #[getter]
    fn default_joint_pos<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.inner.shared().default_q)
    }
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.shared().model.joint_names().to_vec()
    }
    #[getter]
    fn reward_terms(&self) -> Vec<&'static str> {
        self.inner.shared().rewards.names().to_vec()
    }
    /// Number of curriculum levels (the length of the per-level info arrays).
    #[getter]
    fn num_levels(&self) -> usize {
        self.inner.shared().bank.num_levels()
    }
    #[getter]
    fn config_toml(&self) -> &str {
        &self.config_toml
    }
    /// Current level of every env.
    fn levels<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.inner.envs().iter().map(|e| e.level() as i64).collect();
        PyArray1::from_vec(py, v)
    }

    /// Set every env's curriculum level (int array [num_envs]); applies from each env's next episode.
    fn set_levels(&mut self, levels: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.inner.num_envs();
        let arr = typed::<i64>(levels, "levels", "int64", &[n])?;
        let ro = arr.readonly();
        let mut v = Vec::with_capacity(n);
        for &l in ro.as_slice()? {
            if l < 0 {
                return Err(PyValueError::new_err(format!(
                    "levels must be >= 0, got {l}"
                )));
            }
            v.push(l as usize);
        }
        self.inner.set_levels(&v).map_err(to_py)
    }

    /// Reset every env; returns observations float32 [num_envs, obs_dim].
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let obs = PyArray2::<f32>::zeros(py, [self.inner.num_envs(), self.inner.obs_dim()], false);
        {
            let mut o = obs.readwrite();
            let os = o.as_slice_mut()?;
            let inner = &mut self.inner;
            py.detach(|| inner.reset(os)).map_err(to_py)?;
        }
        Ok(obs)
    }

    /// (indices int64 [K], observations float32 [K, obs_dim]) of the K envs whose episode ended
    /// in the last step: each one's last observation before its automatic reset (noise-free;
    /// zeros after a non-finite reset).
    fn final_observations<'py>(&self, py: Python<'py>) -> PyResult<FinalObs<'py>> {
        let d = self.inner.obs_dim();
        let (mut idx, mut flat) = (Vec::new(), Vec::new());
        for (i, o) in self.inner.final_obs() {
            idx.push(i as i64);
            flat.extend_from_slice(o);
        }
        let k = idx.len();
        let obs = numpy::ndarray::Array2::from_shape_vec((k, d), flat)
            .map_err(|e| PyValueError::new_err(format!("final observations: {e}")))?;
        Ok((
            PyArray1::from_vec(py, idx),
            PyArray2::from_owned_array(py, obs),
        ))
    }

    /// Step with actions float32 [num_envs, 12]; returns (obs, rewards, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.inner.num_envs();
        let obs = PyArray2::<f32>::zeros(py, [n, self.inner.obs_dim()], false);
        let rew = PyArray1::<f32>::zeros(py, [n], false);
        let term = PyArray1::<bool>::zeros(py, [n], false);
        let trunc = PyArray1::<bool>::zeros(py, [n], false);
        let info = self.step_into(
            py,
            actions,
            obs.as_any(),
            rew.as_any(),
            term.as_any(),
            trunc.as_any(),
        )?;
        Ok((obs, rew, term, trunc, info))
    }

    /// Step into preallocated arrays (obs float32 [N, obs_dim], rewards float32 [N], terminated
    /// and truncated bool [N]); returns the info dict.
    fn step_into<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        obs: &Bound<'py, PyAny>,
        rewards: &Bound<'py, PyAny>,
        terminated: &Bound<'py, PyAny>,
        truncated: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.inner.num_envs();
        let a = typed::<f32>(actions, "actions", "float32", &[n, NUM_JOINTS])?;
        let o = typed::<f32>(obs, "obs", "float32", &[n, self.inner.obs_dim()])?;
        let r = typed::<f32>(rewards, "rewards", "float32", &[n])?;
        let te = typed::<bool>(terminated, "terminated", "bool", &[n])?;
        let tr = typed::<bool>(truncated, "truncated", "bool", &[n])?;
        let info = {
            let a = a.readonly();
            let (mut o, mut r, mut te, mut tr) = (
                writable(&o, "obs")?,
                writable(&r, "rewards")?,
                writable(&te, "terminated")?,
                writable(&tr, "truncated")?,
            );
            let (a, o, r, te, tr) = (
                a.as_slice()?,
                o.as_slice_mut()?,
                r.as_slice_mut()?,
                te.as_slice_mut()?,
                tr.as_slice_mut()?,
            );
            let inner = &mut self.inner;
            py.detach(|| inner.step(a, o, r, te, tr)).map_err(to_py)?
        };
        info_dict(py, &info, self.inner.shared().rewards.names())
    }
}

fn info_dict<'py>(
    py: Python<'py>,
    info: &StepInfo,
    names: &[&str],
) -> PyResult<Bound<'py, PyDict>> {
    let ep = PyDict::new(py);
    ep.set_item("count", info.count)?;
    if info.count > 0 {
        for (name, v) in names.iter().zip(&info.term_means) {
            ep.set_item(format!("reward/{name}"), v)?;
        }
        ep.set_item("episode/length_s", info.length_s)?;
        ep.set_item("episode/success", info.success)?;
        ep.set_item("episode/fall", info.fall)?;
        ep.set_item("episode/timeout", info.timeout)?;
        ep.set_item("episode/fall_base", info.fall_base)?;
        ep.set_item("episode/fall_head", info.fall_head)?;
        ep.set_item("episode/fall_tilt", info.fall_tilt)?;
        ep.set_item("episode/fall_off_path", info.fall_off_path)?;
        ep.set_item("episode/fall_wall", info.fall_wall)?;
    }
    let d = PyDict::new(py);
    d.set_item("episode", ep)?;
    d.set_item("curriculum/mean_level", info.mean_level)?;
    for (key, counts) in [
        ("curriculum/level_hist", &info.level_hist),
        ("curriculum/ended_by_level", &info.ended_by_level),
        ("curriculum/success_by_level", &info.success_by_level),
        ("curriculum/fall_by_level", &info.fall_by_level),
    ] {
        let v: Vec<i64> = counts.iter().map(|&x| x as i64).collect();
        d.set_item(key, PyArray1::from_vec(py, v))?;
    }
    d.set_item("non_finite_resets", info.non_finite_resets)?;
    Ok(d)
}

/// An exported ONNX policy run by tract, as the `eval` binary runs it.
#[pyclass(module = "stairdog._native", name = "OnnxPolicy")]
struct OnnxPolicy {
    inner: stairdog_rl::policy::OnnxPolicy,
}

#[pymethods]
impl OnnxPolicy {
    /// Load `path` (ONNX with its sidecar JSON or embedded card); ValueError if unusable.
    #[new]
    fn new(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let inner = py
            .detach(|| stairdog_rl::policy::OnnxPolicy::load(&path))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(OnnxPolicy { inner })
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }
    #[getter]
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }
    #[getter]
    fn path(&self) -> std::path::PathBuf {
        self.inner.path().to_path_buf()
    }

    /// Actions float32 [n, action_dim] for observations float32 [n, obs_dim] (C-contiguous).
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = leading_dim(obs);
        let o = typed::<f32>(obs, "obs", "float32", &[n, self.inner.obs_dim()])?;
        let out = PyArray2::<f32>::zeros(py, [n, self.inner.action_dim()], false);
        {
            let o = o.readonly();
            let mut a = out.readwrite();
            let (o, a) = (o.as_slice()?, a.as_slice_mut()?);
            let inner = &self.inner;
            py.detach(|| inner.act(o, a))
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        }
        Ok(out)
    }
}

fn config_err(e: stairdog_rl::ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn table_text(t: &toml::Table) -> PyResult<String> {
    toml::to_string(t).map_err(|e| PyRuntimeError::new_err(format!("config to TOML: {e}")))
}

/// A config file's `base` chain as the Rust loader reads it, in one pass: (the files, base-most
/// first, each as (path, its own tables as TOML text, `base` removed); the whole document,
/// deep-merged, `base` removed, learner tables included, as TOML text). ValueError naming the
/// file for an unreadable file, invalid TOML or a `base` cycle.
#[pyfunction]
fn config_chain(path: std::path::PathBuf) -> PyResult<(Vec<(String, String)>, String)> {
    let layers = stairdog_rl::cfg::config_layers(&path).map_err(config_err)?;
    let mut merged = toml::Table::new();
    let mut files = Vec::with_capacity(layers.len());
    for (p, t) in layers {
        files.push((p.display().to_string(), table_text(&t)?));
        stairdog_rl::cfg::merge_into(&mut merged, t);
    }
    Ok((files, table_text(&merged)?))
}

/// One `KEY=VALUE` override (`--set`) as the TOML text of the nested table it stands for, read
/// as `train` and `eval` read it (TOML value, else a bare string). ValueError for a bad one.
#[pyfunction]
fn parse_override(item: &str) -> PyResult<String> {
    table_text(&stairdog_rl::cfg::parse_override(item).map_err(config_err)?)
}

/// Levels written as `eval --levels` takes them (`1-6`, `2-4,6`) -> sorted distinct levels.
/// ValueError naming the bad part.
#[pyfunction]
fn parse_levels(levels: &str) -> PyResult<Vec<usize>> {
    stairdog_rl::eval::parse_levels(levels)
        .map_err(|e| PyValueError::new_err(format!("levels: {e}")))
}

/// `eval`'s default choice of policy from folder `policies` for each stair type: (type, policy
/// file, note when the stage-1 policy stands in for a missing stage-2 one). ValueError when a
/// type has neither.
#[pyfunction]
fn default_policies(
    policies: std::path::PathBuf,
    terrains: Vec<String>,
) -> PyResult<Vec<(String, String, Option<String>)>> {
    let kinds = terrains
        .iter()
        .map(|t| evaluate::terrain_kind(t))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(stairdog_rl::eval::assign_from_dir(&policies, &kinds)
        .map_err(evaluate::eval_err)?
        .into_iter()
        .map(|a| {
            (
                a.kind.name().to_string(),
                a.path.display().to_string(),
                a.note,
            )
        })
        .collect())
}

/// (segment name, offset, size) of the declared observation layout (`obs::layout::SEGMENTS`).
fn obs_layout() -> Vec<(&'static str, usize, usize)> {
    stairdog_rl::obs::ObsLayout::default()
        .segments()
        .iter()
        .map(|s| (s.name, s.offset, s.size))
        .collect()
}

/// The compiled core of stairdog.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<VecEnv>()?;
    m.add_class::<OnnxPolicy>()?;
    m.add_class::<sim_bench::SimBatch>()?;
    m.add_class::<sim2sim::Sim2SimCell>()?;
    m.add_function(wrap_pyfunction!(sim2sim::write_sim2sim, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(config_chain, m)?)?;
    m.add_function(wrap_pyfunction!(parse_override, m)?)?;
    m.add_function(wrap_pyfunction!(parse_levels, m)?)?;
    m.add_function(wrap_pyfunction!(default_policies, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OBS_LAYOUT", obs_layout())?;
    m.add("NUM_JOINTS", NUM_JOINTS)?;
    Ok(())
}
