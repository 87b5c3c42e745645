#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]

mod error;
mod ids;
mod set;
mod token;
#[cfg(feature = "wire")]
#[cfg_attr(docsrs, doc(cfg(feature = "wire")))]
pub mod wire;

pub use error::TokenError;
pub use ids::{Draws, RobotId, RobotStatus, TaskId};
pub use rand_core;
pub use set::{MAX_TOKENS, TokenSet};
pub use token::{FailureReport, MissionToken, NextHolderPolicy, SmallestId, UniformRandom};
