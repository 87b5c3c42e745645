//! `frta.Scenario`: a world of robots and tasks (the paper's instances, the firebird team,
//! or the scenario format's JSON).

use std::path::PathBuf;
use std::sync::Arc;

use frta_sim::Scenario as RustScenario;
use pyo3::prelude::*;

use crate::errors;

/// The largest scenario file read (a scenario's own limits bound what it holds; this bounds
/// the read).
const MAX_FILE_BYTES: u64 = 256 << 20;

/// A scenario (immutable; shared by every run that uses it).
#[pyclass(module = "frta", name = "Scenario", frozen)]
pub(crate) struct Scenario {
    pub(crate) inner: Arc<RustScenario>,
}

#[pymethods]
impl Scenario {
    /// Instance `n` (1 to 4) of the paper.
    #[staticmethod]
    fn paper_instance(py: Python<'_>, n: i64) -> PyResult<Self> {
        let n = u32::try_from(n).map_err(|_| {
            errors::config(
                py,
                "n",
                format!("invalid parameter n: the paper has instances 1 to 4, got {n}"),
            )
        })?;
        RustScenario::paper_instance(n)
            .map(Self::of)
            .map_err(|e| errors::sim(py, &e))
    }

    /// The firebird team (the paper's § 6 mission).
    #[staticmethod]
    fn firebird(py: Python<'_>) -> PyResult<Self> {
        frta_lab::firebird::scenario()
            .map(Self::of)
            .map_err(|e| errors::sim(py, &e))
    }

    /// A scenario from its JSON text (docs/scenario-format.md); `name` is used when the text
    /// names none.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario"))]
    fn from_json(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        RustScenario::from_json(text, name)
            .map(Self::of)
            .map_err(|e| errors::sim(py, &e))
    }

    /// A scenario from a JSON file (a `str` or `os.PathLike`).
    #[staticmethod]
    fn from_json_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let len = std::fs::metadata(&path)?.len();
        if len > MAX_FILE_BYTES {
            return Err(errors::with_attr::<errors::ScenarioError>(
                py,
                format!(
                    "{}: {len} bytes, more than the {MAX_FILE_BYTES} a scenario file may have",
                    path.display()
                ),
                "line",
                None,
            ));
        }
        RustScenario::from_path(&path)
            .map(Self::of)
            .map_err(|e| errors::sim(py, &e))
    }

    /// The scenario as JSON (the scenario format; `from_json` reads it back).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// How many robots.
    #[getter]
    fn robot_count(&self) -> usize {
        self.inner.robots.len()
    }

    /// How many tasks.
    #[getter]
    fn task_count(&self) -> usize {
        self.inner.tasks.len()
    }

    /// The mission's length in ticks.
    #[getter]
    fn mission_ticks(&self) -> u32 {
        self.inner.mission_ticks
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, robots={}, tasks={}, mission_ticks={})",
            self.inner.name,
            self.inner.robots.len(),
            self.inner.tasks.len(),
            self.inner.mission_ticks
        )
    }
}

impl Scenario {
    fn of(s: RustScenario) -> Self {
        Scenario { inner: Arc::new(s) }
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()
}
