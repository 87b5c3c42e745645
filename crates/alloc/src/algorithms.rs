//! FRTA and the five baselines of the paper, as named allocators.

use frta_fuzzy::presets;
use rand_core::Rng;

use crate::config::{
    Acceptance, Builder, CostBasis, Evaluation, FromConfig, Order, ResourceTest, StimulusSource,
    ThresholdMap, ValidConfig,
};
use crate::procedure::Procedure;
use crate::{
    AllocError, Allocator, Capability, Config, CostModel, RobotView, Selection, TaskView, Workspace,
};

fn base(name: &str, capability: Capability) -> Config {
    Config {
        name: name.to_owned(),
        capability,
        order: Order::Tendency,
        acceptance: Acceptance::Threshold,
        evaluation: Evaluation::ONCE,
        max_picks: None,
        resource_test: ResourceTest::AtMost,
        cost: CostModel::default(),
        stimulus: StimulusSource::PerTask,
        exponent: frta_threshold::DEFAULT_EXPONENT,
        threshold: ThresholdMap::OneMinus,
        prune: true,
    }
}

macro_rules! allocator {
    ($(#[$doc:meta])* $ty:ident, $default:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone)]
        pub struct $ty {
            p: Procedure,
        }

        impl $ty {
            /// The allocator with the specification's defaults.
            #[must_use]
            pub fn new() -> Self {
                Self::from_checked(ValidConfig::of_defaults(Self::default_config()))
            }

            /// A builder starting from the defaults; every parameter can be changed.
            #[must_use]
            pub fn builder() -> Builder<Self> {
                Builder::new()
            }

            /// The configuration in use.
            #[must_use]
            pub fn config(&self) -> &Config {
                self.p.cfg.config()
            }
        }

        impl Default for $ty {
            fn default() -> Self {
                Self::new()
            }
        }

        impl FromConfig for $ty {
            fn default_config() -> Config {
                $default
            }
            fn from_checked(cfg: ValidConfig) -> Self {
                Self { p: Procedure::new(cfg) }
            }
        }

        impl Allocator for $ty {
            fn name(&self) -> &str {
                &self.p.cfg.config().name
            }
            fn max_picks(&self) -> Option<usize> {
                self.p.cfg.config().max_picks
            }
            fn select_into(
                &self,
                robot: &RobotView<'_>,
                candidates: &[TaskView],
                rng: &mut dyn Rng,
                ws: &mut Workspace,
                out: &mut Selection,
            ) -> Result<(), AllocError> {
                self.p.visit(robot, candidates, rng, ws, out)
            }
            fn select_with_index(
                &self,
                robot: &RobotView<'_>,
                candidates: &[TaskView],
                index: &crate::TaskIndex,
                rng: &mut dyn Rng,
                ws: &mut Workspace,
                out: &mut Selection,
            ) -> Result<(), AllocError> {
                self.p.visit_indexed(robot, candidates, index, rng, ws, out)
            }
        }
    };
}

allocator! {
    /// **FRTA**, the hybrid Fuzzy Response Threshold Allocation of the paper: Algorithm 1
    /// (spec §4).
    ///
    /// On each visit, up to two times: take `J_i` (unallocated tasks with non-zero affinity),
    /// compute `D` from the planned position (with the \[48\] offsets), normalise (Eq. 9),
    /// capability `C = FIS(d̂, q̂)` from [`frta_fuzzy::presets::frta`], threshold `θ = 1 - C`,
    /// tendency `T = s^n / (s^n + θ^n)`; shuffle `J_i` and sort it by `T`, highest first; walk
    /// it drawing one `u` per task and take the first with `u < T` and `r = D + E <= R_avail`;
    /// then re-evaluate from that task's location. Reward: `C`.
    ///
    /// Origin and reconstruction: the paper gives the structure (FIS, threshold, token, two
    /// picks); its equations, Table 1, Fig. 2 and Algorithm 1 are lost and are RECONSTRUCTED
    /// in the spec. Defaults, each a builder parameter: the calibrated 7-term fuzzy system
    /// (`capability`), the task's stimulus (0.6 in the paper's data; `fixed_stimulus`),
    /// `n = 2` (`exponent`), `θ = 1 - C` (`threshold_map`), two picks (`max_picks`),
    /// re-evaluation after the first pick (`evaluate_once(true)` evaluates once and walks one
    /// list), `r <= R_avail` (`resource_test`), offsets on (`cost_model`).
    Frta,
    Config {
        evaluation: Evaluation::PerPick,
        max_picks: Some(2),
        ..base("FRTA", Capability::Fuzzy(presets::frta()))
    }
}

allocator! {
    /// **SAL** (Sorting and Allocation Loop) of Schwarzrock et al. 2018 (spec §6.1, FOUND in
    /// their NetLogo model).
    ///
    /// Linear capability `k = 0.6 (1 - d̂) + 0.4 q̂` and tendency computed once per visit from the
    /// planned position, list shuffled and sorted by tendency, the *whole* list walked with one
    /// draw per task; a task is taken if `u < T` and `R_avail > r` (strict), its cost measured
    /// from the planned position as it moves. No limit per visit, so a robot usually fills its
    /// resource on its first visit. Reward: `k`.
    ///
    /// Defaults (builder parameters): `alpha = 0.6`, `n = 2`, task stimulus, strict test
    /// (`resource_test(ResourceTest::Below)`), no limit, offsets on.
    Sal,
    Config {
        resource_test: ResourceTest::Below,
        ..base("SAL", Capability::linear())
    }
}

allocator! {
    /// **LAL** (Limit and Allocation Loop) of Schwarzrock et al. 2018 (spec §6.2, FOUND).
    ///
    /// As SAL, but it stops after one allocation, the cost uses the distance computed at
    /// tendency time, and the test is `R_avail >= r`. Messages therefore grow with completed
    /// tasks. Reward: `k`.
    ///
    /// Defaults (builder parameters): `alpha = 0.6`, `n = 2`, one pick, `r <= R_avail`,
    /// `cost_basis(CostBasis::VisitStart)`, offsets on.
    Lal,
    Config {
        max_picks: Some(1),
        evaluation: Evaluation::Once { cost_basis: CostBasis::VisitStart },
        ..base("LAL", Capability::linear())
    }
}

allocator! {
    /// **FCFS** with the response threshold (spec §6.4, RECONSTRUCTED): \[48\]'s AL walking the
    /// candidates in the token's order (pass them in token order) instead of a random one.
    ///
    /// Each task in turn gets the tendency roulette with the linear `k` (`alpha = 0.6`) and the
    /// test `R_avail >= r` with the distance recomputed from the moving planned position; no
    /// limit per visit. Reward: `k`. The paper says both that FCFS uses the response threshold
    /// and that it "does not factor in capability"; this reading keeps the threshold (spec
    /// Q8). `acceptance(Acceptance::Greedy)` gives the resource-only reading.
    Fcfs,
    Config {
        order: Order::Token,
        ..base("FCFS", Capability::linear())
    }
}

allocator! {
    /// **FIA**, fuzzy inference allocation after Butt and Akram's fuzzy CPU scheduler (spec
    /// §6.5, RECONSTRUCTED, revised 2026-12-14).
    ///
    /// Capability from [`frta_fuzzy::presets::fia`] (3 triangles per input, 9 rules), computed
    /// once per visit from the planned position; then the response threshold as every other
    /// algorithm of the paper uses it: `θ = 1 - C`, tendency `T = s^n / (s^n + θ^n)` with the
    /// task's stimulus and `n = 2`, the list shuffled and sorted by `T`, one draw `u` per task
    /// walked, a task taken when `u < T` and `r <= R_avail`, at most two, costs from the
    /// moving planned position. Reward: `C`.
    ///
    /// Why the threshold is the default: the paper names the membership functions as what
    /// sets FIA apart, applies the response threshold even to FCFS, and gives FRTA, FIA and
    /// IFIS the same limit of two tasks per visit: one framework (capability, then threshold)
    /// with different capability systems (spec §6.5 and §10 Q10).
    ///
    /// The earlier, greedy reading (Butt and Akram's run queue sorted by priority: sort by
    /// `C`, take the first tasks that fit, no draws) is [`Fia::greedy`], or the builder's
    /// `order(Order::Capability)` and `acceptance(Acceptance::Greedy)`.
    ///
    /// ```
    /// use frta_alloc::{Acceptance, Allocator, Fia, Order};
    /// let fia = Fia::new();
    /// assert_eq!(fia.config().acceptance, Acceptance::Threshold);
    /// let greedy = Fia::greedy();
    /// assert_eq!(greedy.config().order, Order::Capability);
    /// assert_eq!(greedy.name(), "FIA-greedy");
    /// ```
    Fia,
    Config {
        max_picks: Some(2),
        ..base("FIA", Capability::Fuzzy(presets::fia()))
    }
}

allocator! {
    /// **IFIS**, intuitionistic fuzzy inference allocation after Raheja et al. (spec §6.6,
    /// RECONSTRUCTED, revised 2026-12-14).
    ///
    /// Capability from [`frta_fuzzy::presets::ifis`] (Sugeno non-membership with λ = 1,
    /// vague-interval midpoint firing, balanced 3 x 3 rules); the response threshold as for
    /// [`Fia`] (`θ = 1 - C`, tendency-sorted walk, one draw per task), at most two tasks, with
    /// re-evaluation from the first pick's location. Reward: `C`. The reason for the
    /// threshold default is FIA's (spec §6.5, §6.6 and §10 Q10).
    ///
    /// The greedy reading (sort by `C`, take the first that fits, re-evaluated after the
    /// first pick) is [`Ifis::greedy`], or the builder's `order(Order::Capability)` and
    /// `acceptance(Acceptance::Greedy)`.
    ///
    /// ```
    /// use frta_alloc::{Acceptance, Allocator, Evaluation, Ifis, Order};
    /// let ifis = Ifis::new();
    /// assert_eq!(ifis.config().order, Order::Tendency);
    /// assert_eq!(ifis.config().evaluation, Evaluation::PerPick);
    /// assert_eq!(Ifis::greedy().config().acceptance, Acceptance::Greedy);
    /// ```
    Ifis,
    Config {
        evaluation: Evaluation::PerPick,
        max_picks: Some(2),
        ..base("IFIS", Capability::Intuitionistic(presets::ifis()))
    }
}

/// The greedy reading of a fuzzy-priority allocator: walk the candidates sorted by capability
/// and take the first that fit, with no threshold draw (spec §6.5 and §6.6, the alternative).
fn greedy(mut cfg: Config) -> Config {
    cfg.name.push_str("-greedy");
    cfg.order = Order::Capability;
    cfg.acceptance = Acceptance::Greedy;
    cfg
}

impl Fia {
    /// FIA in its greedy reading, named "FIA-greedy": the candidates sorted by capability
    /// (shuffled first, for ties), the first tasks that fit taken, at most two, no draws
    /// (spec §6.5, the alternative to the threshold default).
    #[must_use]
    pub fn greedy() -> Self {
        Self::from_checked(ValidConfig::of_defaults(greedy(Self::default_config())))
    }
}

impl Ifis {
    /// IFIS in its greedy reading, named "IFIS-greedy": as [`Fia::greedy`], re-evaluated
    /// after the first pick (spec §6.6, the alternative to the threshold default).
    #[must_use]
    pub fn greedy() -> Self {
        Self::from_checked(ValidConfig::of_defaults(greedy(Self::default_config())))
    }
}

/// The linear surrogate's weight on distance in "FRTA-lin" ([`Frta::linear`]): spec §3 and
/// §10 Q1, `C = 0.8 (1 - d̂) + 0.2 q̂`.
pub const FRTA_LIN_ALPHA: f64 = 0.8;

impl Frta {
    /// FRTA with the linear surrogate capability `C = 0.8 (1 - d̂) + 0.2 q̂` in place of its
    /// fuzzy system, named "FRTA-lin" (spec §10 Q1): everything else as [`Frta::new`].
    ///
    /// ```
    /// use frta_alloc::{Allocator, Capability, Frta};
    /// let lin = Frta::linear();
    /// assert_eq!(lin.name(), "FRTA-lin");
    /// assert!(matches!(lin.config().capability, Capability::Linear { alpha } if alpha == 0.8));
    /// ```
    #[must_use]
    pub fn linear() -> Self {
        let mut cfg = Self::default_config();
        cfg.name = "FRTA-lin".into();
        cfg.capability = Capability::Linear {
            alpha: FRTA_LIN_ALPHA,
        };
        Self::from_checked(ValidConfig::of_defaults(cfg))
    }
}

allocator! {
    /// An allocator made entirely from a [`Config`]: a seventh algorithm without writing code
    /// (for example FRTA with the linear surrogate "FRTA-lin", or a three-pick LAL). Its
    /// defaults are FRTA's, named "custom"; build it with
    /// `Configured::builder()` or `Builder::<Configured>::from_config(cfg)`.
    Configured,
    Config {
        evaluation: Evaluation::PerPick,
        max_picks: Some(2),
        ..base("custom", Capability::Fuzzy(presets::frta()))
    }
}

/// The six algorithms of the paper with their default configurations, in the paper's order:
/// FCFS, SAL, LAL, FIA, IFIS, FRTA.
#[must_use]
pub fn paper_algorithms() -> Vec<Box<dyn Allocator>> {
    vec![
        Box::new(Fcfs::new()),
        Box::new(Sal::new()),
        Box::new(Lal::new()),
        Box::new(Fia::new()),
        Box::new(Ifis::new()),
        Box::new(Frta::new()),
    ]
}

/// Every name [`by_name`] knows: the paper's six algorithms in its order, then the named
/// variants ([`Fia::greedy`], [`Ifis::greedy`], [`Frta::linear`]).
pub const ALGORITHM_NAMES: [&str; 9] = [
    "FCFS",
    "SAL",
    "LAL",
    "FIA",
    "IFIS",
    "FRTA",
    "FIA-greedy",
    "IFIS-greedy",
    "FRTA-lin",
];

/// The algorithm with this name, with its defaults: the paper's (`"FCFS"`, `"SAL"`, `"LAL"`,
/// `"FIA"`, `"IFIS"`, `"FRTA"`) and the named variants (`"FIA-greedy"`, `"IFIS-greedy"`,
/// `"FRTA-lin"`), case-insensitive ([`ALGORITHM_NAMES`]).
///
/// ```
/// use frta_alloc::{Allocator, by_name};
/// assert_eq!(by_name("frta-LIN").map(|a| a.name().to_owned()).as_deref(), Some("FRTA-lin"));
/// assert!(by_name("CBBA").is_none());
/// ```
#[must_use]
pub fn by_name(name: &str) -> Option<Box<dyn Allocator>> {
    Some(match name.to_ascii_uppercase().as_str() {
        "FCFS" => Box::new(Fcfs::new()),
        "SAL" => Box::new(Sal::new()),
        "LAL" => Box::new(Lal::new()),
        "FIA" => Box::new(Fia::new()),
        "IFIS" => Box::new(Ifis::new()),
        "FRTA" => Box::new(Frta::new()),
        "FIA-GREEDY" => Box::new(Fia::greedy()),
        "IFIS-GREEDY" => Box::new(Ifis::greedy()),
        "FRTA-LIN" => Box::new(Frta::linear()),
        _ => return None,
    })
}
