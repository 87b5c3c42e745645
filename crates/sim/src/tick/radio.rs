//! The token's hand-overs over an imperfect radio ([`crate::Comm`]): range-limited choice of
//! the receiver, lost transmissions and retries, latency, skipped receivers.

use frta_alloc::Point;
use frta_token::RobotId;

use super::handover::Next;
use crate::grid::Grid;
use crate::{SimError, World};

/// The radio's state during a run, and its counts (each kept here only).
#[derive(Debug, Clone, Default)]
pub(super) struct Radio {
    /// The tick at which the token in flight reaches its receiver.
    in_flight_until: Option<u32>,
    /// The holder waits (no receiver in range, or a receiver given up) until this tick.
    stalled_until: u32,
    /// Receivers given up this round, and the round.
    skipped: Vec<RobotId>,
    skip_round: u64,
    /// Transmissions that did not bring the token to a new holder (lost sends, copies).
    pub(super) extra: u64,
    /// Sends after the first to one receiver.
    pub(super) retransmissions: u64,
    /// The bytes of the token's transmissions, when counted.
    pub(super) bytes: u64,
    /// Ticks with the token in flight / the holder stalled.
    pub(super) ticks_in_flight: u64,
    pub(super) ticks_stalled: u64,
    last_in_flight: u32,
    last_stalled: u32,
    grid: Grid,
    grid_tick: u32,
    positions: Vec<Point>,
}

impl Radio {
    fn in_flight_tick(&mut self, tick: u32) {
        if self.last_in_flight != tick {
            self.last_in_flight = tick;
            self.ticks_in_flight += 1;
        }
    }

    fn stalled_tick(&mut self, tick: u32) {
        if self.last_stalled != tick {
            self.last_stalled = tick;
            self.ticks_stalled += 1;
        }
    }

    /// The token's holder failed: a re-issue reaches its new holder at once.
    pub(super) fn holder_failed(&mut self) {
        self.in_flight_until = None;
        self.stalled_until = 0;
    }
}

