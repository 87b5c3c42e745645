//! `frta.fuzzy.Engine`: a fuzzy inference engine read from FLL or FIS, or a preset,
//! evaluated over NumPy arrays.

use std::path::PathBuf;

use frta_fuzzy::{Defuzzifier, Engine as RustEngine, FuzzyError as RustFuzzyError, presets};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyAny;

use crate::errors;

/// Batches of at least this many points are evaluated with the GIL released (below it, the
/// release costs more than it frees).
const DETACH_POINTS: usize = 256;

/// The largest FLL or FIS file read (the engine's own limits bound what it holds; this bounds
/// the read).
const MAX_FILE_BYTES: u64 = 16 << 20;

/// A fuzzy inference engine.
#[pyclass(module = "frta.fuzzy", name = "Engine", frozen)]
pub(crate) struct Engine {
    /// The engine as defined (its own defuzzifiers: for a file, the tool's sampled ones).
    engine: RustEngine,
    /// The same engine with every sampled defuzzifier made exact, or why it cannot be;
    /// `None` when it has none (the engine is its own exact form).
    exact: Option<Result<RustEngine, RustFuzzyError>>,
}

/// The exact counterpart of a sampled defuzzifier (others unchanged).
fn exact_of(d: Defuzzifier) -> Defuzzifier {
    match d {
        Defuzzifier::SampledCentroid { .. } => Defuzzifier::Centroid,
        Defuzzifier::SampledBisector { .. } => Defuzzifier::Bisector,
        Defuzzifier::SampledSmallestOfMaximum { .. } => Defuzzifier::SmallestOfMaximum,
        Defuzzifier::SampledMeanOfMaximum { .. } => Defuzzifier::MeanOfMaximum,
        Defuzzifier::SampledLargestOfMaximum { .. } => Defuzzifier::LargestOfMaximum,
        other => other,
    }
}

impl Engine {
    pub(crate) fn new(engine: RustEngine) -> Self {
        let mut b = engine.to_builder();
        let mut sampled = false;
        for o in &mut b.outputs {
            let exact = exact_of(o.defuzzifier);
            sampled |= exact != o.defuzzifier;
            o.defuzzifier = exact;
        }
        Engine {
            exact: sampled.then(|| b.build()),
            engine,
        }
    }

    fn read(
        py: Python<'_>,
        path: PathBuf,
        parse: fn(&str) -> Result<RustEngine, RustFuzzyError>,
    ) -> PyResult<Self> {
        let len = std::fs::metadata(&path)?.len();
        if len > MAX_FILE_BYTES {
            return Err(refused(
                py,
                format!(
                    "{}: {len} bytes, more than the {MAX_FILE_BYTES} an engine file may have",
                    path.display()
                ),
            ));
        }
        let text = std::fs::read_to_string(&path)?;
        parse(&text)
            .map(Engine::new)
            .map_err(|e| errors::fuzzy(py, &e))
    }
}

/// `numpy.asarray`, looked up once.
fn asarray<'py>(py: Python<'py>) -> PyResult<&'py Bound<'py, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    ASARRAY
        .get_or_try_init(py, || {
            Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// `x` as a float64 array: booleans, integers and floats only (no strings, objects or
/// complex numbers, whose conversion would lose or invent values).
fn as_float64<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let bad = |why: String| refused(py, format!("x must be an array of numbers: {why}"));
    let a = asarray(py)?.call1((x,)).map_err(|e| bad(e.to_string()))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        return Err(bad(format!("got dtype {}", a.getattr("dtype")?)));
    }
    a.call_method1("astype", ("float64",))
}

/// Evaluates rows of `x` (row-major, `ni` values each) into `out` (`no` values each): a row
/// with a NaN input gives NaN outputs, as fuzzylite's.
fn eval_rows(
    e: &RustEngine,
    x: &[f64],
    out: &mut [f64],
    ni: usize,
    no: usize,
) -> Result<(), RustFuzzyError> {
    for (row, (xs, ys)) in x.chunks_exact(ni).zip(out.chunks_exact_mut(no)).enumerate() {
        if xs.iter().any(|v| v.is_nan()) {
            ys.fill(f64::NAN);
            continue;
        }
        e.eval(xs, ys).map_err(|err| RustFuzzyError::AtRow {
            row,
            source: Box::new(err),
        })?;
    }
    Ok(())
}

#[pymethods]
impl Engine {
    /// An engine from fuzzylite's FLL text.
    #[staticmethod]
    fn from_fll(py: Python<'_>, text: &str) -> PyResult<Self> {
        RustEngine::from_fll(text)
            .map(Engine::new)
            .map_err(|e| errors::fuzzy(py, &e))
    }

    /// An engine from MATLAB's FIS text.
    #[staticmethod]
    fn from_fis(py: Python<'_>, text: &str) -> PyResult<Self> {
        RustEngine::from_fis(text)
            .map(Engine::new)
            .map_err(|e| errors::fuzzy(py, &e))
    }

