//! Many runs: `experiment`, `reproduce_paper`, and the conformance suite of allocators.
//!
//! The runs execute on all cores with the GIL released; the calling thread wakes every
//! [`POLL_MS`] to check for Ctrl-C (`KeyboardInterrupt` stops the runs: none starts after it)
//! and to report progress.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use frta_lab::paper;
use frta_sim::{Cell, Experiment, ExperimentReport, MAX_RUNS, SimError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::{Algorithm, run_config, u64_arg};
use crate::scenario::Scenario;
use crate::{errors, json};

/// How often the calling thread checks for Ctrl-C and reports progress while runs execute.
const POLL_MS: u64 = 50;

/// What the calling thread keeps while runs execute: the progress callback, what it last
/// reported, and the exception that stops the runs (Ctrl-C's, or the callback's own).
struct Watch {
    progress: Option<Py<PyAny>>,
    reported: usize,
    stop: Option<PyErr>,
}

impl Watch {
    /// Checks for a signal (when `signals`) and reports progress if it moved; either one's
    /// exception sets `cancel`.
    fn poll(
        &mut self,
        py: Python<'_>,
        signals: bool,
        (done, total): (usize, usize),
        cancel: &AtomicBool,
    ) {
        if signals
            && self.stop.is_none()
            && let Err(e) = py.check_signals()
        {
            self.stop = Some(e);
        }
        if let (Some(p), None) = (&self.progress, &self.stop)
            && done != self.reported
        {
            self.reported = done;
            if let Err(e) = p.bind(py).call1((done, total)) {
                self.stop = Some(e);
            }
        }
        if self.stop.is_some() {
            cancel.store(true, Ordering::Relaxed);
        }
    }
}

/// Runs `exp` on its threads while this thread watches for signals and reports progress
/// (`progress(done, total)`, from this thread only; once more at the end).
fn run_watched(
    py: Python<'_>,
    exp: &Experiment,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Result<ExperimentReport, SimError>> {
    let cancel = AtomicBool::new(false);
    let (done, total) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut watch = Watch {
        progress: progress.map(|p| p.clone().unbind()),
        reported: usize::MAX,
        stop: None,
    };
    let counts = || (done.load(Ordering::Relaxed), total.load(Ordering::Relaxed));
    let result = py.detach(|| {
        std::thread::scope(|s| {
            // The worker says when it ends, so that the wait ends then, not at the next poll.
            let (ended, wait) = std::sync::mpsc::channel::<()>();
            let (done, total, cancel) = (&done, &total, &cancel);
            let worker = s.spawn(move || {
                let r = exp.run_cancellable(
                    &|d, t| {
                        done.store(d, Ordering::Relaxed);
                        total.store(t, Ordering::Relaxed);
                    },
                    cancel,
                );
                let _ = ended.send(());
                r
            });
            while let Err(RecvTimeoutError::Timeout) =
                wait.recv_timeout(Duration::from_millis(POLL_MS))
            {
                Python::attach(|py| watch.poll(py, true, counts(), cancel));
            }
            worker.join()
        })
    });
    watch.poll(py, false, counts(), &cancel);
    if let Some(e) = watch.stop {
        return Err(e);
    }
    result.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("a run panicked"))
}

/// The results of an experiment for Python: its `results.json` text and one flat record per
/// cell.
fn results<'py>(
    py: Python<'py>,
    report: &ExperimentReport,
) -> PyResult<(String, Bound<'py, PyList>)> {
    let records = PyList::empty(py);
    for c in &report.results {
        let r = PyDict::new(py);
        r.set_item("scenario", &c.scenario)?;
        r.set_item("condition", &c.condition)?;
        r.set_item("algorithm", &c.algorithm)?;
        r.set_item("runs", c.runs)?;
        for (name, stat) in c.metrics.named() {
            r.set_item(format!("{name}_mean"), stat.mean)?;
            r.set_item(format!("{name}_sd"), stat.sd)?;
            r.set_item(format!("{name}_ci95"), stat.ci95)?;
        }
        records.append(r)?;
    }
    Ok((report.to_json(), records))
}

fn check_runs(py: Python<'_>, runs: u64) -> PyResult<()> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(errors::config(
            py,
            "runs",
            format!("invalid parameter runs: from 1 to {MAX_RUNS}, got {runs}"),
        ));
    }
    Ok(())
}

