//! The driver: one run from start to end.

use frta_alloc::Allocator;

use crate::observer::Observer;
use crate::{Partition, Regions, RunReport, Scenario, SimConfig, SimError, Tokens, World};

/// One simulation run: a scenario, an allocator, a configuration and a run seed; the loop
/// over [`World::step_observed`] until the run ends.
///
/// With [`SimConfig::tokens`] other than [`Tokens::One`] (the scale-out mode) the world is
/// cut into regions, one token each ([`Partition`], [`Regions`]); a partition of one region is
/// the one-token run itself. Regions run on all cores when `observer` is silent
/// ([`Observer::is_silent`]); otherwise one after the other, tick by tick, each telling
/// `observer` its own events.
///
/// ```
/// use frta_sim::{Scenario, SimConfig, simulate, NoObserver};
/// let scenario = Scenario::paper_instance(1)?;
/// let frta = frta_alloc::Frta::new();
/// let report = simulate(&scenario, &frta, &SimConfig::default(), 7, 0, &mut NoObserver)?;
/// assert!(report.completed > 0 && report.completed <= 64);
/// assert_eq!(report.tasks, 64);
/// # Ok::<(), frta_sim::SimError>(())
/// ```
///
/// # Errors
/// As [`World::new`] and [`World::step`].
pub fn simulate(
    scenario: &Scenario,
    allocator: &dyn Allocator,
    config: &SimConfig,
    run_seed: u64,
    run: u64,
    observer: &mut dyn Observer,
) -> Result<RunReport, SimError> {
    if config.tokens != Tokens::One {
        let partition = Partition::new(scenario, config.tokens)?;
        if partition.len() > 1 {
            return simulate_regions(
                scenario,
                &partition,
                allocator,
                config,
                (run_seed, run),
                observer,
            );
        }
    }
    let mut world = World::new(scenario, allocator, config, run_seed, run)?;
    while !world.is_done() {
        world.step_observed(observer)?;
    }
    Ok(world.into_report())
}

/// The scale-out run of [`simulate`].
fn simulate_regions(
    scenario: &Scenario,
    partition: &Partition,
    allocator: &dyn Allocator,
    config: &SimConfig,
    (run_seed, run): (u64, u64),
    observer: &mut dyn Observer,
) -> Result<RunReport, SimError> {
    let mut regions = Regions::new(scenario, partition, allocator, config, run_seed, run)?;
    if observer.is_silent() {
        regions.run()?;
    } else {
        while !regions.is_done() {
            regions.step_observed(observer)?;
        }
    }
    Ok(regions.report())
}

#[cfg(test)]
mod tests {
    use super::simulate;
    use crate::market::Coordination;
    use crate::{Comm, NoObserver, Scenario, SimConfig};

    /// The candidates' consensus is the whole table's, run for run, on every radio.
    #[test]
    fn the_candidates_give_the_whole_tables_result() {
        let scenario = Scenario::paper_instance(2).expect("shipped");
        let frta = frta_alloc::Frta::new();
        for comm in [
            Comm::default(),
            Comm {
                loss: 0.3,
                ..Comm::default()
            },
            Comm {
                range: Some(60.0),
                base_range: Some(60.0),
                ..Comm::default()
            },
        ] {
            for dynamic in [false, true] {
                let config = SimConfig {
                    coordination: Coordination::cbba(),
                    comm,
                    claims_per_tick: Some(2),
                    measure_runtime: false,
                    count_bytes: true,
                    ..if dynamic {
                        SimConfig::dynamic_scenario()
                    } else {
                        SimConfig::static_scenario()
                    }
                };
                let run = |whole: bool| {
                    crate::market::consensus::WHOLE.with(|w| w.set(whole));
                    simulate(&scenario, &frta, &config, 9, 0, &mut NoObserver).expect("runs")
                };
                let (fast, whole) = (run(false), run(true));
                crate::market::consensus::WHOLE.with(|w| w.set(false));
                assert_eq!(fast, whole, "{comm:?} dynamic {dynamic}");
            }
        }
    }
}
