//! A robot's decisions, apart from any transport: its visit (the allocator on its own view
//! over the token's unallocated tasks), the choice of the next holder, and the base
//! station's news applied to the token it holds.

use std::sync::Arc;

use frta_alloc::{Allocator, Pick, RobotView, TaskView};
use frta_sim::rng::{Stream, stream};
use frta_sim::visit::{Candidates, Claimant, TaskIds, Visitor};
use frta_sim::{Job, SimConfig, SimError, WorldSize};
use frta_token::wire::Draws;
use frta_token::{MissionToken, RobotId, RobotStatus, TaskId};
use rand_chacha::ChaCha8Rng;

use crate::ProtoError;
use crate::body::Body;
use crate::msg::Claim;

/// The token a robot holds, with where its envelope stands.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldToken {
    /// The token.
    pub token: MissionToken,
    /// The epoch of the envelope it came in.
    pub epoch: u32,
    /// Its sequence number.
    pub seq: u64,
    /// The streams' positions.
    pub draws: Draws,
}

/// What a visit did.
#[derive(Debug, Clone, PartialEq)]
pub struct Visit {
    /// The claims, in execution order.
    pub claims: Vec<Claim>,
    /// Allocator evaluations.
    pub evaluations: u64,
    /// Wall time inside the allocator, ns.
    pub runtime_ns: u64,
}

/// A robot's decision making: its body, its allocator, the mission's tasks. A clone
/// shares the allocator (allocators decide from what they are given, `&self`).
#[derive(Clone)]
pub struct Brain<B: Body> {
    id: RobotId,
    body: B,
    allocator: Arc<dyn Allocator>,
    tasks: Arc<[TaskView]>,
    ids: TaskIds,
    token_rng: ChaCha8Rng,
    alloc_rng: ChaCha8Rng,
    /// The simulator's visit, and the candidates it keeps (rebuilt for every token received).
    visitor: Visitor,
    candidates: Candidates,
}

impl<B: Body> std::fmt::Debug for Brain<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Brain")
            .field("id", &self.id)
            .field("allocator", &self.allocator.name())
            .finish_non_exhaustive()
    }
}

/// The body as the shared visit sees it: what it takes, it takes by scenario index.
struct Taker<'b, B: Body> {
    body: &'b mut B,
    ids: &'b TaskIds,
}

impl<B: Body> Claimant for Taker<'_, B> {
    fn view(&self) -> RobotView<'_> {
        self.body.view()
    }

    fn take(&mut self, pick: &Pick, reward: f64) -> Result<(), SimError> {
        let task = self.ids.index(pick.task)?;
        self.body.take(Job {
            task,
            capability: reward,
            cost: pick.cost,
        });
        Ok(())
    }
}

impl<B: Body> Brain<B> {
    /// The brain of robot `id` with `body`, deciding with `allocator` under `config` (its
    /// cost model, reward reading and task index) over the mission's `tasks` (by scenario
    /// index; the token holds them in this order) in a world of `world`'s size; the streams
    /// that travel with the token are those of `run_seed`.
    ///
    /// # Errors
    /// [`ProtoError::Sim`] for a world the task index refuses.
    pub fn new(
        id: RobotId,
        body: B,
        allocator: Box<dyn Allocator>,
        config: &SimConfig,
        world: WorldSize,
        tasks: Arc<[TaskView]>,
        run_seed: u64,
    ) -> Result<Self, ProtoError> {
        let mut visitor = Visitor::new(config);
        visitor.reserve(tasks.len());
        Ok(Brain {
            id,
            body,
            ids: TaskIds::new(&tasks),
            allocator: Arc::from(allocator),
            candidates: Candidates::new(config, world, (0..tasks.len()).collect())?,
            tasks,
            token_rng: stream(run_seed, Stream::Token),
            alloc_rng: stream(run_seed, Stream::Allocation),
            visitor,
        })
    }

    /// The robot's id.
    #[must_use]
    pub fn id(&self) -> RobotId {
        self.id
    }

