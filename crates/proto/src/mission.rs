//! What the machines of a mission know: the scenario, the allocator, the seed and run, the
//! mission's id, the clock, the timings and the faults to inject. No endpoint, no file, no
//! process: a deployment (`frta_net::plan::Plan`) holds a `Mission` and says where each part
//! runs.
//!
//! ```
//! use frta_proto::mission::{Clock, Mission};
//! use frta_sim::{Scenario, SimConfig};
//! use frta_token::wire::MissionId;
//!
//! let scenario = Scenario::paper_instance(1)?;
//! let mission = Mission {
//!     clock: Clock::FreeRunning { tick_ms: 10 },
//!     ..Mission::new(&scenario, SimConfig::static_scenario(), "FRTA", 7, 0, MissionId([1; 16]))
//! };
//! let checked = mission.check(None)?;
//! assert_eq!(checked.scenario().robots.len(), 6); // instance 1: 6 robots, 64 tasks
//! assert!(Mission { drop: 1.5, ..mission }.validate().is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use frta_sim::{Scenario, SimConfig};
use frta_token::RobotId;
use frta_token::wire::{Key, MissionId};
use serde::{Deserialize, Serialize};

use crate::ProtoError;

/// The largest team a mission may hold, robots.
pub const MAX_TEAM: usize = 2_000;

/// The longest acknowledgement timeout, ms.
pub const MAX_ACK_TIMEOUT_MS: u64 = 60_000;

/// The longest free-running tick, ms.
pub const MAX_TICK_MS: u64 = 10_000;

/// A mission: what every machine of the team computes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mission {
    /// The scenario, as its JSON.
    pub scenario_json: String,
    /// The simulator's settings (failure model, cost, arrival rule).
    pub config: SimConfig,
    /// The allocator's name ([`frta_alloc::by_name`]).
    pub algorithm: String,
    /// The master seed.
    pub seed: u64,
    /// The run index: the run's streams are `frta_sim::rng::run_seed(seed, run)`'s.
    pub run: u64,
    /// The mission's id (`mission` in a plan's JSON).
    #[serde(rename = "mission")]
    pub id: MissionId,
    /// Who drives the ticks.
    pub clock: Clock,
    /// How long a hand-over waits for its acknowledgement before it is sent again, ms.
    pub ack_timeout_ms: u64,
    /// The fraction of token transmissions the sender drops on purpose (seeded).
    pub drop: f64,
    /// How long a member may be silent before it is lost, ms (the transport's lease; a
    /// robot fences itself after it and two heartbeats, [`crate::EPOCH_EVERY_MS`]).
    pub lease_ms: u64,
    /// Faults to inject.
    pub faults: Vec<Fault>,
    /// Whether the base station runs the simulator alongside and compares (lockstep).
    pub compare_sim: bool,
}

impl Mission {
    /// A mission of `scenario` with id `id`: lockstep, a 2 s lease, a 200 ms acknowledgement
    /// timeout, nothing dropped, no faults, no comparison with the simulator.
    #[must_use]
    pub fn new(
        scenario: &Scenario,
        config: SimConfig,
        algorithm: &str,
        seed: u64,
        run: u64,
        id: MissionId,
    ) -> Self {
        Mission {
            scenario_json: scenario.to_json(),
            config,
            algorithm: algorithm.to_owned(),
            seed,
            run,
            id,
            clock: Clock::Lockstep,
            ack_timeout_ms: 200,
            drop: 0.0,
            lease_ms: 2_000,
            faults: Vec::new(),
            compare_sim: false,
        }
    }

    /// The scenario.
    ///
    /// # Errors
    /// [`ProtoError::Sim`] for a scenario the simulator refuses.
    pub fn scenario(&self) -> Result<Scenario, ProtoError> {
        Ok(Scenario::from_json(&self.scenario_json, "team")?)
    }

    /// The run's seed.
    #[must_use]
    pub fn run_seed(&self) -> u64 {
        frta_sim::rng::run_seed(self.seed, self.run)
    }

    /// Checks the mission and returns its scenario.
    ///
    /// # Errors
    /// [`ProtoError::InvalidParameter`] naming the first setting out of range;
    /// [`ProtoError::Sim`] for a scenario or configuration the model refuses.
    pub fn validate(&self) -> Result<Scenario, ProtoError> {
        self.validated().map(|(s, _)| s)
    }

