//! A robot's process: [`proto::robot::RobotMachine`](crate::proto::robot::RobotMachine)
//! driven over a zenoh link, with its body.

use std::sync::Arc;
use std::time::{Duration, Instant};

use frta_alloc::TaskView;
use frta_token::RobotId;

use crate::NetError;
use crate::body::{Body, sim_body};
use crate::keys::Keys;
use crate::plan::{CheckedPlan, Plan};
use crate::proto::robot::RobotMachine;
pub use crate::proto::robot::{BASE_SILENCE_MS, RobotEnd};
use crate::transport::{Event, Link};

/// The longest the loop waits for a frame before it looks at the machine's timers again, ms.
const MAX_WAIT_MS: u64 = 50;

/// A robot node: the robot's protocol and its zenoh link.
pub struct RobotNode<B: Body> {
    machine: RobotMachine<B>,
    link: Link,
    origin: Instant,
}

impl<B: Body> std::fmt::Debug for RobotNode<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RobotNode")
            .field("machine", &self.machine)
            .finish_non_exhaustive()
    }
}

/// Runs robot `id` of `plan` with the simulator's body until the mission ends or it is
/// declared failed.
///
/// # Errors
/// [`NetError`] when the plan is invalid, the session cannot open, or the base station
/// is not heard within [`BASE_SILENCE_MS`] past the lease.
pub fn run_sim_robot(plan: &Plan, id: RobotId) -> Result<RobotEnd, NetError> {
    let checked = plan.check()?;
    let scenario = checked.scenario();
    let index = scenario
        .robots
        .iter()
        .position(|r| r.id == id.0)
        .ok_or_else(|| NetError::InvalidParameter {
            name: "robot",
            reason: format!("{id} is not in the scenario"),
        })?;
    let body = sim_body(checked.mission(), index)?;
    let tasks: Arc<[TaskView]> = scenario.tasks.iter().map(|t| t.view()).collect();
    RobotNode::new(checked, id, index, body, tasks)?.run()
}

impl<B: Body> RobotNode<B> {
    /// Robot `id` (at `index` in the scenario) of `plan`, driving `body`, its session open
    /// and its liveliness announced.
    ///
    /// # Errors
    /// As [`run_sim_robot`].
    pub fn new(
        checked: CheckedPlan<'_>,
        id: RobotId,
        index: usize,
        body: B,
        tasks: Arc<[TaskView]>,
    ) -> Result<Self, NetError> {
        let plan = checked.plan();
        let mut link = Link::open(&plan.robot_endpoints(index)?, Keys::new(plan.mission.id))?;
        let origin = Instant::now();
        let machine = RobotMachine::new(checked.into_mission(), id, body, tasks, Duration::ZERO)?;
        for k in machine.subscriptions() {
            link.subscribe(&k)?;
        }
        link.announce(id)?;
        Ok(RobotNode {
            machine,
            link,
            origin,
        })
    }

    /// The event loop, until the mission ends or the robot is declared failed.
    ///
    /// # Errors
    /// As [`run_sim_robot`].
    pub fn run(mut self) -> Result<RobotEnd, NetError> {
        let ended = self.drive();
        self.link.close();
        ended
    }

    fn drive(&mut self) -> Result<RobotEnd, NetError> {
        loop {
            while let Some(t) = self.machine.poll_transmit() {
                self.link.put(&t.key, t.frame)?;
            }
            if let Some(end) = self.machine.end() {
                return Ok(end);
            }
            let now = self.origin.elapsed();
            let wait = self
                .machine
                .poll_timeout()
                .map_or(Duration::MAX, |at| at.saturating_sub(now))
                .min(Duration::from_millis(MAX_WAIT_MS));
            // The time each frame is handled at is read when it is handled, not when it
            // arrived: a robot back from a pause fences itself before it acts on anything
            // it heard before.
            if let Some(Event::Data { key, payload, .. }) = self.link.recv_timeout(wait) {
                self.machine
                    .handle_frame(self.origin.elapsed(), &key, &payload)?;
            }
            self.machine.handle_timeout(self.origin.elapsed())?;
        }
    }
}
