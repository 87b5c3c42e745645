//! The driver: one run from start to end.

use frta_alloc::Allocator;

use crate::observer::Observer;
use crate::{RunReport, Scenario, SimConfig, SimError, World};

/// One simulation run: a scenario, an allocator, a configuration and a run seed; the loop
/// over [`World::step_observed`] until the run ends.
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
    let mut world = World::new(scenario, allocator, config, run_seed, run)?;
    while !world.is_done() {
        world.step_observed(observer)?;
    }
    Ok(world.into_report())
}
