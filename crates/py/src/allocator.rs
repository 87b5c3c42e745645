//! Allocators written in Python, as [`frta_alloc::Allocator`]s: the bridge that calls a
//! `frta.Allocator` subclass's `select(robot, candidates, rng)` at each token visit.
//!
//! The bridge owns what Python cannot be trusted with: the cost of each pick (the paper's cost
//! model along the chain of picks, as every allocator of the crates reports it) and the
//! random numbers (each visit's NumPy `Generator` is set from two draws of the run's
//! allocation stream, so a run is reproducible and no other stream moves). An exception
//! raised in `select` is kept and raised again, traceback intact, when the run stops.

use std::sync::Mutex;

use frta_alloc::rand_core::Rng;
use frta_alloc::{
    AllocError, Allocator, Chain, CostModel, Pick, Point, RobotView, Selection, TaskId, TaskView,
    Workspace,
};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// How many picks past the candidates' count a selection is read for (the rest would repeat
/// tasks, which the conformance suite reports; an endless iterator is refused at this).
const MAX_EXTRA_PICKS: usize = 64;

/// The PCG64 increment of every visit's generator (any odd number; PCG's default stream).
const PCG_INCREMENT: u128 = 0x5851_f42d_4c95_7f2d_1405_7b7e_f767_814f;

/// The robot holding the token, as `select` sees it.
#[pyclass(module = "frta", name = "Robot", frozen, get_all)]
pub(crate) struct Robot {
    /// Its id.
    id: u32,
    /// Where it is, `(x, y)`.
    position: (f64, f64),
    /// Where it will be after its scheduled work, `(x, y)`.
    planned: (f64, f64),
    /// The resource it can still commit, in ticks.
    available: u32,
    /// Its speed, pixels per tick.
    speed: f64,
    /// Whether it has work scheduled.
    busy: bool,
    /// Its affinity per target type (read-only NumPy array).
    affinity: Py<PyAny>,
}

#[pymethods]
impl Robot {
    fn __repr__(&self) -> String {
        format!(
            "Robot(id={}, position={:?}, planned={:?}, available={}, speed={}, busy={})",
            self.id, self.position, self.planned, self.available, self.speed, self.busy
        )
    }
}

/// The token's unallocated tasks, in token order (read-only NumPy arrays).
#[pyclass(module = "frta", name = "Candidates", frozen)]
pub(crate) struct Candidates {
    /// Task ids.
    #[pyo3(get)]
    ids: Py<PyAny>,
    /// Positions, shape `(n, 2)`.
    #[pyo3(get)]
    positions: Py<PyAny>,
    /// Target types (columns of the affinity table).
    #[pyo3(get)]
    target_types: Py<PyAny>,
    /// Execution ticks.
    #[pyo3(get)]
    execution_ticks: Py<PyAny>,
    /// Stimuli of the response threshold model.
    #[pyo3(get)]
    stimuli: Py<PyAny>,
    /// How many (`len()`; no attribute of its own).
    len: usize,
}

#[pymethods]
impl Candidates {
    fn __len__(&self) -> usize {
        self.len
    }

    fn __repr__(&self) -> String {
        format!("Candidates({} tasks)", self.len)
    }
}

/// A read-only NumPy array of `values`.
fn frozen<'py, T: numpy::Element>(py: Python<'py>, values: Vec<T>) -> Py<PyAny> {
    let a = PyArray1::from_vec(py, values);
    let _ = a.readwrite().make_nonwriteable();
    a.into_any().unbind()
}

fn robot_object(py: Python<'_>, r: &RobotView<'_>) -> Robot {
    Robot {
        id: r.id.0,
        position: (r.position.x, r.position.y),
        planned: (r.planned.x, r.planned.y),
        available: r.available,
        speed: r.speed,
        busy: r.busy,
        affinity: frozen(py, r.affinity.to_vec()),
    }
}

