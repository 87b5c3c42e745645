#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]

mod adaptive;
mod draw;
mod error;
mod mapping;
mod model;

pub use adaptive::{Adaptive, Fixed, ThresholdDynamics};
pub use draw::{accept, uniform01};
pub use error::ThresholdError;
pub use mapping::{FnMapping, OneMinusCapability, PowerMapping, ThresholdMapping};
pub use model::{DEFAULT_EXPONENT, PAPER_STIMULUS, ResponseThreshold, Stimulus, Threshold};
pub use rand_core;
