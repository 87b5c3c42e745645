//! The visit phase: at most one token visit a tick (more with
//! [`crate::Comm::hops_per_tick`]), while tasks are unallocated. The visit itself is
//! [`crate::visit`]'s, the one every robot makes; here the world's side of it: the holder's
//! seat (its state and the ledger), the observer told.

use frta_alloc::{Pick, RobotView, TaskView};
use frta_token::{Draws, MissionToken, RobotStatus};

use super::board::Board;
use super::decision::{TickProgress, Waiting};
use crate::ledger::Ledger;
use crate::observer::{Observer, PassEvent};
use crate::visit::{Claimant, TaskIds, Visitor};
use crate::{Job, RobotState, SimError, TaskStatus, World};

/// The visiting robot as the world keeps it: what it takes goes into its schedule and the
/// ledger.
pub(super) struct Seat<'w> {
    robot: &'w mut RobotState,
    /// Its index in the scenario.
    index: usize,
    tasks: &'w [TaskView],
    ids: &'w TaskIds,
    ledger: &'w mut Ledger,
    tick: u32,
}

impl Claimant for Seat<'_> {
    fn view(&self) -> RobotView<'_> {
        self.robot.view(self.tasks)
    }

    fn take(&mut self, pick: &Pick, reward: f64) -> Result<(), SimError> {
        let k = self.ids.index(pick.task)?;
        self.robot.take(Job {
            task: k,
            capability: reward,
            cost: pick.cost,
        });
        self.ledger.claim(k, self.index, reward, self.tick);
        Ok(())
    }
}

impl World<'_> {
    /// The visits of the tick from where `p` stands: at most
    /// [`crate::Comm::hops_per_tick`] hand-overs (or issues) and the visits they bring, while
    /// tasks are unallocated and the token can move. With `outside`, the next visit stops the
    /// tick, open, to wait for [`World::decide`]. Returns whether it stopped.
    pub(super) fn visits(
        &mut self,
        p: &mut TickProgress,
        outside: bool,
        observer: &mut dyn Observer,
    ) -> Result<bool, SimError> {
        while p.hops < self.config.comm.hops_per_tick {
            if self.board.token().num_unallocated() == 0 {
                break;
            }
            // The claims budget (none in the paper): a visit makes no picks beyond it.
            let left = self
                .tick_budget()
                .map(|b| (b as usize).saturating_sub(p.claimed.unwrap_or(0)));
            if left == Some(0) {
                break;
            }
            self.visitor.limit_picks(left);
            let sends = self.token_sends();
            let next = self.next_holder()?;
            self.count_token_bytes(sends)?;
            let Some((holder, received)) = next else {
                break;
            };
            p.hops += 1;
            let index = self.robot_index(holder)?;
            if outside {
                self.board.open(&self.tasks, holder)?;
                self.waiting = Some(Waiting {
                    progress: *p,
                    index,
                    received,
                });
                return Ok(true);
            }
            let allocator = self.allocator;
            let (mut seat, board, visitor, rng) = self.seat(index);
            let available = board.visit(visitor, allocator, seat.tasks, &mut seat, rng)?;
            *p.claimed.get_or_insert(0) += self.visited(holder, received, available, observer);
        }
        Ok(false)
    }

    /// The observer told of the visit just made; the number of tasks it claimed.
    pub(super) fn visited(
        &self,
        holder: frta_token::RobotId,
        received: bool,
        available: bool,
        observer: &mut dyn Observer,
    ) -> usize {
        let selection = self.visitor.selection();
        observer.on_pass(
            self.tick,
            &PassEvent {
                holder,
                selection,
                unavailable: !available,
                received,
            },
        );
        selection.len()
    }

    /// The seat of robot `index`, and beside it what a visit also needs: the board, the
    /// visitor, the allocation stream.
    pub(super) fn seat(
        &mut self,
        index: usize,
    ) -> (
        Seat<'_>,
        &mut Board,
        &mut Visitor,
        &mut rand_chacha::ChaCha8Rng,
    ) {
        let seat = Seat {
            robot: &mut self.robots[index],
            index,
            tasks: &self.tasks,
            ids: &self.ids,
            ledger: &mut self.ledger,
            tick: self.tick,
        };
        (
            seat,
            &mut self.board,
            &mut self.visitor,
            &mut self.streams.allocation,
        )
    }

    /// A visit made elsewhere (a robot process's): each of its claims, priced `reward`,
    /// taken by robot `index` as the world's own visit takes it.
    pub(crate) fn take_reported(
        &mut self,
        index: usize,
        pick: &Pick,
        reward: f64,
    ) -> Result<(), SimError> {
        self.seat(index).0.take(pick, reward)
    }

    /// `token`, seen on the wire, with what this world knows and a travelling token may
    /// not: the completions since it left, the robots failed since (Algorithm 2 without a
    /// re-issue: their holder is not among them).
    pub(crate) fn brought_up_to_date(
        &mut self,
        mut token: MissionToken,
    ) -> Result<MissionToken, SimError> {
        token.check_invariants()?;
        let own = self.board.token();
        if token.robots() != own.robots() || token.tasks() != own.tasks() {
            return Err(SimError::InvalidParameter {
                name: "token",
                reason: "a token of another mission (its robots or tasks differ)".into(),
            });
        }
        for (k, task) in self.tasks.iter().enumerate() {
            if matches!(self.ledger.status()[k], TaskStatus::Completed { .. })
                && token.claimant(task.id)?.is_some()
                && !token.is_completed(task.id)?
            {
                token.mark_completed(task.id)?;
            }
        }
        for r in self.robots.iter().filter(|r| !r.alive) {
            if token.status(r.id)? != RobotStatus::Failed && token.holder() != Some(r.id) {
                token.handle_failure(r.id, &mut self.streams.token)?;
            }
        }
        Ok(token)
    }

    /// A token seen on its way to a robot this world has already failed (a hand-over it had
    /// missed, so that it did not re-issue the token then): brought up to date, it becomes
    /// the token, and Algorithm 2 on its holder re-issues it. Returns whom it was re-issued
    /// to (`None`: its holder is alive after all, and it is only adopted).
    pub(crate) fn reissue_lost(
        &mut self,
        token: MissionToken,
        draws: &Draws,
    ) -> Result<Option<frta_token::RobotId>, SimError> {
        let token = self.brought_up_to_date(token)?;
        self.replace_token(token, draws);
        let Some(holder) = self.board.token().holder() else {
            return Ok(None);
        };
        if self.robots.iter().any(|r| r.id == holder && r.alive) {
            return Ok(None);
        }
        let report = self.board.handle_failure(holder, &mut self.streams.token)?;
        self.release_in_ledger(&report.released);
        Ok(report.reissued_to)
    }

    /// The token replaced by one from elsewhere, the streams that travel with it at `draws`.
    pub(crate) fn replace_token(&mut self, token: MissionToken, draws: &Draws) {
        self.board.replace(token);
        self.streams.token.set_word_pos(draws.token);
        self.streams.allocation.set_word_pos(draws.allocation);
    }

    /// The positions of the streams that travel with the token.
    pub(crate) fn draws(&self) -> Draws {
        Draws {
            token: self.streams.token.get_word_pos(),
            allocation: self.streams.allocation.get_word_pos(),
        }
    }
}
