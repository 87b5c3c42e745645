#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod algorithms;
mod allocator;
mod capability;
mod config;
mod error;
mod model;
mod procedure;
mod selection;
#[cfg(feature = "testing")]
pub mod testing;

pub use algorithms::{Configured, Fcfs, Fia, Frta, Ifis, Lal, Sal, by_name, paper_algorithms};
pub use allocator::{Allocator, Workspace};
pub use capability::{Capability, LINEAR_ALPHA};
pub use config::{
    Acceptance, Builder, Config, CostBasis, Evaluation, FromConfig, Order, ResourceTest,
    StimulusSource, ThresholdMap,
};
pub use error::AllocError;
pub use model::{AffinityTable, CostModel, Point, RobotView, TaskView, validate_views};
pub use rand_core;
pub use selection::{Pick, Selection};