    /// The checks of [`validate`](Self::validate), giving the scenario and the allocator
    /// each made once.
    fn validated(&self) -> Result<(Scenario, Box<dyn frta_alloc::Allocator>), ProtoError> {
        let s = self.scenario()?;
        frta_sim::remote::RemoteWorld::supports(&self.config)?;
        let bad = |name, reason: String| Err(ProtoError::InvalidParameter { name, reason });
        if s.robots.len() > MAX_TEAM {
            let n = s.robots.len();
            return bad("scenario", format!("{n} robots: at most {MAX_TEAM}"));
        }
        let Some(allocator) = frta_alloc::by_name(&self.algorithm) else {
            let a = &self.algorithm;
            return bad("algorithm", format!("{a:?} is not an allocator's name"));
        };
        if !(0.0..1.0).contains(&self.drop) {
            return bad("drop", format!("{} is outside [0, 1)", self.drop));
        }
        if !(1..=MAX_ACK_TIMEOUT_MS).contains(&self.ack_timeout_ms) {
            let ms = self.ack_timeout_ms;
            return bad(
                "ack_timeout_ms",
                format!("{ms} is outside 1..={MAX_ACK_TIMEOUT_MS}"),
            );
        }
        if let Clock::FreeRunning { tick_ms } = self.clock {
            if !(1..=MAX_TICK_MS).contains(&tick_ms) {
                return bad("tick_ms", format!("{tick_ms} is outside 1..={MAX_TICK_MS}"));
            }
            if self.compare_sim {
                let why = "only a lockstep run is the simulator's computation";
                return bad("compare_sim", why.into());
            }
        }
        for f in &self.faults {
            if let Target::Robot(r) = f.target()
                && !s.robots.iter().any(|x| x.id == r.0)
            {
                return bad("fault", format!("{r} is not in the scenario"));
            }
        }
        Ok((s, allocator))
    }

    /// The mission checked ([`validate`](Self::validate)), its scenario parsed and its
    /// allocator made once, with the mission's `key` (`None`: unauthenticated): what a
    /// machine starts from.
    ///
    /// # Errors
    /// As [`validate`](Self::validate).
    pub fn check(&self, key: Option<Key>) -> Result<CheckedMission<'_>, ProtoError> {
        let (scenario, allocator) = self.validated()?;
        Ok(CheckedMission {
            mission: self,
            scenario,
            allocator,
            key,
        })
    }
}

/// A mission checked once ([`Mission::check`]): the mission, its parsed scenario, its
/// allocator and its key.
pub struct CheckedMission<'m> {
    mission: &'m Mission,
    scenario: Scenario,
    allocator: Box<dyn frta_alloc::Allocator>,
    key: Option<Key>,
}

impl std::fmt::Debug for CheckedMission<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CheckedMission")
            .field("scenario", &self.scenario.name)
            .field("algorithm", &self.allocator.name())
            .finish_non_exhaustive()
    }
}

impl<'m> CheckedMission<'m> {
    /// The mission.
    #[must_use]
    pub fn mission(&self) -> &'m Mission {
        self.mission
    }

    /// The scenario.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The allocator.
    #[must_use]
    pub fn allocator(&self) -> &dyn frta_alloc::Allocator {
        self.allocator.as_ref()
    }

    /// The mission's key.
    #[must_use]
    pub fn key(&self) -> Option<&Key> {
        self.key.as_ref()
    }

    /// The mission, the scenario and the allocator, owned.
    #[must_use]
    pub fn into_parts(self) -> (&'m Mission, Scenario, Box<dyn frta_alloc::Allocator>) {
        (self.mission, self.scenario, self.allocator)
    }
}

/// Who drives the ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Clock {
    /// The base station, tick by tick: every robot steps and reports before the next tick,
    /// so a run is [`frta_sim::simulate`]'s computation.
    Lockstep,
    /// Each robot at its own clock, one tick every `tick_ms` ms of real time.
    FreeRunning {
        /// Real milliseconds per tick.
        tick_ms: u64,
    },
}

/// Whom a fault strikes: a robot, given by id or as whoever holds the token (or is
/// receiving it) at that tick, or a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Target {
    /// This robot.
    Robot(RobotId),
    /// The token's holder.
    Holder,
    /// Whichever station leads at that tick (`base`; with one station, the base station).
    Base,
    /// Station `k` (`station:K`).
    Station(u32),
}

/// A fault the base station injects (a real signal, in a team of processes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fault {
    /// SIGKILL at the tick.
    Kill {
        /// Whom.
        target: Target,
        /// When.
        tick: u32,
    },
    /// SIGSTOP at the tick, SIGCONT `ms` later.
    Pause {
        /// Whom.
        target: Target,
        /// When.
        tick: u32,
        /// For how long, ms.
        ms: u64,
    },
}

/// The longest pause a mission may ask for, ms.
pub const MAX_PAUSE_MS: u64 = 600_000;

