//! What can be read of a [`World`] between ticks: the robots, the tasks and their status,
//! the token, the tick, and the run's report so far.

use frta_alloc::{Point, TaskView};
use frta_token::MissionToken;

use crate::observer::WorldView;
use crate::report::{Of, Part};
use crate::{RobotState, RunReport, Scenario, TaskSpec, TaskStatus, World};

impl World<'_> {
    /// Whether the run has ended.
    #[must_use]
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The last tick simulated (0 before the first step).
    #[must_use]
    pub fn tick(&self) -> u32 {
        self.tick
    }

    /// The scenario being run.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    /// The allocator's name (under a market protocol, its valuation's: `"C"` or `"linear"`).
    #[must_use]
    pub fn algorithm(&self) -> &str {
        if self.config.coordination.is_token() {
            self.allocator.name()
        } else {
            self.config.valuation.name()
        }
    }

    /// Every transmission so far: the token's (with the radio's extra sends) and the market
    /// protocol's.
    fn messages(&self) -> u64 {
        self.board.token().messages()
            + self.radio.extra
            + self.market.as_ref().map_or(0, |m| m.messages())
    }

    /// The run seed the streams derive from, and the run's index.
    #[must_use]
    pub fn seed_and_run(&self) -> (u64, u64) {
        (self.seed, self.run)
    }

    /// The robots, in scenario order: positions, headings, resources, plans.
    #[must_use]
    pub fn robots(&self) -> &[RobotState] {
        &self.robots
    }

    /// The scenario's tasks, by index.
    #[must_use]
    pub fn tasks(&self) -> &[TaskSpec] {
        &self.scenario.tasks
    }

    /// The tasks as the allocators see them now, by index (a failed robot's partial work
    /// shortens a task when [`crate::PartialWork::Resumed`]).
    #[must_use]
    pub fn task_views(&self) -> &[TaskView] {
        &self.tasks
    }

    /// Each task's state, by index.
    #[must_use]
    pub fn task_status(&self) -> &[TaskStatus] {
        self.ledger.status()
    }

    /// The mission token (the world's copy).
    #[must_use]
    pub fn token(&self) -> &MissionToken {
        self.board.token()
    }

    /// The task (scenario index) at each position of the token: tasks join it as they arrive.
    #[must_use]
    pub fn token_tasks(&self) -> &[usize] {
        self.board.of_position()
    }

    /// Where robot `index` will be after its last scheduled task.
    #[must_use]
    pub fn planned_position(&self, index: usize) -> Option<Point> {
        self.robots
            .get(index)
            .map(|r| r.planned_position(&self.tasks))
    }

    /// Robots, tasks and token at once, as observers see them.
    #[must_use]
    pub fn view(&self) -> WorldView<'_> {
        WorldView {
            robots: &self.robots,
            tasks: &self.scenario.tasks,
            token: self.board.token(),
            status: self.ledger.status(),
            messages: self.messages(),
        }
    }

    /// The report of the run so far (of the whole run once [`is_done`](Self::is_done)).
    #[must_use]
    pub fn report(&self) -> RunReport {
        let of = Of {
            scenario: self.scenario,
            algorithm: self.algorithm(),
            protocol: self.config.coordination.name(),
            utilization: self.config.utilization,
            seed: self.seed,
            run: self.run,
        };
        crate::report::build(&of, &[self.part()])
    }

    /// The report of the finished run.
    #[must_use]
    pub fn into_report(self) -> RunReport {
        self.report()
    }

    /// This world's share of a run's report.
    pub(crate) fn part(&self) -> Part<'_> {
        Part {
            scenario: self.scenario,
            robots: &self.robots,
            ledger: &self.ledger,
            tick: self.tick,
            messages: self.messages(),
            bytes: self.radio.bytes + self.market.as_ref().map_or(0, |m| m.bytes()),
            retransmissions: self.radio.retransmissions,
            ticks_in_flight: self.radio.ticks_in_flight,
            ticks_stalled: self.radio.ticks_stalled,
            evaluations: self.visitor.evaluations(),
            runtime_ns: self.visitor.runtime_ns()
                + self.market.as_ref().map_or(0, |m| m.runtime_ns()),
            wasted_travel: self.market.as_ref().map_or(0.0, |m| m.wasted_travel),
            conflicts: self.market.as_ref().map_or(0, |m| m.conflicts),
        }
    }
}