    /// The body.
    pub fn body(&mut self) -> &mut B {
        &mut self.body
    }

    /// The body, to look at.
    #[must_use]
    pub fn body_ref(&self) -> &B {
        &self.body
    }

    /// The visit of the robot that holds `held` with its visit open (Algorithm 1 lines
    /// 5-19), the simulator's own ([`frta_sim::visit`]): its allocator over the unallocated
    /// tasks, in token order, from its own view; the picks claimed in the token and taken by
    /// the body; the visit finished, the robot marked unavailable when it can afford nothing
    /// more.
    ///
    /// # Errors
    /// [`ProtoError::Protocol`] unless this robot holds the token with its visit open, or for
    /// a token whose tasks are not the mission's; [`ProtoError::Token`] for picks the token
    /// refuses; [`ProtoError::Alloc`] if the allocator fails.
    pub fn visit(&mut self, held: &mut HeldToken) -> Result<Visit, ProtoError> {
        let token = &mut held.token;
        // The token came from elsewhere: its unallocated tasks are read afresh.
        self.candidates.invalidate();
        self.alloc_rng.set_word_pos(held.draws.allocation);
        let (before, spent) = (self.visitor.evaluations(), self.visitor.runtime_ns());
        let mut taker = Taker {
            body: &mut self.body,
            ids: &self.ids,
        };
        self.visitor
            .visit(
                self.allocator.as_ref(),
                token,
                &mut self.candidates,
                &self.tasks,
                &mut taker,
                &mut self.alloc_rng,
            )
            .map_err(|e| match e {
                SimError::Token(e) => ProtoError::Token(e),
                SimError::Alloc(e) => ProtoError::Alloc(e),
                SimError::InvalidParameter { reason, .. } => ProtoError::Protocol(reason),
                e => ProtoError::Sim(e),
            })?;
        held.draws.allocation = self.alloc_rng.get_word_pos();
        let claims = self
            .visitor
            .selection()
            .picks
            .iter()
            .zip(self.visitor.rewards())
            .map(|(pick, &reward)| Claim {
                task: pick.task,
                capability: reward,
                cost: pick.cost,
            })
            .collect();
        let runtime = self.visitor.runtime_ns() - spent;
        Ok(Visit {
            claims,
            evaluations: self.visitor.evaluations() - before,
            runtime_ns: u64::try_from(runtime).unwrap_or(u64::MAX),
        })
    }

    /// Algorithm 1's hand-over: the next holder drawn uniformly from the unvisited robots
    /// with the token stream at the envelope's position; the token now names it.
    ///
    /// # Errors
    /// [`ProtoError::Token`] if no robot is left to visit.
    pub fn hand_over(&mut self, held: &mut HeldToken) -> Result<RobotId, ProtoError> {
        self.token_rng.set_word_pos(held.draws.token);
        let next = held.token.hand_over_random(&mut self.token_rng)?;
        held.draws.token = self.token_rng.get_word_pos();
        Ok(next)
    }

    /// The base station's news applied to the token this robot holds: `completed` tasks
    /// marked, `failed` robots handled by Algorithm 2 (their tasks released, the round
    /// reset). The holder is never among the failed (it would not be told).
    ///
    /// # Errors
    /// [`ProtoError::Token`] for a task or robot the token does not know.
    pub fn record(
        &mut self,
        held: &mut HeldToken,
        completed: &[TaskId],
        failed: &[RobotId],
    ) -> Result<(), ProtoError> {
        let token = &mut held.token;
        for &t in completed {
            if token.claimant(t)?.is_some() && !token.is_completed(t)? {
                token.mark_completed(t)?;
            }
        }
        for &f in failed {
            if f != self.id && token.status(f)? != RobotStatus::Failed {
                self.token_rng.set_word_pos(held.draws.token);
                token.handle_failure(f, &mut self.token_rng)?;
                held.draws.token = self.token_rng.get_word_pos();
            }
        }
        Ok(())
    }
}
