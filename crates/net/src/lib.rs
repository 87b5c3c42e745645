//! placeholder
pub mod body;
pub mod brain;
mod error;
pub mod keys;
pub mod msg;

pub use error::NetError;
pub use zenoh;
