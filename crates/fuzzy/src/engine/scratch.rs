//! Evaluation buffers, per thread or owned by the caller.

use std::cell::RefCell;

use crate::defuzz::{Contribution, SweepBuf};
use crate::{Engine, FuzzyError};

/// Reusable evaluation buffers for [`Engine::eval_with`].
///
/// A `Scratch` can serve any number of engines; it grows to the largest it has seen and then
/// never allocates again.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    pub(super) mu: Vec<f64>,
    pub(super) nu: Vec<f64>,
    pub(super) stack: Vec<f64>,
    pub(super) stack_nu: Vec<f64>,
    pub(super) strengths: Vec<f64>,
    pub(super) slots: Vec<f64>,
    pub(super) contribs: Vec<Contribution>,
    pub(super) sweep: SweepBuf,
    /// The inputs as given (Takagi-Sugeno `Linear` terms read them).
    pub(super) inputs: Vec<f64>,
    /// The outputs computed so far in this evaluation (a weighted output's Function reads
    /// them).
    pub(super) outputs: Vec<f64>,
    /// Per rule: whether its activation method triggers it.
    pub(super) triggered: Vec<bool>,
    /// Strengths and rule indices, sorted by the Highest and Lowest activations.
    pub(super) ranked: Vec<(f64, u32)>,
}

impl Scratch {
    /// Empty buffers; they grow on first use.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    pub(super) fn ensure(&mut self, e: &Engine) {
        fn grow<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
            if v.len() < n {
                v.resize(n, fill);
            }
        }
        fn reserve<T>(v: &mut Vec<T>, n: usize) {
            if v.capacity() < n {
                v.reserve(n - v.len());
            }
        }
        grow(&mut self.mu, 2 * e.n_mu + e.extras.len(), 0.0);
        grow(&mut self.nu, 2 * e.n_mu + e.extras.len(), 0.0);
        grow(&mut self.strengths, e.rules.len(), 0.0);
        grow(&mut self.slots, 2 * e.max_terms, 0.0);
        grow(&mut self.inputs, e.inputs.len(), 0.0);
        grow(&mut self.outputs, e.outputs.len(), 0.0);
        grow(&mut self.triggered, e.rules.len(), true);
        reserve(&mut self.ranked, e.rules.len());
        reserve(&mut self.stack, e.max_stack);
        reserve(&mut self.stack_nu, e.max_stack);
        reserve(&mut self.contribs, e.max_contribs);
        reserve(&mut self.sweep.xs, e.max_xs);
        reserve(&mut self.sweep.polys, e.max_contribs);
        reserve(&mut self.sweep.lines, e.max_contribs);
    }
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::new());
}

/// Runs `f` with this thread's scratch buffers (fresh ones if they are already in use).
pub(crate) fn with_thread_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut s) => f(&mut s),
        Err(_) => f(&mut Scratch::new()),
    })
}

/// Evaluates through `eval` and returns the first of `n` outputs, allocating only when the
/// engine has several outputs.
pub(crate) fn first_output(
    n: usize,
    eval: impl FnOnce(&mut [f64]) -> Result<(), FuzzyError>,
) -> Result<f64, FuzzyError> {
    if n == 1 {
        let mut one = [0.0];
        eval(&mut one)?;
        return Ok(one[0]);
    }
    let mut out = vec![0.0; n];
    eval(&mut out)?;
    Ok(out[0])
}
