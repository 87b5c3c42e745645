#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]

mod coverage;
mod defuzz;
mod engine;
mod error;
pub mod fis;
pub mod fll;
mod function;
pub mod intuitionistic;
pub mod limits;
mod membership;
mod ops;
pub mod presets;
mod rule;
#[cfg(feature = "serde")]
mod serde_f64;
mod shapes;
mod variable;

pub use coverage::{MAX_COVERAGE_POINTS, NoFireRegion};
pub use defuzz::{Defuzzifier, SampleGrid, Weighted};
pub use engine::{DEFAULT_SMOOTH_KNOTS, Engine, EngineBuilder, Explanation, Scratch, Session};
pub use error::FuzzyError;
pub use function::Function;
pub use membership::Membership;
pub use ops::{Aggregation, Implication, SNorm, TNorm};
pub use rule::{Activation, Comparator, Consequent, Expr, Hedge, RESERVED_WORDS, Rule, RuleBlock};
pub use variable::{InputVariable, NoFirePolicy, OutputVariable, RangePolicy, Term};
