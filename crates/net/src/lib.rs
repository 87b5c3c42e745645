//! placeholder
pub mod body;
pub mod brain;
mod error;
pub mod transport;
pub mod keys;
pub mod msg;

pub use error::NetError;
pub use zenoh;
pub mod plan;
pub mod robot;
pub mod base;
pub mod report;
pub mod team;
