//! What a trace holds: its header and its records.

use serde::{Deserialize, Serialize};

use frta_sim::{RunReport, Scenario, SimConfig};

/// The trace format's name and version, the header's `format`.
pub const TRACE_FORMAT: &str = "frta-trace/2";

/// The longest trace line [`super::read_jsonl`] accepts, in bytes (a header carries the scenario).
pub const MAX_TRACE_LINE: usize = 64 << 20;

/// The most records [`super::read_jsonl`] reads.
pub const MAX_TRACE_RECORDS: usize = 50_000_000;

/// What a trace says of the run it records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`TRACE_FORMAT`].
    pub format: String,
    /// The version of `frta-sim` that made the trace.
    pub crate_version: String,
    /// The scenario (read back through [`Scenario::from_json`], so it is validated).
    #[serde(deserialize_with = "scenario_from_json")]
    pub scenario: Scenario,
    /// The configuration.
    pub config: SimConfig,
    /// The allocator's name.
    pub algorithm: String,
    /// The run seed, written as a decimal string (a JSON number loses the last digits of a
    /// 64-bit seed in JavaScript and many JSON readers); a number reads too (format 1).
    #[serde(with = "decimal")]
    pub seed: u64,
    /// The master seed of the experiment the run belongs to (the run seed is
    /// `rng::run_seed(master_seed, run)`), when the tracer was told it; a decimal string.
    #[serde(
        default,
        with = "decimal_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub master_seed: Option<u64>,
    /// The run's index.
    pub run: u64,
}

/// A `u64` written as a decimal string, read from a string or a number.
mod decimal {
    use serde::{Deserialize, Deserializer, Serializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    pub(super) enum Either {
        Number(u64),
        Text(String),
    }

    impl Either {
        pub(super) fn value<E: serde::de::Error>(self) -> Result<u64, E> {
            match self {
                Either::Number(n) => Ok(n),
                Either::Text(t) => t.parse().map_err(|_| {
                    E::custom(format!(
                        "'{}' is not a seed (a decimal u64)",
                        frta_sim::quoted(&t)
                    ))
                }),
            }
        }
    }

    pub(super) fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(v)
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        Either::deserialize(d)?.value()
    }
}

/// [`decimal`] for an optional seed.
mod decimal_option {
    use serde::{Deserialize, Deserializer, Serializer};

    #[allow(clippy::ref_option)] // serde's `with` passes `&Option<T>`
    pub(super) fn serialize<S: Serializer>(v: &Option<u64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => super::decimal::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
        Option::<super::decimal::Either>::deserialize(d)?
            .map(super::decimal::Either::value)
            .transpose()
    }
}

fn scenario_from_json<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Scenario, D::Error> {
    let value = serde_json::Value::deserialize(d)?;
    Scenario::from_json(&value.to_string(), "trace").map_err(serde::de::Error::custom)
}

/// A task claimed in a token visit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Claimed {
    /// The task's id.
    pub task: u32,
    /// The capability it was claimed with (its reward once completed).
    pub capability: f64,
}

/// One line of a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Record {
    /// The first line.
    Header(Box<Header>),
    /// A task that arrived during the run became known (added to the token).
    Arrived {
        /// The tick.
        tick: u32,
        /// The task's id.
        task: u32,
    },
    /// A token visit: the holder (issued or handed the token if `received`), the token's epoch
    /// (re-issues so far), what it claimed, whether it became unavailable.
    Pass {
        /// The tick.
        tick: u32,
        /// The visiting robot's id.
        holder: u32,
        /// Re-issues of the token so far.
        epoch: u32,
        /// Whether the token was passed to the holder for this visit (one message).
        received: bool,
        /// The tasks claimed.
        claimed: Vec<Claimed>,
        /// Whether the holder was marked unavailable.
        unavailable: bool,
    },
    /// A robot started executing a task (it arrived there).
    Start {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The task's id.
        task: u32,
    },
    /// A robot completed a task.
    Finish {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The task's id.
        task: u32,
        /// Its reward (the capability the run credits it with).
        reward: f64,
    },
    /// A robot failed and released these tasks.
    Failure {
        /// The tick.
        tick: u32,
        /// The robot's id.
        robot: u32,
        /// The released tasks' ids.
        released: Vec<u32>,
    },
    /// The base station re-issued the token after its holder failed (one message).
    Reissue {
        /// The tick.
        tick: u32,
        /// The receiver's id.
        to: u32,
        /// The token's epoch from now on.
        epoch: u32,
    },
    /// A task's deadline passed before it was completed.
    Expire {
        /// The tick.
        tick: u32,
        /// The task's id.
        task: u32,
    },
    /// A robot moved (or stood, `from == to`) at constant velocity from tick `t0` to `t1`.
    Move {
        /// The robot's id.
        robot: u32,
        /// Position at `t0`.
        from: [f64; 2],
        /// Position at `t1`.
        to: [f64; 2],
        /// Start tick.
        t0: u32,
        /// End tick.
        t1: u32,
    },
    /// The figures after a tick, cumulative.
    Tick {
        /// The tick.
        tick: u32,
        /// Tasks completed.
        completed: u32,
        /// Messages (the report's `messages`).
        messages: u64,
        /// Sum of the completed tasks' rewards.
        reward: f64,
        /// Resource spent by all robots (robot-ticks).
        resource_used: u64,
    },
    /// The last line: the run's report.
    End(Box<RunReport>),
}

impl Record {
    /// `(tick, phase)` for ordering a trace's records (see [`super::Tracer::finish`]).
    pub(super) fn order(&self) -> (u32, u8) {
        match *self {
            Record::Header(_) => (0, 0),
            Record::Arrived { tick, .. } => (tick, 1),
            Record::Failure { tick, .. } | Record::Reissue { tick, .. } => (tick, 2),
            Record::Pass { tick, .. } => (tick, 3),
            Record::Start { tick, .. } | Record::Finish { tick, .. } => (tick, 4),
            Record::Expire { tick, .. } => (tick, 5),
            Record::Tick { tick, .. } => (tick, 6),
            Record::Move { .. } => (u32::MAX, 7),
            Record::End(_) => (u32::MAX, 8),
        }
    }
}
