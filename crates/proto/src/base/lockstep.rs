//! Lockstep: the base station drives the ticks, each a sequence of phases (the losses of
//! the robots the tick failed, the token's visit, every robot's motion), and the run is
//! exactly the simulator's.

use frta_sim::remote::Action;
use frta_token::wire::decode;
use frta_token::{RobotId, TaskId};

use super::{BaseMachine, Membership, Phase, Timer};
use crate::ProtoError;
use crate::msg::Message;

impl BaseMachine<'_> {
    /// Tick `world.tick() + 1` begins: its faults, its failures (their processes killed,
    /// their loss awaited).
    pub(super) fn start_lockstep_tick(
        &mut self,
        completed: Vec<TaskId>,
        headings: Vec<(RobotId, f64)>,
    ) -> Result<(), ProtoError> {
        let tick = self.model.world().tick() + 1;
        self.inject(tick)?;
        let start = self.model.begin_tick()?;
        for f in &start.failures {
            self.kill(f.robot);
        }
        self.enter(Phase::Losses {
            tick,
            start,
            completed,
            headings,
        });
        self.lockstep_progress()
    }

    fn enter(&mut self, phase: Phase) {
        self.phase = phase;
        self.timers.set(Timer::Phase, self.now + self.phase_timeout);
    }

    /// The lockstep phases move on as far as what has arrived allows.
    pub(super) fn lockstep_progress(&mut self) -> Result<(), ProtoError> {
        loop {
            let ready = match &self.phase {
                Phase::Losses { start, .. } => start
                    .failures
                    .iter()
                    .all(|f| self.members.get(f.robot) == Some(Membership::Lost)),
                Phase::Visit { action, .. } => self.visit_arrived(*action),
                Phase::Motion { alive, .. } => alive
                    .iter()
                    .all(|r| self.this_tick.moved.contains_key(r) || self.members.is_gone(*r)),
                _ => return Ok(()),
            };
            if !ready {
                return Ok(());
            }
            match std::mem::replace(&mut self.phase, Phase::Done) {
                Phase::Losses {
                    tick,
                    start,
                    completed,
                    headings,
                } => self.announce_tick(tick, &start, completed, headings)?,
                Phase::Visit { tick, .. } => self.end_visit(tick)?,
                Phase::Motion { tick, alive } => self.end_lockstep_tick(tick, alive)?,
                _ => return Ok(()),
            }
        }
    }

    /// The failures carried out (the epoch raised, the token sent when issued or
    /// re-issued) and the tick announced with what the holder must know.
    fn announce_tick(
        &mut self,
        tick: u32,
        start: &frta_sim::remote::TickStart,
        completed: Vec<TaskId>,
        headings: Vec<(RobotId, f64)>,
    ) -> Result<(), ProtoError> {
        let (failed, send_token) = self.after_failures(tick, start)?;
        let action = start.action;
        self.send_control(
            self.wire.keys.tick(),
            Message::Tick {
                tick,
                completed,
                failed,
                headings,
                action,
            },
        )?;
        // A visit reported before now is not this tick's; the token goes after the tick's
        // news, so that its receiver visits knowing the tick and its failures.
        self.this_tick.visited = None;
        if send_token {
            self.send_token()?;
        }
        match action {
            Action::None => self.begin_motion(tick),
            _ => {
                self.enter(Phase::Visit { tick, action });
                Ok(())
            }
        }
    }

    /// Whether the visit of `action` has come, or its robot is gone (its failure is then
    /// applied at the next tick's start, the token re-issued then). After a hand-over the
    /// receiver visits: any robot, the holder itself included when a new round has just
    /// begun.
    fn visit_arrived(&self, action: Action) -> bool {
        let (expect, from) = match action {
            Action::None => return true,
            Action::Visit(r) => (Some(r), r),
            Action::HandOver(h) => (None, h),
        };
        self.members.is_gone(from)
            || self
                .this_tick
                .visited
                .as_ref()
                .is_some_and(|(r, _)| expect.is_none_or(|e| e == *r))
    }

    fn end_visit(&mut self, tick: u32) -> Result<(), ProtoError> {
        if let Some((robot, visit)) = self.this_tick.visited.take() {
            self.stop_resending();
            let env = decode(&visit.frame, self.wire.key.as_ref())?;
            self.custody.copy_version = (env.epoch, env.seq);
            self.model.apply_visit(
                robot,
                env.token,
                env.draws,
                &visit.claims,
                visit.evaluations,
                u128::from(visit.runtime_ns),
            )?;
        }
        self.begin_motion(tick)
    }

    fn begin_motion(&mut self, tick: u32) -> Result<(), ProtoError> {
        self.send_control(self.wire.keys.tick(), Message::Move { tick })?;
        let alive = self
            .model
            .world()
            .robots()
            .iter()
            .filter(|r| r.alive)
            .map(|r| r.id)
            .collect();
        self.enter(Phase::Motion { tick, alive });
        Ok(())
    }

    /// Every alive robot has stepped: their motions applied in robot order, the lost
    /// failed at the next tick's start, the tick ended and compared with the simulator's.
    fn end_lockstep_tick(&mut self, tick: u32, alive: Vec<RobotId>) -> Result<(), ProtoError> {
        let mut completed = Vec::new();
        for r in alive {
            let Some(m) = self.this_tick.moved.get(&r).copied() else {
                continue;
            };
            if !m.worked {
                continue;
            }
            self.model.apply_motion(r, &m.motion)?;
            if let Some(task) = m.motion.completed {
                self.count(task, r);
                completed.push(task);
            }
        }
        let wants: Vec<RobotId> = self
            .members
            .team()
            .iter()
            .copied()
            .filter(|r| {
                self.this_tick
                    .moved
                    .get(r)
                    .is_some_and(|m| m.motion.wants_heading)
            })
            .collect();
        self.this_tick.moved.clear();
        let (done, headings) = self.model.end_tick(&wants)?;
        self.compare(tick)?;
        // After the simulator's tick alongside: there too they fail at the next one.
        self.fail_the_lost()?;
        if done {
            return self.begin_ending();
        }
        self.start_lockstep_tick(completed, headings)
    }

    /// Robots lost without a planned failure (paused past their lease, cut off) fail at
    /// the next tick's start, here and in the simulator alongside.
    fn fail_the_lost(&mut self) -> Result<(), ProtoError> {
        for r in self.members.lost_not_failed() {
            self.model.fail_next_tick(r)?;
            if let Some(sim) = self.sim.as_mut() {
                sim.fail_next_tick(r)?;
            }
        }
        Ok(())
    }

    /// With the simulator alongside: the same tick there, and the first difference.
    fn compare(&mut self, t: u32) -> Result<(), ProtoError> {
        let Some(sim) = self.sim.as_mut() else {
            return Ok(());
        };
        sim.step()?;
        let net = self.model.world();
        for (k, (a, b)) in net.task_status().iter().zip(sim.task_status()).enumerate() {
            if a != b {
                let id = self.scenario.tasks[k].id;
                return Err(ProtoError::Differs(format!(
                    "tick {t}: task {id} is {a:?} in the network, {b:?} in the simulator"
                )));
            }
        }
        let (a, b) = (net.view().messages, sim.view().messages);
        if a != b {
            return Err(ProtoError::Differs(format!(
                "tick {t}: {a} messages in the network, {b} in the simulator"
            )));
        }
        if net.is_done() != sim.is_done() {
            return Err(ProtoError::Differs(format!(
                "tick {t}: the run has ended in one and not the other"
            )));
        }
        Ok(())
    }
}