/// Every scenario with every algorithm, `runs` runs each; `(results.json, records)`.
#[pyfunction]
#[pyo3(signature = (scenarios, algorithms, runs, seed, dynamic, config, threads, progress))]
#[allow(clippy::too_many_arguments)]
fn experiment<'py>(
    py: Python<'py>,
    scenarios: Vec<PyRef<'py, Scenario>>,
    algorithms: Vec<Bound<'py, PyAny>>,
    runs: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    dynamic: bool,
    config: Option<&str>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<(String, Bound<'py, PyList>)> {
    let runs = u64_arg(py, runs, "runs")?;
    check_runs(py, runs)?;
    let seed = u64_arg(py, seed, "seed")?;
    let config = run_config(py, config, dynamic)?;
    let algs: Vec<Algorithm> = algorithms
        .iter()
        .map(Algorithm::of)
        .collect::<PyResult<_>>()?;
    if scenarios.is_empty() || algs.is_empty() {
        return Err(errors::config(
            py,
            "scenarios",
            "an experiment needs at least one scenario and one algorithm".into(),
        ));
    }
    let condition = if dynamic { "dynamic" } else { "static" };
    let cells = scenarios
        .iter()
        .flat_map(|s| {
            algs.iter().map(|a| Cell {
                scenario: s.inner.clone(),
                condition: condition.into(),
                config: config.clone(),
                algorithm: a.allocator.clone(),
            })
        })
        .collect();
    let exp = Experiment {
        cells,
        runs,
        seed,
        threads,
    };
    match run_watched(py, &exp, progress.as_ref())? {
        Ok(report) => results(py, &report),
        Err(e) => Err(algs
            .iter()
            .find_map(|a| a.bridge.as_ref().and_then(|b| b.take_error()))
            .unwrap_or_else(|| errors::sim(py, &e))),
    }
}

/// The paper's experiment (instances 1-4, static and dynamic, its six algorithms):
/// `(results.json, records, claims)`.
#[pyfunction]
#[pyo3(signature = (runs, seed, threads, progress))]
fn reproduce_paper<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<(String, Bound<'py, PyList>, Bound<'py, PyAny>)> {
    let runs = u64_arg(py, runs, "runs")?;
    check_runs(py, runs)?;
    let seed = match seed {
        Some(s) if !s.is_none() => u64_arg(py, s, "seed")?,
        _ => paper::DEFAULT_SEED,
    };
    let exp = paper::experiment(
        &[1, 2, 3, 4],
        &["static", "dynamic"],
        &paper::ALGORITHMS,
        runs,
        seed,
        threads,
    )
    .map_err(|e| errors::sim(py, &e))?;
    let report = run_watched(py, &exp, progress.as_ref())?.map_err(|e| errors::sim(py, &e))?;
    let claims = paper::claims().map_err(|e| errors::sim(py, &e))?;
    let checked = paper::check_claims(&report, &claims);
    let list = PyList::empty(py);
    for c in &checked {
        let d = PyDict::new(py);
        d.set_item("id", &c.claim.id)?;
        d.set_item("text", &c.claim.text)?;
        d.set_item("reproduced", c.reproduced())?;
        d.set_item("checks", json::serialize(py, &c.checks)?)?;
        list.append(d)?;
    }
    let (text, records) = results(py, &report)?;
    Ok((text, records, list.into_any()))
}

/// Runs the conformance suite on `allocator`; `None`, or the violation as a dict.
#[pyfunction]
fn conformance_check<'py>(
    py: Python<'py>,
    allocator: &Bound<'py, PyAny>,
    cases: usize,
    seed: &Bound<'py, PyAny>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let seed = u64_arg(py, seed, "seed")?;
    let alg = Algorithm::of(allocator)?;
    let a: Arc<dyn frta_alloc::Allocator> = alg.allocator.clone();
    let verdict = py.detach(|| frta_alloc::testing::check(a.as_ref(), cases, seed));
    if let Some(e) = alg.bridge.as_ref().and_then(|b| b.take_error()) {
        return Err(e);
    }
    let Err(v) = verdict else {
        return Ok(None);
    };
    let d = PyDict::new(py);
    d.set_item("message", v.to_string())?;
    d.set_item("rule", v.property)?;
    d.set_item("case", v.case)?;
    d.set_item("detail", &v.detail)?;
    d.set_item("draw_seed", v.draw_seed)?;
    match &v.situation {
        Some(s) => {
            let sit = PyDict::new(py);
            sit.set_item("affinity", s.affinity.clone())?;
            sit.set_item("position", (s.position.x, s.position.y))?;
            sit.set_item("planned", (s.planned.x, s.planned.y))?;
            sit.set_item("available", s.available)?;
            sit.set_item("busy", s.busy)?;
            sit.set_item("speed", s.speed)?;
            let tasks = PyList::empty(py);
            for t in &s.tasks {
                let td = PyDict::new(py);
                td.set_item("id", t.id.0)?;
                td.set_item("position", (t.position.x, t.position.y))?;
                td.set_item("target_type", t.target_type)?;
                td.set_item("execution_ticks", t.execution_ticks)?;
                td.set_item("stimulus", t.stimulus)?;
                tasks.append(td)?;
            }
            sit.set_item("tasks", tasks)?;
            d.set_item("situation", sit)?;
        }
        None => d.set_item("situation", py.None())?,
    }
    Ok(Some(d))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(experiment, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce_paper, m)?)?;
    m.add_function(wrap_pyfunction!(conformance_check, m)?)?;
    Ok(())
}
