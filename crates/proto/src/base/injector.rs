//! The fault injector's state beside the machine: the mission's faults struck as real
//! signals (kills, pauses, `holder` strikes). The machine asks it what to strike when a tick
//! begins and when a robot acknowledges a token; it holds the signals until a driver takes
//! them ([`super::BaseMachine::poll_signal`]).

use std::collections::{BTreeMap, VecDeque};
use std::time::Duration;

use frta_token::RobotId;

use super::{BaseMachine, Membership, STRIKE_GRACE_MS, Signal, Timer};
use crate::ProtoError;
use crate::mission::{Clock, Fault, Target};

/// The fault injector's state: the faults of the mission struck as real signals (kills,
/// pauses, `holder` strikes), and when the last one struck (for the recovery time).
#[derive(Clone, Default)]
pub(super) struct Injector {
    pub(super) fault_at: Option<Duration>,
    /// Free-running: a `holder` kill whose tick has come, to strike the next robot that
    /// acknowledges a token (it holds it then: the base station's own view of the holder lags
    /// the hand-overs), or, when none does by its timer (the token at rest), the holder the
    /// base station then sees.
    pub(super) holder_kill_armed: bool,
    /// The highest sequence number acknowledged.
    pub(super) acked_seq: u64,
    /// `holder` kills under way: each robot stopped when it acknowledged its sequence
    /// number, killed unless it turns out to have passed the token on before it stopped.
    pub(super) strikes: BTreeMap<RobotId, u64>,
    pub(super) signals: VecDeque<Signal>,
}

impl BaseMachine<'_> {
    /// The robot a fault's target names now.
    pub(super) fn resolve(&self, target: Target) -> Option<RobotId> {
        match target {
            Target::Robot(r) => Some(r),
            Target::Holder => self.model.world().token().holder(),
            Target::Base | Target::Station(_) => None,
        }
    }

    /// The mission's faults of tick `t`: kills become failures at this tick's start (the
    /// simulator's scheduled failures, when it runs alongside); pauses are signalled now.
    /// Free-running, a kill of the `holder` strikes the first robot that acknowledges a token
    /// at or after the tick.
    pub(super) fn inject(&mut self, t: u32) -> Result<(), ProtoError> {
        let faults: Vec<Fault> = self
            .spec
            .faults
            .iter()
            .copied()
            .filter(|f| f.tick() == t)
            .collect();
        for f in faults {
            // A station's fault is its process signalled (`None`: whichever leads).
            let station = match f.target() {
                Target::Base => Some(None),
                Target::Station(k) => Some(Some(k)),
                Target::Robot(_) | Target::Holder => None,
            };
            if let Some(k) = station {
                self.injector.signals.push_back(match f {
                    Fault::Kill { .. } => Signal::KillStation(k),
                    Fault::Pause { ms, .. } => Signal::PauseStation(k, ms),
                });
                continue;
            }
            match (f, self.spec.clock) {
                (
                    Fault::Kill {
                        target: Target::Holder,
                        ..
                    },
                    Clock::FreeRunning { tick_ms },
                ) => {
                    let wait = Duration::from_millis(self.spec.ack_timeout_ms + 2 * tick_ms);
                    self.injector.holder_kill_armed = true;
                    self.timers.set(Timer::HolderKill, self.now + wait);
                }
                (Fault::Kill { target, .. }, clock) => {
                    let Some(r) = self.resolve(target).filter(|&r| !self.is_failed(r)) else {
                        continue;
                    };
                    match clock {
                        Clock::Lockstep => {
                            self.model.fail_next_tick(r)?;
                            if let Some(sim) = self.sim.as_mut() {
                                sim.fail_next_tick(r)?;
                            }
                        }
                        Clock::FreeRunning { .. } => self.kill(r),
                    }
                }
                (Fault::Pause { target, ms, .. }, _) => {
                    let Some(r) = self.resolve(target).filter(|&r| !self.is_failed(r)) else {
                        continue;
                    };
                    self.injector.signals.push_back(Signal::Stop(r));
                    self.members.signalled(r, self.now);
                    self.members.paused(r);
                    self.injector.fault_at.get_or_insert(self.now);
                    self.timers
                        .set(Timer::Resume(r), self.now + Duration::from_millis(ms));
                }
            }
        }
        Ok(())
    }

    /// An acknowledgement of `seq` by `robot`: with a `holder` kill armed, the robot that
    /// has just taken the newest token is struck.
    pub(super) fn strike_if_holder(&mut self, robot: RobotId, seq: u64) {
        let newest = seq > self.injector.acked_seq;
        self.injector.acked_seq = self.injector.acked_seq.max(seq);
        if newest
            && self.injector.holder_kill_armed
            && self.members.get(robot) != Some(Membership::Failed)
        {
            // This robot has just taken the newest token: it is the holder now (an
            // acknowledgement of a resend says nothing of who holds the token now). It is
            // stopped first: a kill takes a few ms to land, time enough to pass the token on.
            self.injector.holder_kill_armed = false;
            self.timers.clear(Timer::HolderKill);
            self.injector.signals.push_back(Signal::Stop(robot));
            self.injector.strikes.insert(robot, seq);
            self.timers.set(
                Timer::Strike(robot),
                self.now + Duration::from_millis(STRIKE_GRACE_MS),
            );
        }
    }

    /// The robot stopped as the holder: if it sent a newer envelope than the one it
    /// acknowledged, it had passed the token on before it stopped; it is let go and the next
    /// robot to take the token is struck. If not, it holds the token: it is killed.
    pub(super) fn strike_holder(&mut self, r: RobotId) {
        let Some(seq) = self.injector.strikes.remove(&r) else {
            return;
        };
        if self.custody.sent_by.get(&r).is_some_and(|&sent| sent > seq) {
            self.injector.signals.push_back(Signal::Continue(r));
            self.injector.holder_kill_armed = true;
            let wait = self.spec.ack_timeout_ms + 2 * self.tick_ms();
            self.timers
                .set(Timer::HolderKill, self.now + Duration::from_millis(wait));
        } else {
            // Killed whatever it was signalled before: a process stopped here is not left so.
            self.injector.signals.push_back(Signal::Kill(r));
            self.members.signalled(r, self.now);
            self.injector.fault_at.get_or_insert(self.now);
        }
    }

    pub(super) fn holder_kill_fallback(&mut self) {
        if !std::mem::take(&mut self.injector.holder_kill_armed) {
            return;
        }
        if let Some(r) = self.resolve(Target::Holder).filter(|&r| !self.is_failed(r)) {
            self.kill(r);
        }
    }

    pub(super) fn kill(&mut self, r: RobotId) {
        if self.members.get(r) != Some(Membership::Lost) && !self.members.was_signalled(r) {
            self.injector.signals.push_back(Signal::Kill(r));
            self.members.signalled(r, self.now);
            self.injector.fault_at.get_or_insert(self.now);
        }
    }
}