fn candidates_object(py: Python<'_>, tasks: &[TaskView]) -> PyResult<Candidates> {
    let xy: Vec<f64> = tasks
        .iter()
        .flat_map(|t| [t.position.x, t.position.y])
        .collect();
    let positions = PyArray1::from_vec(py, xy).reshape([tasks.len(), 2])?;
    let _ = positions.readwrite().make_nonwriteable();
    Ok(Candidates {
        ids: frozen(py, tasks.iter().map(|t| t.id.0).collect()),
        positions: positions.into_any().unbind(),
        target_types: frozen(py, tasks.iter().map(|t| t.target_type as u64).collect()),
        execution_ticks: frozen(py, tasks.iter().map(|t| t.execution_ticks).collect()),
        stimuli: frozen(py, tasks.iter().map(|t| t.stimulus).collect()),
        len: tasks.len(),
    })
}

/// A NumPy generator and its bit generator, reused across visits.
struct Generator {
    bits: Py<PyAny>,
    generator: Py<PyAny>,
}

/// A Python allocator as an [`Allocator`].
pub(crate) struct Bridge {
    select: Py<PyAny>,
    name: String,
    max_picks: Option<usize>,
    cost: CostModel,
    /// Generators not in use (one per thread calling at once).
    generators: Mutex<Vec<Generator>>,
    /// The first exception `select` raised.
    error: Mutex<Option<PyErr>>,
}

impl Bridge {
    /// The bridge to `obj`, an instance of a `frta.Allocator` subclass.
    pub(crate) fn new(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        let bad = |what: String| PyErr::new::<crate::errors::AllocatorError, _>(what);
        let name: String = obj
            .getattr("name")
            .and_then(|n| n.extract())
            .map_err(|_| bad("an allocator's `name` must be a str".into()))?;
        if name.is_empty() {
            return Err(bad("an allocator's `name` must not be empty".into()));
        }
        let max_picks: Option<usize> =
            obj.getattr("max_picks")
                .and_then(|n| n.extract())
                .map_err(|_| {
                    bad("an allocator's `max_picks` must be a non-negative int or None".into())
                })?;
        let select = obj.getattr("select")?;
        if !select.is_callable() {
            return Err(bad(format!("allocator {name}: `select` is not callable")));
        }
        Ok(Bridge {
            select: select.unbind(),
            name,
            max_picks,
            cost: CostModel::default(),
            generators: Mutex::new(Vec::new()),
            error: Mutex::new(None),
        })
    }

