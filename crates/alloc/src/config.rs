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
    /// last pick's location before each further pick (FRTA's Algorithm 1 loop, IFIS). Each
    /// pick's cost is measured from the previous pick.
    PerPick,
    /// Compute once, from the planned position at the start of the visit, and walk that one
    /// list (SAL, LAL, FCFS, FIA; FRTA's `evaluate_once` option).
    Once {
        /// From where a walked task's cost is measured.
        cost_basis: CostBasis,
    },
}

impl Evaluation {
    /// Once per visit, costs from the moving plan (SAL, FCFS, FIA).
    pub const ONCE: Evaluation = Evaluation::Once {
        cost_basis: CostBasis::CurrentPlan,
    };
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

/// A [`ThresholdMap`] whose parameters have been checked.
#[derive(Debug, Clone, Copy)]
enum Mapping {
    OneMinus,
    Power(PowerMapping),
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
    /// Evaluation mode (and, when once per visit, the cost basis).
    pub evaluation: Evaluation,
    /// Most picks per visit (`None`: unlimited).
    pub max_picks: Option<usize>,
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
    /// Checks every parameter and returns the configuration in a form that cannot be invalid:
    /// the allocators are built from a [`ValidConfig`] only.
    ///
    /// # Errors
    /// [`AllocError::InvalidParameter`] (empty name, zero `max_picks`, a capability model of
    /// the wrong shape) or [`AllocError::Threshold`] (a fixed stimulus that is negative or not
    /// finite, an invalid power mapping or exponent).
    pub fn check(self) -> Result<ValidConfig, AllocError> {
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
        let mapping = match self.threshold {
            ThresholdMap::OneMinus => Mapping::OneMinus,
            ThresholdMap::Power { scale, power } => {
                Mapping::Power(PowerMapping::new(scale, power)?)
            }
        };
        let rt = ResponseThreshold::new(self.exponent)?;
        self.capability.validate()?;
        Ok(ValidConfig {
            cfg: self,
            rt,
            mapping,
        })
    }
}

/// A [`Config`] that [`Config::check`] accepted, with its response-threshold function and
/// threshold mapping ready. The only way to build an allocator from a configuration.
#[derive(Debug, Clone)]
pub struct ValidConfig {
    cfg: Config,
    rt: ResponseThreshold,
    mapping: Mapping,
}

impl ValidConfig {
    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// The configuration, to change and check again.
    #[must_use]
    pub fn into_config(self) -> Config {
        self.cfg
    }

    /// A named allocator's defaults (the specification's values: exponent 2, `θ = 1 - C`),
    /// valid by construction; a test checks each against [`Config::check`].
    pub(crate) fn of_defaults(cfg: Config) -> Self {
        debug_assert!(cfg.clone().check().is_ok(), "{} defaults", cfg.name);
        ValidConfig {
            cfg,
            rt: ResponseThreshold::default(),
            mapping: Mapping::OneMinus,
        }
    }

    /// The response-threshold function (`n` from the configuration).
    #[inline]
    pub(crate) fn response(&self) -> ResponseThreshold {
        self.rt
    }

    /// The threshold for capability `c`.
    #[inline]
    pub(crate) fn threshold(&self, c: f64) -> Threshold {
        match self.mapping {
            Mapping::OneMinus => OneMinusCapability.threshold_for(c),
            Mapping::Power(m) => m.threshold_for(c),
        }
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
    /// The allocator of a checked configuration (see [`Config::check`]).
    fn from_checked(cfg: ValidConfig) -> Self;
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

    /// Shorthand for `evaluation(Evaluation::ONCE)` (costs from the moving plan) /
    /// `evaluation(Evaluation::PerPick)`.
    #[must_use]
    pub fn evaluate_once(self, once: bool) -> Self {
        self.evaluation(if once {
            Evaluation::ONCE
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

    /// Evaluate once per visit, measuring costs from `b`: shorthand for
    /// `evaluation(Evaluation::Once { cost_basis: b })`.
    #[must_use]
    pub fn cost_basis(mut self, b: CostBasis) -> Self {
        self.cfg.evaluation = Evaluation::Once { cost_basis: b };
        self
    }

    /// The resource test (comparison strictness).
    #[must_use]
    pub fn resource_test(mut self, t: ResourceTest) -> Self {
        self.cfg.resource_test = t;
        self
    }

    /// The cost model (turn and busy offsets).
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
        Ok(A::from_checked(self.cfg.check()?))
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
        let with = |threshold| {
            let mut cfg = <crate::Frta as FromConfig>::default_config();
            cfg.threshold = threshold;
            cfg.check()
        };
        let one_minus = with(ThresholdMap::OneMinus).expect("valid");
        assert_eq!(one_minus.threshold(0.25).get(), 0.75);
        let p = with(ThresholdMap::Power {
            scale: 2.0,
            power: 2.0,
        })
        .expect("valid");
        assert!((p.threshold(0.5).get() - 0.5).abs() < 1e-15);
        // No silent fallback: an invalid mapping is an error, not θ = 0.
        assert!(
            with(ThresholdMap::Power {
                scale: -1.0,
                power: 2.0
            })
            .is_err()
        );
    }

    #[test]
    fn every_named_default_checks() {
        for cfg in [
            <crate::Frta as FromConfig>::default_config(),
            <crate::Sal as FromConfig>::default_config(),
            <crate::Lal as FromConfig>::default_config(),
            <crate::Fcfs as FromConfig>::default_config(),
            <crate::Fia as FromConfig>::default_config(),
            <crate::Ifis as FromConfig>::default_config(),
            <crate::Configured as FromConfig>::default_config(),
        ] {
            let name = cfg.name.clone();
            let checked = cfg.clone().check().expect("the defaults are valid");
            let trusted = ValidConfig::of_defaults(cfg);
            assert_eq!(checked.response(), trusted.response(), "{name}");
            assert_eq!(checked.threshold(0.3), trusted.threshold(0.3), "{name}");
        }
    }
}
