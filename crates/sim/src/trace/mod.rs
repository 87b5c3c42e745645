//! Run traces: every event of a run and each robot's motion as straight segments, recorded by
//! an [`crate::Observer`], written as JSON Lines, and replayed.
//!
//! A trace is a header (the scenario, the configuration, the algorithm, the seed, the crate
//! version), then the events in the order they happened, one [`Record`] per line, then the
//! run's [`crate::RunReport`]. Motion is stored as segments of constant velocity (from, to, start and
//! end tick), so a player interpolates instead of reading a position per robot per tick.
//! [`replay`] rebuilds the final allocation and the report's figures from the events alone.

mod jsonl;
mod record;
mod replay;
mod tracer;

pub use jsonl::{read_jsonl, write_jsonl};
pub use record::{Claimed, Header, MAX_TRACE_LINE, MAX_TRACE_RECORDS, Record, TRACE_FORMAT};
pub(crate) use replay::motions;
pub use replay::{Ended, Replay, replay};
pub use tracer::Tracer;
