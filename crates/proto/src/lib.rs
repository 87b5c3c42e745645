//! # frta-proto: the FRTA team's protocol, without I/O
//!
//! The state machines of a team that passes the FRTA mission token: the base station's
//! ([`base::BaseMachine`]) and the robot's ([`robot::RobotMachine`]), with what they share:
//! the mission ([`mission::Mission`]), the messages ([`msg`]), the key expressions
//! ([`keys`]), the robot's allocator on its own view ([`brain`]) and body ([`body`]), the
//! sealed control channel ([`channel`]), the resent hand-over ([`reliable`]), the timers
//! ([`timers`]) and the report ([`report`]); a station of a replicated base station's rules of
//! who acts, proposes and sends ([`replica::StationMachine`], no consensus engine in it).
//!
//! This crate contains no networking code, and takes no timestamps from the operating
//! system: input by `handle_*` (a frame on a key, a liveliness change, the time now), output
//! by `poll_*` (frames to publish on keys, a request to signal a process, the next deadline)
//! and, at the end, the mission's report. It starts no thread and no process and reads no
//! file; its dependencies hold no socket, runtime, signal or operating-system randomness
//! crate (its `dependencies` test reads `cargo metadata` and fails naming any). The same
//! inputs give the same outputs, bit for bit: `frta-net` drives these machines over zenoh,
//! its `dst` test through a simulated network and clock under seeded fault schedules.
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
//! use frta_proto::mission::Mission;
//! use frta_proto::{Transmit, base::BaseMachine, body::sim_body, robot::RobotMachine};
//! use frta_sim::{Scenario, SimConfig};
//! use frta_token::{RobotId, wire::MissionId};
//!
//! let mut scenario = Scenario::paper_instance(1)?;
//! scenario.robots.truncate(3);
//! scenario.tasks.truncate(8);
//! let config = SimConfig::static_scenario();
//! let id = MissionId([7; 16]);
//! let mission = Mission { compare_sim: true, ..Mission::new(&scenario, config, "FRTA", 7, 0, id) };
//! let checked = mission.check(None)?;
//! let (scenario, zero) = (checked.scenario(), Duration::ZERO);
//! let mut base = BaseMachine::new(&mission, scenario, checked.allocator(), None, zero)?;
//! let tasks: Arc<[_]> = scenario.tasks.iter().map(|t| t.view()).collect();
//! let mut robots = Vec::new();
//! for (i, spec) in scenario.robots.iter().enumerate() {
//!     let own = mission.check(None)?;
//!     let body = sim_body(&own, i)?;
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
pub mod body;
pub mod brain;
pub mod channel;
mod error;
pub mod keys;
pub mod mission;
pub mod msg;
pub mod reliable;
pub mod replica;
pub mod report;
pub mod robot;
pub mod timers;

pub use error::ProtoError;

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

/// A digest of `value` (the project's [`frta_sim::Fingerprint`], whose algorithm is fixed:
/// the same on every run, machine of one byte order and Rust release).
fn digest(value: &impl std::hash::Hash) -> u64 {
    use std::hash::Hasher;
    let mut h = frta_sim::Fingerprint::default();
    value.hash(&mut h);
    h.finish()
}
