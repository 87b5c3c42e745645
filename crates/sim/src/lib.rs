#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod error;
mod experiment;
mod failure;
pub mod firebird;
mod observer;
pub mod paper;
mod report;
pub mod rng;
mod scenario;
mod sim;

pub use error::SimError;
pub use experiment::{Cell, CellResult, Experiment, ExperimentReport, Metrics, Stat};
pub use failure::{DEFAULT_H, FailureModel};
pub use observer::{NoObserver, Observer, PassEvent, WorldView};
pub use report::{RunReport, TypeCompletion};
pub use scenario::{RobotSpec, Scenario, TaskSpec, WorldSize};
pub use sim::{Arrival, Job, Phase, RobotState, SimConfig, simulate};