    /// The exception `select` raised, if any (taken: a second call gives `None`).
    pub(crate) fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok()?.take()
    }

    fn keep(&self, e: PyErr) -> AllocError {
        let message = e.to_string();
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
        AllocError::InvalidParameter {
            name: "select",
            reason: format!("allocator {} raised {message}", self.name),
        }
    }

    /// A generator set from two draws of `rng`.
    fn generator(&self, py: Python<'_>, rng: &mut dyn Rng) -> PyResult<Generator> {
        let pooled = self.generators.lock().ok().and_then(|mut g| g.pop());
        let g = match pooled {
            Some(g) => g,
            None => {
                let random = py.import("numpy.random")?;
                let bits = random.getattr("PCG64")?.call1((0,))?;
                let generator = random.getattr("Generator")?.call1((&bits,))?;
                Generator {
                    bits: bits.unbind(),
                    generator: generator.unbind(),
                }
            }
        };
        let state = (u128::from(rng.next_u64()) << 64) | u128::from(rng.next_u64());
        let inner = PyDict::new(py);
        inner.set_item("state", state)?;
        inner.set_item("inc", PCG_INCREMENT)?;
        let full = PyDict::new(py);
        full.set_item("bit_generator", "PCG64")?;
        full.set_item("state", inner)?;
        full.set_item("has_uint32", 0)?;
        full.set_item("uinteger", 0)?;
        g.bits.bind(py).setattr("state", full)?;
        Ok(g)
    }

    /// Calls `select` and reads its picks (costs measured here).
    fn call(
        &self,
        py: Python<'_>,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        rng: &mut dyn Rng,
        out: &mut Selection,
    ) -> PyResult<()> {
        let g = self.generator(py, rng)?;
        let args = (
            Bound::new(py, robot_object(py, robot))?,
            Bound::new(py, candidates_object(py, candidates)?)?,
            g.generator.bind(py).clone(),
        );
        let result = self.select.bind(py).call1(args);
        if let Ok(mut pool) = self.generators.lock() {
            pool.push(g);
        }
        self.read_picks(robot, candidates, &result?, out)
    }

    fn read_picks(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        result: &Bound<'_, PyAny>,
        out: &mut Selection,
    ) -> PyResult<()> {
        let bad = |what: String| {
            PyErr::new::<crate::errors::AllocatorError, _>(format!(
                "allocator {}: {what}",
                self.name
            ))
        };
        if result.is_none() {
            return Ok(());
        }
        let mut chain = Chain::of(robot);
        // Beyond this many a selection repeats a task whatever it holds: reading stops there
        // (an endless iterator ends the run, not the process).
        let most = candidates.len() + MAX_EXTRA_PICKS;
        for (k, item) in result
            .try_iter()
            .map_err(|_| bad("select must return task ids or (id, capability) pairs".into()))?
            .enumerate()
        {
            if k == most {
                return Err(bad(format!(
                    "select returned more than {most} picks of {} candidates",
                    candidates.len()
                )));
            }
            let item = item?;
            let (id, capability): (u32, f64) = if let Ok(t) = item.cast::<PyTuple>() {
                t.extract()
                    .map_err(|_| bad(format!("{t} is not an (id, capability) pair")))?
            } else {
                (
                    item.extract()
                        .map_err(|_| bad(format!("{item} is not a task id")))?,
                    0.0,
                )
            };
            let Some(t) = candidates.iter().find(|t| t.id == TaskId(id)) else {
                return Err(bad(format!(
                    "select returned task {id}, which is not a candidate"
                )));
            };
            let cost = chain.cost(&self.cost, robot, t);
            out.picks.push(Pick {
                task: t.id,
                capability,
                cost,
            });
            chain = chain.then(t, cost);
        }
        Ok(())
    }
}

impl Allocator for Bridge {
    fn name(&self) -> &str {
        &self.name
    }

    fn max_picks(&self) -> Option<usize> {
        self.max_picks
    }

    fn select_into(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        rng: &mut dyn Rng,
        _ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        out.clear();
        Python::attach(|py| self.call(py, robot, candidates, rng, out)).map_err(|e| self.keep(e))
    }
}

/// Whether `obj` is an allocator written in Python (an instance of `frta.Allocator`).
pub(crate) fn is_python_allocator(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let base = obj.py().import("frta")?.getattr("Allocator")?;
    obj.is_instance(&base)
}

/// The resource a task costs a robot under the paper's cost model (Eq. 4 with the \[48\]
/// offsets): travel from `start` to `task` plus `execution_ticks`, the busy offset when the
/// robot has work scheduled. What the simulator charges each pick of a Python allocator.
#[pyfunction]
#[pyo3(signature = (start, task, *, busy, speed, execution_ticks))]
fn task_cost(
    py: Python<'_>,
    start: (f64, f64),
    task: (f64, f64),
    busy: bool,
    speed: f64,
    execution_ticks: u32,
) -> PyResult<u32> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(crate::errors::config(
            py,
            "speed",
            format!("invalid parameter speed: a finite number above 0, got {speed}"),
        ));
    }
    let (a, b) = (Point::new(start.0, start.1), Point::new(task.0, task.1));
    if !(a.is_finite() && b.is_finite()) {
        return Err(crate::errors::config(
            py,
            "position",
            format!("invalid parameter position: finite coordinates, got {start:?} and {task:?}"),
        ));
    }
    Ok(CostModel::default().cost(a, b, busy, speed, execution_ticks))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Robot>()?;
    m.add_class::<Candidates>()?;
    m.add_function(wrap_pyfunction!(task_cost, m)?)
}
