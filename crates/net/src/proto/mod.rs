//! The protocol's parts without I/O: no zenoh, no clock reads, no threads. The nodes
//! (`base`, `robot`) move bytes and call these; a test can call them with no network at all.
//!
//! So far: the control channel ([`channel`]), sealing every control message a node sends and
//! opening (mission, authenticity, replay) every one it receives, and the reliable sender
//! ([`reliable`]), a token frame resent until its receiver acknowledges it; the same for the
//! base station and the robots.

pub mod channel;
pub mod reliable;

/// How often the base station announces its epoch (its heartbeat), ms; a robot that hears
/// nothing for its lease and two of these fences itself.
pub const EPOCH_EVERY_MS: u64 = 200;