impl World<'_> {
    /// The token's transmissions so far: issues, hand-overs, re-issues, and the radio's
    /// extra sends.
    pub(super) fn token_sends(&self) -> u64 {
        self.board.token().messages() + self.radio.extra
    }

    /// With [`crate::SimConfig::count_bytes`], the bytes of the token's transmissions since
    /// `before` ([`token_sends`](Self::token_sends) then): each the frame of a hop of the
    /// token as it now is, authenticated.
    pub(super) fn count_token_bytes(&mut self, before: u64) -> Result<(), SimError> {
        let sends = self.token_sends().saturating_sub(before);
        if !self.config.count_bytes || sends == 0 {
            return Ok(());
        }
        let token = self.board.token();
        let sender = match token.holder() {
            Some(h) => frta_token::wire::Sender::Robot(h),
            None => frta_token::wire::Sender::BaseStation,
        };
        let len = frta_token::wire::token_frame_len(
            frta_token::wire::MissionId([0; 16]),
            (0, token.messages()),
            sender,
            token,
            self.draws(),
            true,
        )
        .map_err(|e| SimError::InvalidParameter {
            name: "token",
            reason: e.to_string(),
        })?;
        self.radio.bytes += sends * len as u64;
        Ok(())
    }

    /// [`next_holder`](Self::next_holder) over the run's radio.
    pub(super) fn next_holder_by_radio(&mut self) -> Result<Option<(RobotId, bool)>, SimError> {
        if let Some(t) = self.radio.in_flight_until {
            if t > self.tick {
                self.radio.in_flight_tick(self.tick);
                return Ok(None);
            }
            self.radio.in_flight_until = None;
            if let Some(h) = self.board.token().holder()
                && !self.board.token().visit_done()
            {
                return Ok(Some((h, true)));
            }
        }
        match super::handover::next(self.board.token()) {
            Next::Nothing => return Ok(None),
            Next::Visit(h) => return Ok(Some((h, false))),
            Next::Issue | Next::HandOver(_) => {}
        }
        if self.radio.stalled_until > self.tick {
            self.radio.stalled_tick(self.tick);
            return Ok(None);
        }
        if self.board.token().rounds() != self.radio.skip_round {
            self.radio.skip_round = self.board.token().rounds();
            self.radio.skipped.clear();
        }
        let eligible = self.receivers_in_range();
        if eligible.is_empty() {
            // Nobody to reach: wait for robots to move (or give the skipped another try).
            self.radio.skipped.clear();
            self.radio.stalled_tick(self.tick);
            return Ok(None);
        }
        let (pick, hops) =
            eligible[frta_rng::uniform_index(eligible.len(), &mut self.streams.token)];
        let delay = match self.relayed_send(hops) {
            Ok(delay) => delay,
            Err(gave_up_after) => {
                // The first send, too, brought nobody the token.
                self.radio.extra += 1;
                self.radio.skipped.push(pick);
                self.radio.stalled_until = self.tick + gave_up_after;
                self.radio.stalled_tick(self.tick);
                return Ok(None);
            }
        };
        if self.board.token().holder().is_some() {
            self.board.token_keeping_tasks().hand_over(pick)?;
        } else {
            self.board.token_keeping_tasks().issue(pick)?;
        }
        if delay > 0 {
            self.radio.in_flight_until = Some(self.tick + delay);
            self.radio.in_flight_tick(self.tick);
            return Ok(None);
        }
        Ok(Some((pick, true)))
    }

    /// The token sent over `hops` hops (1: directly), each hop one send with its own
    /// acknowledgements and retries; the counts added. The ticks after which the receiver
    /// holds it, or (`Err`) the ticks the sender spent on a hop that never delivered it.
    fn relayed_send(&mut self, hops: u32) -> Result<u32, u32> {
        let mut delay = 0;
        for hop in 0..hops {
            let sent = self.config.comm.send(&mut self.streams.comm);
            // Every hop after the first is a transmission the hand-over adds.
            self.radio.extra += sent.extra + u64::from(hop > 0);
            self.radio.retransmissions += sent.retransmissions;
            delay += sent.delay.ok_or(sent.gave_up_after)?;
        }
        Ok(delay)
    }

    /// The unvisited robots the sender reaches, with the hops it takes (1: directly; through
    /// robots in range up to [`crate::Comm::relay_hops`] when nobody is in reach), less those
    /// skipped this round, in robot order.
    fn receivers_in_range(&mut self) -> Vec<(RobotId, u32)> {
        let direct = self.direct_receivers();
        let relay = self.config.comm.relay_hops;
        if !direct.is_empty() || relay < 2 || self.config.comm.range.is_none() {
            return direct.into_iter().map(|id| (id, 1)).collect();
        }
        let Some(holder) = self.board.token().holder() else {
            return Vec::new();
        };
        self.relayed_receivers(holder, relay)
    }

    /// The unvisited robots (not skipped) `holder` reaches through alive robots within range,
    /// in at most `max_hops` hops (breadth first, so each with its fewest), in robot order.
    fn relayed_receivers(&mut self, holder: RobotId, max_hops: u32) -> Vec<(RobotId, u32)> {
        let Some(range) = self.config.comm.range else {
            return Vec::new();
        };
        let Some(start) = self.robots.iter().position(|r| r.id == holder) else {
            return Vec::new();
        };
        let unvisited: std::collections::BTreeSet<RobotId> =
            self.board.token().unvisited().collect();
        let mut hops: Vec<Option<u32>> = vec![None; self.robots.len()];
        hops[start] = Some(0);
        let mut frontier = vec![start];
        let mut found = Vec::new();
        for depth in 1..=max_hops {
            let mut next = Vec::new();
            for &f in &frontier {
                let from = Point::from(self.robots[f].position);
                self.radio
                    .grid
                    .within(&self.radio.positions, from, range, |i| next.push(i));
            }
            next.sort_unstable();
            next.dedup();
            next.retain(|&i| hops[i].is_none() && self.robots[i].alive);
            for &i in &next {
                hops[i] = Some(depth);
                let id = self.robots[i].id;
                if unvisited.contains(&id) && !self.radio.skipped.contains(&id) {
                    found.push((i, depth));
                }
            }
            if next.is_empty() {
                break;
            }
            frontier = next;
        }
        found.sort_unstable();
        found
            .into_iter()
            .map(|(i, d)| (self.robots[i].id, d))
            .collect()
    }

    /// The unvisited robots the sender reaches (the holder, or the base station at the world's
    /// centre when nobody holds the token), less those skipped this round, in robot order.
    fn direct_receivers(&mut self) -> Vec<RobotId> {
        let comm = self.config.comm;
        let holder = self.board.token().holder();
        let (from, range) = match holder.and_then(|h| self.robots.iter().find(|r| r.id == h)) {
            Some(r) => (Point::from(r.position), comm.range),
            None => (self.base_position(), comm.base_range),
        };
        let unvisited: std::collections::BTreeSet<RobotId> =
            self.board.token().unvisited().collect();
        let ok =
            |id: RobotId, skipped: &[RobotId]| unvisited.contains(&id) && !skipped.contains(&id);
        let Some(range) = range else {
            return self
                .robots
                .iter()
                .map(|r| r.id)
                .filter(|id| ok(*id, &self.radio.skipped))
                .collect();
        };
        if self.radio.grid_tick != self.tick || self.radio.positions.len() != self.robots.len() {
            self.radio.positions.clear();
            self.radio
                .positions
                .extend(self.robots.iter().map(|r| Point::from(r.position)));
            let w = self.scenario.world;
            self.radio
                .grid
                .build(&self.radio.positions, w.width, w.height, range);
            self.radio.grid_tick = self.tick;
        }
        let mut found = Vec::new();
        self.radio
            .grid
            .within(&self.radio.positions, from, range, |i| found.push(i));
        found.sort_unstable();
        found
            .into_iter()
            .map(|i| self.robots[i].id)
            .filter(|id| ok(*id, &self.radio.skipped))
            .collect()
    }
}
