//! placeholder
pub mod body;
pub mod brain;
mod error;
pub mod keys;
pub mod msg;
pub mod transport;

pub use error::NetError;
pub use zenoh;
pub mod base;
pub mod intruder;
pub mod plan;
pub mod report;
pub mod robot;
pub mod team;