    /// An engine from an FLL file (a `str` or `os.PathLike`).
    #[staticmethod]
    fn from_fll_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Engine::read(py, path, RustEngine::from_fll)
    }

    /// An engine from a FIS file (a `str` or `os.PathLike`).
    #[staticmethod]
    fn from_fis_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Engine::read(py, path, RustEngine::from_fis)
    }

    /// The engine's name.
    #[getter]
    fn name(&self) -> String {
        self.engine.name().to_owned()
    }

    /// The input variables' names, in evaluation order.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.engine
            .definition()
            .inputs
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// The output variables' names, in result order.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.engine
            .definition()
            .outputs
            .iter()
            .map(|v| v.name.clone())
            .collect()
    }

    /// Evaluates `x` (`(n, inputs)` or one point of `inputs` values); see the stub.
    #[pyo3(signature = (x, exact = false))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        exact: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let e = match (&self.exact, exact) {
            (Some(made), true) => made.as_ref().map_err(|err| errors::fuzzy(py, err))?,
            _ => &self.engine,
        };
        let x = if x.cast::<PyArray1<f64>>().is_ok() || x.cast::<PyArray2<f64>>().is_ok() {
            x.clone()
        } else {
            as_float64(py, x)?
        };
        if let Ok(a) = x.cast::<PyArray1<f64>>() {
            return eval_point(py, e, &a.readonly(), &self.input_names());
        }
        let Ok(a) = x.cast::<PyArray2<f64>>() else {
            let ndim: usize = x.getattr("ndim")?.extract()?;
            return Err(refused(
                py,
                format!("x must have 1 or 2 dimensions, got {ndim}"),
            ));
        };
        eval_batch(py, e, &a.readonly())
    }

    /// The engine as fuzzylite's FLL text; `portable`: in the form fuzzylite itself reads
    /// (exact defuzzifiers written as its sampled ones, at 1000 midpoints, and only what it
    /// knows).
    #[pyo3(signature = (portable = false))]
    fn to_fll(&self, py: Python<'_>, portable: bool) -> PyResult<String> {
        if portable {
            self.engine.to_fll_portable()
        } else {
            self.engine.to_fll()
        }
        .map_err(|e| errors::fuzzy(py, &e))
    }

    /// The engine as MATLAB's FIS text.
    fn to_fis(&self, py: Python<'_>) -> PyResult<String> {
        self.engine.to_fis().map_err(|e| errors::fuzzy(py, &e))
    }

    fn __repr__(&self) -> String {
        format!(
            "Engine({:?}, inputs={:?}, outputs={:?})",
            self.engine.name(),
            self.input_names(),
            self.output_names()
        )
    }
}

/// One point: `inputs` values in, `outputs` values out.
fn eval_point<'py>(
    py: Python<'py>,
    e: &RustEngine,
    a: &PyReadonlyArray1<'_, f64>,
    names: &[String],
) -> PyResult<Bound<'py, PyAny>> {
    let xs = a.as_array();
    let ni = e.num_inputs();
    if xs.len() != ni {
        return Err(refused(
            py,
            format!(
                "one point has {ni} values (the inputs {names:?}), got {}",
                xs.len()
            ),
        ));
    }
    let mut out = vec![0.0; e.num_outputs()];
    if xs.iter().any(|v| v.is_nan()) {
        out.fill(f64::NAN);
    } else {
        let strided: Vec<f64>;
        let point = match xs.as_slice() {
            Some(p) => p,
            None => {
                strided = xs.to_vec();
                &strided
            }
        };
        e.eval(point, &mut out)
            .map_err(|err| errors::fuzzy(py, &err))?;
    }
    Ok(PyArray1::from_vec(py, out).into_any())
}

/// A batch: `(n, inputs)` in, `(n, outputs)` out, the GIL released for large ones.
fn eval_batch<'py>(
    py: Python<'py>,
    e: &RustEngine,
    a: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (ni, no) = (e.num_inputs(), e.num_outputs());
    let view = a.as_array();
    let (n, cols) = view.dim();
    if cols != ni {
        return Err(refused(
            py,
            format!("x must have shape (n, {ni}), got ({n}, {cols})"),
        ));
    }
    let strided: Vec<f64>;
    let xs: &[f64] = match view.as_slice() {
        Some(s) => s,
        None => {
            strided = view.iter().copied().collect();
            &strided
        }
    };
    let mut out = vec![0.0; n * no];
    let run = |out: &mut [f64]| eval_rows(e, xs, out, ni, no);
    if n >= DETACH_POINTS {
        py.detach(|| run(&mut out))
    } else {
        run(&mut out)
    }
    .map_err(|err| errors::fuzzy(py, &err))?;
    Ok(PyArray1::from_vec(py, out).reshape([n, no])?.into_any())
}

/// Input refused before the engine sees it (a shape, a dtype, a file too large), as
/// `frta.FuzzyError` with no file line.
fn refused(py: Python<'_>, message: String) -> PyErr {
    errors::with_attr::<errors::FuzzyError>(py, message, "line", None)
}

/// The FRTA system of the paper (Table 2 and its rules; exact centroid).
#[pyfunction]
fn preset_frta() -> Engine {
    Engine::new(presets::frta())
}

/// The FRTA system with Table D's output terms.
#[pyfunction]
fn preset_table_d() -> Engine {
    Engine::new(presets::frta_table_d())
}

/// FIA's priority system.
#[pyfunction]
fn preset_fia() -> Engine {
    Engine::new(presets::fia())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Engine>()?;
    m.add_function(wrap_pyfunction!(preset_frta, m)?)?;
    m.add_function(wrap_pyfunction!(preset_table_d, m)?)?;
    m.add_function(wrap_pyfunction!(preset_fia, m)?)?;
    Ok(())
}
