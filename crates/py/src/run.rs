//! Runs: `simulate`, `World`, and what they share (the algorithm by name or in Python, the
//! configuration with the dynamic condition, the seeds).

use std::sync::Arc;

use frta_alloc::{ALGORITHM_NAMES, Allocator};
use frta_sim::{NoObserver, SimConfig, TaskStatus, Tokens};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::allocator::{Bridge, is_python_allocator};
use crate::scenario::Scenario;
use crate::{config, errors, json};

mod experiment;

/// An algorithm for a run: the allocator, and the bridge when it is written in Python (whose
/// exception, if `select` raised one, is what the run raises).
#[derive(Clone)]
pub(crate) struct Algorithm {
    pub(crate) allocator: Arc<dyn Allocator>,
    pub(crate) bridge: Option<Arc<Bridge>>,
}

impl Algorithm {
    /// A name of `frta.ALGORITHMS` or an instance of a `frta.Allocator` subclass.
    pub(crate) fn of(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let py = obj.py();
        if let Ok(name) = obj.extract::<String>() {
            return frta_alloc::by_name(&name)
                .map(|a| Algorithm {
                    allocator: Arc::from(a),
                    bridge: None,
                })
                .ok_or_else(|| {
                    errors::config(
                        py,
                        "algorithm",
                        format!(
                            "unknown algorithm '{name}' (expected one of {}, or a frta.Allocator)",
                            ALGORITHM_NAMES.join(", ")
                        ),
                    )
                });
        }
        if !is_python_allocator(obj)? {
            return Err(errors::config(
                py,
                "algorithm",
                format!(
                    "an algorithm is a name or a frta.Allocator instance, got {}",
                    obj.get_type().name()?
                ),
            ));
        }
        let bridge = Arc::new(Bridge::new(obj)?);
        Ok(Algorithm {
            allocator: bridge.clone(),
            bridge: Some(bridge),
        })
    }

    /// The error a run of this algorithm raises for `e`: `select`'s own exception first.
    pub(crate) fn error(&self, py: Python<'_>, e: &frta_sim::SimError) -> PyErr {
        self.bridge
            .as_ref()
            .and_then(|b| b.take_error())
            .unwrap_or_else(|| errors::sim(py, e))
    }
}

/// The configuration of a run: `config` (JSON of `frta.SimConfig`) with the paper's dynamic
/// condition when `dynamic`.
pub(crate) fn run_config(
    py: Python<'_>,
    config: Option<&str>,
    dynamic: bool,
) -> PyResult<SimConfig> {
    let mut c = match config {
        Some(text) => config::parse(py, text)?,
        None => SimConfig::default(),
    };
    if dynamic {
        if c.failures != frta_sim::FailureModel::None {
            return Err(errors::config(
                py,
                "failures",
                "dynamic=True sets the paper's failures; give failures in the config or dynamic=True, not both".into(),
            ));
        }
        c.failures = SimConfig::dynamic_scenario().failures;
    }
    Ok(c)
}

/// A seed or run index: a Python int from 0 to 2^64 - 1.
pub(crate) fn u64_arg(py: Python<'_>, value: &Bound<'_, PyAny>, field: &str) -> PyResult<u64> {
    value.extract::<u64>().map_err(|_| {
        errors::config(
            py,
            field,
            format!("invalid parameter {field}: an int from 0 to 2**64 - 1, got {value}"),
        )
    })
}

/// The seed of run `run` of an experiment with master seed `master`.
#[pyfunction]
fn run_seed(py: Python<'_>, master: &Bound<'_, PyAny>, run: &Bound<'_, PyAny>) -> PyResult<u64> {
    Ok(frta_sim::rng::run_seed(
        u64_arg(py, master, "master")?,
        u64_arg(py, run, "run")?,
    ))
}

/// What a run takes besides its scenario, read from `simulate`'s and `World`'s arguments.
struct RunArgs {
    algorithm: Algorithm,
    config: SimConfig,
    seed: u64,
    run: u64,
}

impl RunArgs {
    fn of(
        py: Python<'_>,
        algorithm: &Bound<'_, PyAny>,
        (seed, run): (&Bound<'_, PyAny>, &Bound<'_, PyAny>),
        dynamic: bool,
        config: Option<&str>,
    ) -> PyResult<Self> {
        Ok(RunArgs {
            algorithm: Algorithm::of(algorithm)?,
            config: run_config(py, config, dynamic)?,
            seed: u64_arg(py, seed, "seed")?,
            run: u64_arg(py, run, "run")?,
        })
    }
}

