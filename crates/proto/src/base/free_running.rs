//! Free-running: every node keeps its own clock; the base station's tick only paces its
//! own bookkeeping (failures, re-issues, the robots' reports applied).

use std::time::Duration;

use frta_token::wire::{Sender, decode};
use frta_token::{RobotId, TaskId};

use super::{BaseMachine, Phase, Timer};
use crate::ProtoError;
use crate::mission::Clock;
use crate::msg::{Message, Motion, MotionReport, VisitReport};

impl BaseMachine<'_> {
    /// The base station's tick `world.tick() + 1` begins at `at`: its faults, the robots
    /// lost meanwhile failed, the failures carried out.
    pub(super) fn start_free_tick(&mut self, at: Duration) -> Result<(), ProtoError> {
        let Clock::FreeRunning { tick_ms } = self.spec.clock else {
            return Ok(());
        };
        let tick = self.model.world().tick() + 1;
        self.inject(tick)?;
        for r in self.members.lost_not_failed() {
            self.model.fail_next_tick(r)?;
        }
        let start = self.model.begin_tick()?;
        if self.after_failures(tick, &start)?.1 {
            self.send_token()?;
        }
        let until = at + Duration::from_millis(tick_ms);
        self.phase = Phase::Running { tick, until };
        self.timers.set(Timer::Phase, until);
        Ok(())
    }

    /// The tick's time is up: the reports applied, the tick ended; the next begins from
    /// this one's deadline (a late tick is caught up).
    pub(super) fn end_free_tick(&mut self, at: Duration) -> Result<(), ProtoError> {
        let Clock::FreeRunning { tick_ms } = self.spec.clock else {
            return Ok(());
        };
        self.apply_reports();
        let (done, _) = self.model.end_tick(&[])?;
        if done {
            return self.begin_ending();
        }
        let tick = Duration::from_millis(tick_ms);
        let limit = tick * (self.scenario.mission_ticks + 2) + Duration::from_secs(30);
        let started = self.started.unwrap_or_default();
        if self.now.saturating_sub(started) > limit {
            return Err(ProtoError::Timeout {
                what: "the free-running mission to end".into(),
                ms: limit.as_millis() as u64,
            });
        }
        self.start_free_tick(at)
    }

    /// The free-running robots' reports: visits (claims, the token adopted if newer),
    /// completions (counted when the reporter holds the claim), bodies.
    fn apply_reports(&mut self) {
        for (robot, m) in std::mem::take(&mut self.this_tick.reports) {
            let Message::Report {
                completed,
                motion,
                visit,
                claims,
                stats,
                ..
            } = m
            else {
                continue;
            };
            self.take_stats(robot, stats);
            if let Some(v) = visit
                && self.apply_free_visit(robot, &v).is_err()
            {
                self.refused("visit");
            }
            for c in &claims {
                if self.model.record_claim(robot, c).is_err() {
                    self.refused("claim");
                }
            }
            if self.apply_free_motion(robot, completed, &motion).is_err() {
                self.refused("report");
            }
        }
    }

    /// A free-running robot's completions (counted when it holds the claim) and body.
    fn apply_free_motion(
        &mut self,
        robot: RobotId,
        completed: Vec<TaskId>,
        motion: &MotionReport,
    ) -> Result<(), ProtoError> {
        for task in completed {
            if self.tally.counts.contains_key(&task) {
                // Counted from an earlier report (reports repeat every completion).
                continue;
            }
            if self.broken.count_failed_completion && self.is_failed(robot) {
                self.count(task, robot);
                continue;
            }
            let token = self.model.world().token();
            let holds = token.claimant(task).ok().flatten() == Some(robot)
                && !token.is_completed(task).unwrap_or(true);
            if !holds {
                self.refused("completion");
                continue;
            }
            self.model
                .apply_motion(robot, &motion_of(motion, Some(task)))?;
            self.count(task, robot);
        }
        self.model.apply_motion(robot, &motion_of(motion, None))?;
        Ok(())
    }

    fn apply_free_visit(&mut self, robot: RobotId, v: &VisitReport) -> Result<(), ProtoError> {
        let env = decode(&v.frame, self.wire.key.as_ref())?;
        if env.mission != self.wire.mission || env.sender != Sender::Robot(robot) {
            return Err(ProtoError::Protocol("a visit in another's name".into()));
        }
        let at = (env.epoch, env.seq);
        let keep = (at < self.custody.copy_version)
            .then(|| (self.model.world().token().clone(), self.model.draws()));
        self.model.apply_visit(
            robot,
            env.token,
            env.draws,
            &v.claims,
            v.evaluations,
            u128::from(v.runtime_ns),
        )?;
        match keep {
            // An older visit: its claims recorded, the newer copy kept.
            Some((token, d)) => self.model.observe_token(token, d)?,
            None => self.custody.copy_version = at,
        }
        Ok(())
    }
}

fn motion_of(m: &MotionReport, completed: Option<TaskId>) -> Motion {
    Motion {
        completed,
        ..m.motion
    }
}
