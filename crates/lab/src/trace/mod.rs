//! Run traces: every event of a run and each robot's motion as straight segments, recorded by
//! an [`frta_sim::Observer`], written as JSON Lines, and replayed.
//!
//! A trace is a header (the scenario, the configuration, the algorithm, the seed, the crate
//! version), then the events in the order they happened, one [`Record`] per line, then the
//! run's [`frta_sim::RunReport`]. Motion is stored as segments of constant velocity (from, to, start and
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

/// Run `run` of an experiment seeded with `master_seed` (its run seed
/// [`frta_sim::rng::run_seed`]`(master_seed, run)`), traced: the same run an experiment's
/// results hold, its every event recorded.
///
/// ```
/// use frta_sim::{Scenario, SimConfig};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let records = frta_lab::trace::traced_run(&scenario, &frta, &SimConfig::default(), 7, 0)?;
/// assert!(matches!(records.first(), Some(frta_lab::trace::Record::Header(_))));
/// assert!(matches!(records.last(), Some(frta_lab::trace::Record::End(_))));
/// # Ok::<(), frta_sim::SimError>(())
/// ```
///
/// # Errors
/// As [`frta_sim::simulate`].
pub fn traced_run(
    scenario: &frta_sim::Scenario,
    allocator: &dyn frta_alloc::Allocator,
    config: &frta_sim::SimConfig,
    master_seed: u64,
    run: u64,
) -> Result<Vec<Record>, frta_sim::SimError> {
    let seed = frta_sim::rng::run_seed(master_seed, run);
    let mut tracer =
        Tracer::new(scenario, config, allocator.name(), seed, run).with_master_seed(master_seed);
    let report = frta_sim::simulate(scenario, allocator, config, seed, run, &mut tracer)?;
    Ok(tracer.finish(&report))
}