/// One run; its report as a dict (the Rust `RunReport`'s JSON form).
#[pyfunction]
#[pyo3(signature = (scenario, algorithm, seed, run, dynamic, config))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    algorithm: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    run: &Bound<'py, PyAny>,
    dynamic: bool,
    config: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = RunArgs::of(py, algorithm, (seed, run), dynamic, config)?;
    let report = py.detach(|| {
        let alloc = a.algorithm.allocator.as_ref();
        frta_sim::simulate(
            &scenario.inner,
            alloc,
            &a.config,
            a.seed,
            a.run,
            &mut NoObserver,
        )
    });
    match report {
        Ok(r) => json::serialize(py, &r),
        Err(e) => Err(a.algorithm.error(py, &e)),
    }
}

/// What a `World` owns while its run borrows it.
pub(crate) struct Owner {
    pub(crate) scenario: Arc<frta_sim::Scenario>,
    pub(crate) allocator: Arc<dyn Allocator>,
    pub(crate) config: SimConfig,
}

type RustWorld<'a> = frta_sim::World<'a>;

self_cell::self_cell!(
    pub(crate) struct WorldCell {
        owner: Owner,
        #[not_covariant]
        dependent: RustWorld,
    }
);

/// A run stepped tick by tick (the one-token world).
#[pyclass(module = "frta", name = "World")]
struct World {
    cell: WorldCell,
    algorithm: Algorithm,
}

#[pymethods]
impl World {
    #[new]
    #[pyo3(signature = (scenario, algorithm, seed, run, dynamic, config))]
    fn new(
        py: Python<'_>,
        scenario: &Scenario,
        algorithm: &Bound<'_, PyAny>,
        seed: &Bound<'_, PyAny>,
        run: &Bound<'_, PyAny>,
        dynamic: bool,
        config: Option<&str>,
    ) -> PyResult<Self> {
        let RunArgs {
            algorithm,
            config,
            seed,
            run,
        } = RunArgs::of(py, algorithm, (seed, run), dynamic, config)?;
        if config.tokens != Tokens::One {
            return Err(errors::config(
                py,
                "tokens",
                "World is the one-token world; simulate runs the regions of more tokens".into(),
            ));
        }
        let owner = Owner {
            scenario: scenario.inner.clone(),
            allocator: algorithm.allocator.clone(),
            config,
        };
        let cell = WorldCell::try_new(owner, |o| {
            frta_sim::World::new(&o.scenario, o.allocator.as_ref(), &o.config, seed, run)
        })
        .map_err(|e| algorithm.error(py, &e))?;
        Ok(World { cell, algorithm })
    }

    /// Simulates one tick; whether the run goes on (False once it has ended).
    fn step(&mut self, py: Python<'_>) -> PyResult<bool> {
        let result = self.cell.with_dependent_mut(|_, w| {
            if w.is_done() {
                return Ok(false);
            }
            w.step().map(|_| !w.is_done())
        });
        result.map_err(|e| self.algorithm.error(py, &e))
    }

    /// The ticks simulated so far.
    #[getter]
    fn tick(&self) -> u32 {
        self.cell.with_dependent(|_, w| w.tick())
    }

    /// Whether the run has ended.
    #[getter]
    fn is_done(&self) -> bool {
        self.cell.with_dependent(|_, w| w.is_done())
    }

    /// The robots' positions, shape `(robots, 2)`.
    fn robot_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (xy, n) = self.cell.with_dependent(|_, w| {
            let xy: Vec<f64> = w
                .robots()
                .iter()
                .flat_map(|r| [r.position.x, r.position.y])
                .collect();
            (xy, w.robots().len())
        });
        Ok(PyArray1::from_vec(py, xy).reshape([n, 2])?.into_any())
    }

    /// One status per task, in scenario order: "pending", "open", "claimed", "completed" or
    /// "missed".
    fn task_status(&self) -> Vec<&'static str> {
        self.cell
            .with_dependent(|_, w| w.task_status().iter().map(status_name).collect())
    }

    /// The run's report so far (at the end: the report `simulate` gives), as a dict.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let r = self.cell.with_dependent(|_, w| w.report());
        json::serialize(py, &r)
    }
}

/// A task status's name, as `World.task_status` gives it.
pub(crate) fn status_name(s: &TaskStatus) -> &'static str {
    match s {
        TaskStatus::Pending => "pending",
        TaskStatus::Open => "open",
        TaskStatus::Claimed { .. } => "claimed",
        TaskStatus::Completed { .. } => "completed",
        TaskStatus::Missed { .. } => "missed",
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ALGORITHMS", ALGORITHM_NAMES.to_vec())?;
    m.add("PAPER_SEED", frta_lab::paper::DEFAULT_SEED)?;
    m.add_function(wrap_pyfunction!(run_seed, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<World>()?;
    experiment::register(m)
}
