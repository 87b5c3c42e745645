//! Who visits this tick: the holder whose visit is pending, or the robot the token is issued
//! or handed over to (Algorithm 1; over an imperfect radio, [`super::radio`]).

use frta_token::{MissionToken, RobotId};

use crate::{SimError, World};

/// What the token does in a tick's visit phase, before any draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Next {
    /// Nothing: no task unallocated, or no robot left to visit.
    Nothing,
    /// The holder visits: its visit is pending (the token was issued or re-issued to it).
    Visit(RobotId),
    /// Nobody holds the token: the base station issues it to a robot it draws.
    Issue,
    /// The holder hands the token over to a robot it draws.
    HandOver(RobotId),
}

/// The token's next move.
pub(crate) fn next(token: &MissionToken) -> Next {
    if token.num_unallocated() == 0 {
        return Next::Nothing;
    }
    match token.holder() {
        Some(h) if !token.visit_done() => Next::Visit(h),
        _ if token.unvisited().len() == 0 => Next::Nothing,
        None => Next::Issue,
        Some(h) => Next::HandOver(h),
    }
}

impl World<'_> {
    /// Who visits, and whether the token was passed to it for the visit (issued or handed
    /// over to a random unvisited robot), on the paper's radio or the run's.
    pub(super) fn next_holder(&mut self) -> Result<Option<(RobotId, bool)>, SimError> {
        if !self.config.comm.is_perfect() {
            return self.next_holder_by_radio();
        }
        let rng = &mut self.streams.token;
        let token = self.board.token_keeping_tasks();
        Ok(match next(token) {
            Next::Nothing => None,
            Next::Visit(h) => Some((h, false)),
            Next::Issue => Some((token.issue_random(rng)?, true)),
            Next::HandOver(_) => Some((token.hand_over_random(rng)?, true)),
        })
    }

    /// The base station issues the token to a robot it draws from the token stream.
    pub(crate) fn issue_random(&mut self) -> Result<RobotId, SimError> {
        let token = self.board.token_keeping_tasks();
        Ok(token.issue_random(&mut self.streams.token)?)
    }

    /// The token's next move, as [`next`] tells it.
    pub(crate) fn next_move(&self) -> Next {
        next(self.board.token())
    }
}
