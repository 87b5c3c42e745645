//! The knobs of the token-visit procedure shared by FRTA and its baselines.

use std::marker::PhantomData;

use frta_threshold::{
    OneMinusCapability, PowerMapping, ResponseThreshold, Stimulus, Threshold, ThresholdMapping,
};

use crate::{AllocError, Capability, CostModel};

/// In which order the candidate list is walked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Order {
    /// Shuffled, then stably sorted by tendency, highest first (FRTA, SAL, LAL, FIA, IFIS).
    Tendency,
    /// Shuffled, then stably sorted by capability, highest first (`Fia::greedy`,
    /// `Ifis::greedy`).
    Capability,
    /// The token's order, i.e. the candidates as given (FCFS).
    Token,
}

/// How a walked task is accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Acceptance {
    /// The response-threshold draw: one `u ∈ [0, 1)` per task walked, accept if `u < T`
    /// (drawn before the resource check).
    Threshold,
    /// Always (greedy): the first task that fits is taken. No draws.
    Greedy,
}

/// When capabilities are computed during a visit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Evaluation {
    /// Recompute `J_i`, distances, normalisation, capabilities and the walking order from the
    /// last pick's location before each further pick (FRTA's Algorithm 1 loop, IFIS).
    PerPick,
    /// Compute once, from the planned position at the start of the visit, and walk that one
    /// list (SAL, LAL, FCFS, FIA; FRTA's `evaluate_once` option).
    Once,
}

/// With [`Evaluation::Once`], from where a walked task's cost is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum CostBasis {
    /// From the planned position as it moves with each pick (SAL, FCFS, FIA).
    CurrentPlan,
    /// From the planned position at the start of the visit, the distance used for the
    /// tendency (LAL).
    VisitStart,
}

/// The resource test of a pick with cost `r` and available resource `R`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ResourceTest {
    /// `r <= R` (FRTA's line 13, \[48\]'s LAL and AL).
    AtMost,
    /// `r < R` (\[48\]'s SAL: `Ravail > r`).
    Below,
}

impl ResourceTest {
    /// Whether cost `r` passes against available `avail`.
    #[inline]
    #[must_use]
    pub fn fits(self, r: u32, avail: u32) -> bool {
        match self {
            ResourceTest::AtMost => r <= avail,
            ResourceTest::Below => r < avail,
        }
    }
}

/// Where a task's stimulus comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum StimulusSource {
    /// The task's own `stimulus` field (0.6 for every task of the paper's instances).
    PerTask,
    /// The same value for every task.
    Fixed(f64),
}

/// The capability-to-threshold mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ThresholdMap {
    /// `θ = 1 - C` (the paper, Swarm-GAP).
    OneMinus,
    /// `θ = scale (1 - C)^power`.
    Power {
        /// Scale, > 0.
        scale: f64,
        /// Power, > 0.
        power: f64,
    },
}

impl ThresholdMap {
    #[inline]
    pub(crate) fn threshold(&self, c: f64) -> Threshold {
        match *self {
            ThresholdMap::OneMinus => OneMinusCapability.threshold_for(c),
            ThresholdMap::Power { scale, power } => {
                PowerMapping::new(scale, power).map_or(Threshold::ZERO, |m| m.threshold_for(c))
            }
        }
    }
}

/// Every parameter of a visit. The named allocators are this procedure with the spec's
/// defaults; each default is documented on the allocator's builder.
#[derive(Debug, Clone)]
pub struct Config {
    /// The allocator's name in reports.
    pub name: String,
    /// The capability model.
    pub capability: Capability,
    /// Walking order.
    pub order: Order,
    /// Acceptance rule.
    pub acceptance: Acceptance,
    /// Evaluation mode.
    pub evaluation: Evaluation,
    /// Most picks per visit (`None`: unlimited).
    pub max_picks: Option<usize>,
    /// Cost basis with [`Evaluation::Once`].
    pub cost_basis: CostBasis,
    /// Resource test.
    pub resource_test: ResourceTest,
    /// Cost model (Eq. 4, with the \[48\] offsets by default).
    pub cost: CostModel,
    /// Stimulus source.
    pub stimulus: StimulusSource,
    /// Response-threshold exponent `n` (2 by default).
    pub exponent: f64,
    /// Capability-to-threshold mapping.
    pub threshold: ThresholdMap,
    /// Skip the evaluation of tasks the robot cannot afford. Never changes a selection (see
    /// the crate docs, Randomness); off only to measure what it saves.
    pub prune: bool,
}

impl Config {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] (empty name, zero `max_picks`, a fixed stimulus that is
    /// negative or not finite, an invalid power mapping, an invalid speed, a capability model
    /// of the wrong shape).
    pub fn validate(&self) -> Result<(), AllocError> {
        if self.name.trim().is_empty() {
            return Err(AllocError::InvalidParameter {
                name: "name",
                reason: "must not be empty".into(),
            });
        }
        if self.max_picks == Some(0) {
            return Err(AllocError::InvalidParameter {
                name: "max_picks",
                reason: "must be at least 1 (use None for no limit)".into(),
            });
        }
        if let StimulusSource::Fixed(s) = self.stimulus {
            Stimulus::new(s)?;
        }
        if let ThresholdMap::Power { scale, power } = self.threshold {
            PowerMapping::new(scale, power)?;
        }
        ResponseThreshold::new(self.exponent)?;
        self.cost.validate()?;
        self.capability.validate()
    }
}

