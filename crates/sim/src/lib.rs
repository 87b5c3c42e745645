#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]

mod arrivals;
mod comm;
mod config;
mod coordination;
mod error;
mod experiment;
mod failure;
mod fields;
pub mod grid;
pub mod ids;
mod instances;
mod ledger;
pub mod market;
mod observer;
mod regions;
pub mod remote;
mod report;
pub mod reward;
pub mod rng;
mod robot;
mod scenario;
mod sim;
mod tick;
pub mod visit;

pub use arrivals::Arrivals;
pub use comm::{Comm, MAX_COMM_TICKS, MAX_HOPS_PER_TICK, MAX_RELAY_HOPS};
pub use config::{
    AUTO_ROBOTS_PER_TOKEN, INDEX_MIN_TASKS, MAX_CLAIMS_PER_TICK, MAX_TOKENS, PartialWork,
    PassTiming, Release, SimConfig, TaskIndexing, Tokens, Utilization,
};
pub use coordination::{Coordination, Valuation};
pub use error::{MAX_QUOTED_CHARS, SimError, short as quoted};
pub use experiment::{
    Accumulator, Aggregates, Cell, CellResult, CellRun, Experiment, ExperimentReport, Fingerprint,
    MAX_RUNS, MAX_SHARDS, MAX_THREADS, Metrics, MetricsAccumulator, Shard, Stat,
};
pub use failure::{DEFAULT_H, FailureModel, FailureScope};
pub use ledger::TaskStatus;
pub use observer::{NoObserver, Observer, PassEvent, WorldView};
pub use regions::{Partition, Region, Regions, region_seed};
pub use report::{RunReport, TypeCompletion};
pub use reward::Reward;
pub use robot::{Arrival, Job, Phase, RobotState, random_heading};
pub use scenario::{BaseStation, MAX_MISSION_TICKS, RobotSpec, Scenario, TaskSpec, WorldSize};
pub use sim::simulate;
pub use tick::{Advance, PendingVisit, StepOutcome, World};
