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
//!
//! A lockstep team with no network at all: every frame handed at once to every machine
//! subscribed to its key, the clock moved to the next deadline when nothing is on the wire.
//! It computes the simulator's run (`compare_sim` checks it tick by tick).
//!
//! ```
//! use std::sync::Arc;
//! use std::time::Duration;
//! use frta_net::plan::Plan;
//! use frta_net::proto::{Transmit, base::BaseMachine, robot::RobotMachine};
//! use frta_sim::{Scenario, SimConfig};
//! use frta_token::RobotId;
//!
//! let mut scenario = Scenario::paper_instance(1)?;
//! scenario.robots.truncate(3);
//! scenario.tasks.truncate(8);
//! let config = SimConfig::static_scenario();
//! let out = std::env::temp_dir();
//! // Its endpoints are never opened.
//! let plan = Plan { compare_sim: true, ..Plan::local(&scenario, config, "FRTA", 7, 0, out)? };
//! let checked = plan.check()?;
//! let (scenario, zero) = (checked.scenario(), Duration::ZERO);
//! let mut base = BaseMachine::new(&plan, scenario, checked.allocator(), None, zero)?;
//! let tasks: Arc<[_]> = scenario.tasks.iter().map(|t| t.view()).collect();
//! let mut robots = Vec::new();
//! for (i, spec) in scenario.robots.iter().enumerate() {
//!     let own = plan.check()?;
//!     let body = frta_net::robot::sim_body(&own, i)?;
//!     let id = RobotId(spec.id);
//!     robots.push(RobotMachine::new(own, id, body, tasks.clone(), zero)?);
//!     base.handle_alive(zero, id, true)?;
//! }
//! let takes = |subs: &[String], key: &str| {
//!     subs.iter().any(|s| s == key || s.strip_suffix('*').is_some_and(|p| key.starts_with(p)))
//! };
//! let mut now = zero;
//! while !base.is_done() {
//!     let mut wire: Vec<Transmit> = std::iter::from_fn(|| base.poll_transmit()).collect();
//!     for r in &mut robots {
//!         wire.extend(std::iter::from_fn(|| r.poll_transmit()));
//!     }
//!     if wire.is_empty() {
//!         let next = robots.iter().filter_map(|r| r.poll_timeout()).chain(base.poll_timeout());
//!         now = now.max(next.min().unwrap_or(now));
//!         base.handle_timeout(now)?;
//!         for r in &mut robots {
//!             r.handle_timeout(now)?;
//!         }
//!     }
//!     for t in wire {
//!         if takes(&base.subscriptions(), &t.key) {
//!             base.handle_frame(now, &t.key, &t.frame)?;
//!         }
//!         for r in robots.iter_mut().filter(|r| takes(&r.subscriptions(), &t.key)) {
//!             r.handle_frame(now, &t.key, &t.frame)?;
//!         }
//!     }
//! }
//! base.take_result().expect("the mission is over")?; // the simulator alongside agreed
//! assert_eq!(base.report().run.tasks, 8);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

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
    /// A station that takes the lead does not reconcile its view of who is there
    /// ([`base::BaseMachine::reconcile`]).
    pub skip_reconcile: bool,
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
            ("base/free_running.rs", include_str!("base/free_running.rs")),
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
