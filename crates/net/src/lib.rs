//! # frta-net: the mission token between real robot processes, over zenoh
//!
//! The FRTA paper's token travels over a radio between robots. This crate runs the same
//! algorithms as a team of operating-system processes that pass the token over a real
//! network transport ([zenoh](https://zenoh.io) 1.x, pure Rust), detect failed robots,
//! recover a token lost with its holder, and refuse what does not belong to the mission.
//!
//! - the **protocol** ([`proto`], the crate `frta-proto`): the base station's and the
//!   robot's state machines, without I/O (no socket, no clock read, no thread), checked by a
//!   deterministic simulation test under seeded fault schedules and by an exhaustive search
//!   of a small team; the processes below are loops that move frames between a machine and
//!   zenoh;
//! - a **robot node** ([`robot`]) receives the token, runs any [`frta_alloc::Allocator`] on
//!   its own view ([`brain::Brain`]), hands over by Algorithm 1 and drives a [`body::Body`]
//!   (a real robot's, or the simulator's [`body::SimBody`]);
//! - a **base station** ([`base`]) watches the robots' liveliness, turns a lost robot into
//!   Algorithm 2 and a lost token into a re-issue with the epoch raised, counts completions;
//! - two **clocks** ([`plan::Clock`]): *lockstep*, in which the base station drives the
//!   ticks and a networked run is exactly [`frta_sim::simulate`]'s computation with the same
//!   seed (built on [`frta_sim::remote::RemoteWorld`]), and *free-running* in real time;
//! - a **launcher** ([`team`]) that starts one process per robot and one for the base
//!   station on loopback, injects faults as real signals and reaps every child;
//! - **belonging**: every envelope and control message in a versioned frame
//!   ([`frta_token::wire`]), authenticated with HMAC-SHA256 under a per-mission key when the
//!   mission has a secret; other missions, old epochs and replays are refused and counted.
//!
//! Sessions run in peer mode with multicast and gossip scouting off and explicit endpoints
//! ([`transport::Endpoints`]); the key expressions are in [`keys::Keys`]; `docs/net.md` tells
//! how to run a team across machines.
//!
//! ## The computation without the network
//!
//! The protocol's arithmetic is the simulator's: a base station and one brain per robot,
//! passing the token by value, compute [`frta_sim::simulate`]'s run (`frta-proto`'s `dst` test
//! checks it for every allocator, static, dynamic and FireBird, over its simulated network;
//! the `team` test does it across real processes).
//!
//! ```
//! use std::sync::Arc;
//! use frta_net::body::{Body, SimBody};
//! use frta_net::brain::{Brain, HeldToken};
//! use frta_sim::remote::{Action, RemoteWorld};
//! use frta_sim::{RobotState, Scenario, SimConfig};
//!
//! let scenario = Scenario::paper_instance(1)?;
//! let config = SimConfig::static_scenario();
//! let frta = frta_alloc::Frta::new();
//! let mut station = RemoteWorld::new(&scenario, &frta, &config, 7, 0)?;
//! let tasks: Arc<[frta_alloc::TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
//! // Tick 1: the base station issues the token; the robot it chose visits on its own view.
//! let start = station.begin_tick()?;
//! let Action::Visit(first) = start.action else { unreachable!("tick 1 issues the token") };
//! let i = scenario.robots.iter().position(|r| r.id == first.0).expect("a robot");
//! let spec = &scenario.robots[i];
//! let affinity = scenario.affinity.robot_affinity(&spec.as_combinations)?;
//! let heading = station.initial_headings()[i];
//! let body = SimBody::new(
//!     RobotState::starting(spec, affinity, scenario.mission_ticks, heading),
//!     tasks.clone(),
//!     scenario.world,
//!     config.arrival,
//! );
//! let allocator = Box::new(frta_alloc::Frta::new());
//! let mut brain = Brain::new(first, body, allocator, &config, scenario.world, tasks, 7)?;
//! let draws = station.draws(); // the streams' positions travel with the token
//! let mut held = HeldToken { token: station.world().token().clone(), epoch: 0, seq: 1, draws };
//! let visit = brain.visit(&mut held)?;
//! assert!(!visit.claims.is_empty());
//! assert!(held.token.visit_done());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## A team of processes
//!
//! ```no_run
//! use frta_net::plan::{Clock, Fault, Plan, Target};
//! use frta_sim::{Scenario, SimConfig};
//!
//! // A program that is its own team: the launcher starts it again in each role.
//! frta_net::team::exit_if_role();
//! let scenario = Scenario::paper_instance(1)?;
//! let config = SimConfig::static_scenario();
//! let mut plan = Plan::local(&scenario, config, "FRTA", 1, 0, "target/team".into())?;
//! plan.mission.clock = Clock::FreeRunning { tick_ms: 10 };
//! plan.mission.faults = vec![Fault::Kill { target: Target::Holder, tick: 40 }];
//! let outcome = frta_net::team::launch(&plan, &std::env::current_exe()?)?;
//! println!("{} of {} tasks", outcome.report.run.completed, outcome.report.run.tasks);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod base;
pub mod consensus;
mod error;
pub mod intruder;
pub mod nemesis;
pub mod netns;
pub mod plan;
pub mod replica;
pub mod robot;
pub mod team;
pub mod transport;

/// The protocol without I/O ([`frta_proto`]): the machines this crate drives.
pub use frta_proto as proto;
pub use frta_proto::{body, brain, keys, msg, report};

pub use error::NetError;
/// The zenoh this crate is built on (its sessions, configuration and key expressions).
pub use zenoh;