impl std::str::FromStr for Target {
    type Err = ProtoError;

    /// A robot id, `holder`, `base` or `station:K`.
    fn from_str(s: &str) -> Result<Self, ProtoError> {
        match s {
            "holder" => return Ok(Target::Holder),
            "base" => return Ok(Target::Base),
            _ => {}
        }
        if let Some(k) = s.strip_prefix("station:") {
            return k
                .parse()
                .map(Target::Station)
                .map_err(|_| fault_syntax(format!("{k:?} is not a station's index")));
        }
        s.parse().map(|id| Target::Robot(RobotId(id))).map_err(|_| {
            fault_syntax(format!(
                "{s:?} is neither a robot id, `holder`, `base` nor `station:K`"
            ))
        })
    }
}

pub(crate) fn fault_syntax(reason: String) -> ProtoError {
    ProtoError::InvalidParameter {
        name: "fault",
        reason,
    }
}

/// A tick of a fault or a partition: 1 or more.
///
/// # Errors
/// [`ProtoError::InvalidParameter`] (named `fault`) for anything else.
pub fn parse_tick(s: &str) -> Result<u32, ProtoError> {
    match s.parse::<u32>() {
        Ok(t) if t >= 1 => Ok(t),
        _ => Err(fault_syntax(format!("{s:?} is not a tick (1 or more)"))),
    }
}

impl Fault {
    /// The tick it strikes at.
    #[must_use]
    pub fn tick(&self) -> u32 {
        match *self {
            Fault::Kill { tick, .. } | Fault::Pause { tick, .. } => tick,
        }
    }

    /// Whom it strikes.
    #[must_use]
    pub fn target(&self) -> Target {
        match *self {
            Fault::Kill { target, .. } | Fault::Pause { target, .. } => target,
        }
    }

    /// A kill written `ROBOT@TICK` (`ROBOT` an id or `holder`), as `team --kill` takes it.
    ///
    /// ```
    /// use frta_proto::mission::{Fault, Target};
    /// assert_eq!(Fault::parse_kill("holder@40")?, Fault::Kill { target: Target::Holder, tick: 40 });
    /// assert!(Fault::parse_kill("3@0").is_err());
    /// # Ok::<(), frta_proto::ProtoError>(())
    /// ```
    ///
    /// # Errors
    /// [`ProtoError::InvalidParameter`] naming what is not of that form.
    pub fn parse_kill(s: &str) -> Result<Fault, ProtoError> {
        let (r, t) = s
            .split_once('@')
            .ok_or_else(|| fault_syntax(format!("{s:?} is not ROBOT@TICK")))?;
        Ok(Fault::Kill {
            target: r.parse()?,
            tick: parse_tick(t)?,
        })
    }

    /// A pause written `ROBOT@TICK:MS` (1 to [`MAX_PAUSE_MS`] ms), as `team --pause` takes it.
    ///
    /// # Errors
    /// [`ProtoError::InvalidParameter`] naming what is not of that form.
    pub fn parse_pause(s: &str) -> Result<Fault, ProtoError> {
        let form = || fault_syntax(format!("{s:?} is not ROBOT@TICK:MS"));
        let (r, rest) = s.split_once('@').ok_or_else(form)?;
        let (t, ms) = rest.split_once(':').ok_or_else(form)?;
        let ms = ms
            .parse::<u64>()
            .ok()
            .filter(|m| (1..=MAX_PAUSE_MS).contains(m))
            .ok_or_else(|| fault_syntax(format!("{ms:?} is not 1..={MAX_PAUSE_MS} ms")))?;
        Ok(Fault::Pause {
            target: r.parse()?,
            tick: parse_tick(t)?,
            ms,
        })
    }
}

/// A process a partition cuts off: a robot's, a station's, or the base station's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Member {
    /// Robot `id`'s process.
    Robot(RobotId),
    /// Station `k`'s process (`station:K`; with one station, station 0 is the base station).
    Station(u32),
    /// Whichever station leads when the partition starts (`base`).
    Base,
}

impl std::str::FromStr for Member {
    type Err = ProtoError;

    /// A robot id, `station:K` or `base` (a [`Target`] that names a process).
    fn from_str(s: &str) -> Result<Self, ProtoError> {
        match s.parse::<Target>()? {
            Target::Robot(r) => Ok(Member::Robot(r)),
            Target::Station(k) => Ok(Member::Station(k)),
            Target::Base => Ok(Member::Base),
            Target::Holder => Err(fault_syntax(
                "`holder` is no process to cut off: name a robot, `station:K` or `base`".into(),
            )),
        }
    }
}