/// A builder for allocator `A`, starting from `A`'s defaults (the spec's values).
#[derive(Debug, Clone)]
pub struct Builder<A> {
    cfg: Config,
    _kind: PhantomData<fn() -> A>,
}

/// The allocators built from a [`Config`].
pub trait FromConfig: Sized {
    /// The configuration with this allocator's defaults.
    fn default_config() -> Config;
    /// Wraps a validated configuration.
    fn from_validated(cfg: Config) -> Self;
}

impl<A: FromConfig> Builder<A> {
    pub(crate) fn new() -> Self {
        Self {
            cfg: A::default_config(),
            _kind: PhantomData,
        }
    }

    /// Starts from an arbitrary configuration.
    #[must_use]
    pub fn from_config(cfg: Config) -> Self {
        Self {
            cfg,
            _kind: PhantomData,
        }
    }

    /// The name in reports.
    #[must_use]
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.cfg.name = name.into();
        self
    }

    /// The capability model (e.g. another fuzzy system, or `Capability::Linear`).
    #[must_use]
    pub fn capability(mut self, c: Capability) -> Self {
        self.cfg.capability = c;
        self
    }

    /// The most tasks per visit (`None`: no limit).
    #[must_use]
    pub fn max_picks(mut self, n: Option<usize>) -> Self {
        self.cfg.max_picks = n;
        self
    }

    /// The evaluation mode (re-evaluate after each pick, or once per visit).
    #[must_use]
    pub fn evaluation(mut self, e: Evaluation) -> Self {
        self.cfg.evaluation = e;
        self
    }

    /// Shorthand for `evaluation(Evaluation::Once)` / `evaluation(Evaluation::PerPick)`.
    #[must_use]
    pub fn evaluate_once(self, once: bool) -> Self {
        self.evaluation(if once {
            Evaluation::Once
        } else {
            Evaluation::PerPick
        })
    }

    /// The walking order.
    #[must_use]
    pub fn order(mut self, o: Order) -> Self {
        self.cfg.order = o;
        self
    }

    /// The acceptance rule.
    #[must_use]
    pub fn acceptance(mut self, a: Acceptance) -> Self {
        self.cfg.acceptance = a;
        self
    }

    /// Where costs are measured from with [`Evaluation::Once`].
    #[must_use]
    pub fn cost_basis(mut self, b: CostBasis) -> Self {
        self.cfg.cost_basis = b;
        self
    }

    /// The resource test (comparison strictness).
    #[must_use]
    pub fn resource_test(mut self, t: ResourceTest) -> Self {
        self.cfg.resource_test = t;
        self
    }

    /// The cost model (speed, turn and busy offsets).
    #[must_use]
    pub fn cost_model(mut self, c: CostModel) -> Self {
        self.cfg.cost = c;
        self
    }

    /// Use `s` as every task's stimulus instead of the task's own.
    #[must_use]
    pub fn fixed_stimulus(mut self, s: f64) -> Self {
        self.cfg.stimulus = StimulusSource::Fixed(s);
        self
    }

    /// The response-threshold exponent `n` (validated by `build`).
    #[must_use]
    pub fn exponent(mut self, n: f64) -> Self {
        self.cfg.exponent = n;
        self
    }

    /// Whether to skip the evaluation of unaffordable tasks (on by default; never changes a
    /// selection).
    #[must_use]
    pub fn prune(mut self, on: bool) -> Self {
        self.cfg.prune = on;
        self
    }

    /// The capability-to-threshold mapping.
    #[must_use]
    pub fn threshold_map(mut self, m: ThresholdMap) -> Self {
        self.cfg.threshold = m;
        self
    }

    /// The linear capability's weight on distance (baselines; sets `Capability::Linear`).
    #[must_use]
    pub fn alpha(mut self, alpha: f64) -> Self {
        self.cfg.capability = Capability::Linear { alpha };
        self
    }

    /// The configuration so far.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Validates and builds.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] or [`AllocError::Threshold`] for an invalid parameter.
    pub fn build(self) -> Result<A, AllocError> {
        self.cfg.validate()?;
        Ok(A::from_validated(self.cfg))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_tests_differ_only_at_equality() {
        assert!(ResourceTest::AtMost.fits(10, 10));
        assert!(!ResourceTest::Below.fits(10, 10));
        assert!(ResourceTest::Below.fits(9, 10));
        assert!(!ResourceTest::AtMost.fits(11, 10));
    }

    #[test]
    fn threshold_maps() {
        assert_eq!(ThresholdMap::OneMinus.threshold(0.25).get(), 0.75);
        let p = ThresholdMap::Power {
            scale: 2.0,
            power: 2.0,
        };
        assert!((p.threshold(0.5).get() - 0.5).abs() < 1e-15);
    }
}
