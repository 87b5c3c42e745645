//! The protocol without I/O: the base station's and the robot's state machines, and the
//! parts they share. Nothing here opens a socket, reads a clock, starts a thread or a
//! process: the protocol is fully deterministic, a function of the frames it is given and
//! the times it is told.
//!
//! - [`robot::RobotMachine`] and [`base::BaseMachine`]: input through `handle_*` (a frame on
//!   a key, a liveliness change, the time now), output through `poll_*` (frames to publish
//!   on keys, a request to signal a process, the next deadline) and, at the end, the
//!   mission's report;
//! - [`channel`]: every control message sealed and opened (mission, authenticity, replay);
//! - [`reliable`]: a token frame resent until its receiver acknowledges it or holds
//!   something newer;
//! - [`timers`]: each machine's timer table.
//!
//! The process drivers ([`crate::base`], [`crate::robot`]) move bytes between these machines
//! and a zenoh link; the crate's `dst` test moves them through a simulated network and clock
//! instead, under seeded fault schedules.
//!
//! Time is a [`std::time::Duration`] since an origin of the caller's choosing (the driver's
//! start; the simulation's clock).

pub mod base;
pub mod channel;
pub mod reliable;
pub mod robot;
pub mod timers;

/// How often the base station announces its epoch (its heartbeat), ms; a robot that hears
/// nothing for its lease and two of these fences itself.
pub const EPOCH_EVERY_MS: u64 = 200;

/// A frame to publish on a key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Transmit {
    /// The key expression.
    pub key: String,
    /// The frame.
    pub frame: Vec<u8>,
}

/// Deliberately broken behaviour, switched on at run time by the simulation test to show
/// that it catches real bugs. Every flag off (the default) is the protocol.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Broken {
    /// A robot accepts a token of an epoch older than its own.
    pub accept_older_epoch: bool,
    /// A robot applies a duplicated hand-over (visits the same envelope again).
    pub apply_duplicate_hand_over: bool,
    /// The base station counts a completion reported by a robot it declared failed.
    pub count_failed_completion: bool,
}

/// A digest of `value` (SipHash with fixed keys: the same on every run and machine).
fn digest(value: &impl std::hash::Hash) -> u64 {
    use std::hash::{DefaultHasher, Hasher};
    let mut h = DefaultHasher::new();
    value.hash(&mut h);
    h.finish()
}

#[cfg(test)]
mod tests {
    /// This module's promise, checked on its sources: no networking, no clock, no threads,
    /// no processes, no files.
    #[test]
    fn the_protocol_does_no_io() {
        let sources = [
            ("mod.rs", include_str!("mod.rs")),
            ("channel.rs", include_str!("channel.rs")),
            ("reliable.rs", include_str!("reliable.rs")),
            ("robot.rs", include_str!("robot.rs")),
            ("timers.rs", include_str!("timers.rs")),
            ("base/mod.rs", include_str!("base/mod.rs")),
            ("base/free.rs", include_str!("base/free.rs")),
            ("base/lockstep.rs", include_str!("base/lockstep.rs")),
            ("base/members.rs", include_str!("base/members.rs")),
            ("base/report.rs", include_str!("base/report.rs")),
        ];
        // Spelled in halves, so that this test does not find itself.
        let banned = [
            ("Inst", "ant"),
            ("System", "Time"),
            ("std::", "thread"),
            ("std::", "process"),
            ("std::", "net"),
            ("std::", "fs"),
            ("zenoh", "::"),
        ]
        .map(|(a, b)| format!("{a}{b}"));
        for (file, text) in sources {
            for b in &banned {
                assert!(!text.contains(b.as_str()), "proto/{file} names {b}");
            }
        }
    }
}
