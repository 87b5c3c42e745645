//! A robot's decisions, apart from any transport: its visit (the allocator on its own view
//! over the token's unallocated tasks), the choice of the next holder, and the base
//! station's news applied to the token it holds.

use std::sync::Arc;
use std::time::Instant;

use frta_alloc::{Allocator, CostModel, Selection, TaskView, Workspace};
use frta_sim::reward::RewardMeter;
use frta_sim::rng::{Stream, stream};
use frta_sim::{Job, SimConfig};
use frta_token::wire::Draws;
use frta_token::{MissionToken, RobotId, RobotStatus, TaskId};
use rand_chacha::ChaCha8Rng;

use crate::NetError;
use crate::body::Body;
use crate::msg::Claim;

/// The token a robot holds, with where its envelope stands.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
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

/// A robot's decision making: its body, its allocator, the mission's tasks.
pub struct Brain<B: Body> {
    id: RobotId,
    body: B,
    allocator: Box<dyn Allocator>,
    cost: CostModel,
    reward: RewardMeter,
    rewards: Vec<f64>,
    tasks: Arc<[TaskView]>,
    /// `(task id, index)` sorted by id.
    by_id: Vec<(u32, usize)>,
    token_rng: ChaCha8Rng,
    alloc_rng: ChaCha8Rng,
    ws: Workspace,
    selection: Selection,
    candidates: Vec<TaskView>,
}

impl<B: Body> std::fmt::Debug for Brain<B> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Brain")
            .field("id", &self.id)
            .field("allocator", &self.allocator.name())
            .finish_non_exhaustive()
    }
}

impl<B: Body> Brain<B> {
    /// The brain of robot `id` with `body`, deciding with `allocator` under `config`'s cost
    /// model and pricing its claims on its reward reading, over the mission's `tasks`; the
    /// streams that travel with the token are those of `run_seed`.
    #[must_use]
    pub fn new(
        id: RobotId,
        body: B,
        allocator: Box<dyn Allocator>,
        config: &SimConfig,
        tasks: Arc<[TaskView]>,
        run_seed: u64,
    ) -> Self {
        let mut by_id: Vec<(u32, usize)> =
            tasks.iter().enumerate().map(|(k, t)| (t.id.0, k)).collect();
        by_id.sort_unstable();
        Brain {
            id,
            body,
            allocator,
            cost: config.cost,
            reward: RewardMeter::new(config.reward),
            rewards: Vec::new(),
            tasks,
            by_id,
            token_rng: stream(run_seed, Stream::Token),
            alloc_rng: stream(run_seed, Stream::Allocation),
            ws: Workspace::default(),
            selection: Selection::new(),
            candidates: Vec::new(),
        }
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

    /// The visit of the robot that holds `held` with its visit open (Algorithm 1 lines
    /// 5-19): its allocator over the unallocated tasks, in token order, from its own view;
    /// the picks claimed in the token and taken by the body; the visit finished, the robot
    /// marked unavailable when it can afford nothing more.
    ///
    /// # Errors
    /// [`NetError::Token`] unless this robot holds the token with its visit open;
    /// [`NetError::Alloc`] if the allocator fails.
    pub fn visit(&mut self, held: &mut Held) -> Result<Visit, NetError> {
        let token = &mut held.token;
        if token.holder() != Some(self.id) || token.visit_done() {
            return Err(NetError::Protocol(format!(
                "{} asked to visit a token it does not hold with its visit open",
                self.id
            )));
        }
        self.candidates.clear();
        for t in token.unallocated() {
            let k = self.index_of(t)?;
            self.candidates.push(self.tasks[k]);
        }
        self.alloc_rng.set_word_pos(held.draws.allocation);
        let before = self.ws.evaluations();
        let started = Instant::now();
        self.allocator.select_into(
            &self.body.view(),
            &self.candidates,
            &mut self.alloc_rng,
            &mut self.ws,
            &mut self.selection,
        )?;
        let runtime_ns = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        held.draws.allocation = self.alloc_rng.get_word_pos();
        let ids: Vec<TaskId> = self.selection.tasks().collect();
        token.claim_all(self.id, &ids)?;
        self.reward.rewards(
            &self.cost,
            &self.body.view(),
            &self.candidates,
            &self.selection,
            &mut self.rewards,
        )?;
        let mut claims = Vec::with_capacity(ids.len());
        for (pick, &reward) in self.selection.picks.iter().zip(&self.rewards) {
            let k = self.index_of(pick.task)?;
            self.body.take(Job {
                task: k,
                capability: reward,
                cost: pick.cost,
            });
            claims.push(Claim {
                task: pick.task,
                capability: reward,
                cost: pick.cost,
            });
        }
        let sel = &self.selection;
        self.candidates.retain(|c| !sel.contains(c.id));
        let available = self
            .cost
            .any_affordable(&self.body.view(), &self.candidates);
        token.finish_visit(self.id, available)?;
        Ok(Visit {
            claims,
            evaluations: self.ws.evaluations() - before,
            runtime_ns,
        })
    }

    /// Algorithm 1's hand-over: the next holder drawn uniformly from the unvisited robots
    /// with the token stream at the envelope's position; the token now names it.
    ///
    /// # Errors
    /// [`NetError::Token`] if no robot is left to visit.
    pub fn hand_over(&mut self, held: &mut Held) -> Result<RobotId, NetError> {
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
    /// [`NetError::Token`] for a task or robot the token does not know.
    pub fn record(
        &mut self,
        held: &mut Held,
        completed: &[TaskId],
        failed: &[RobotId],
    ) -> Result<(), NetError> {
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

    fn index_of(&self, t: TaskId) -> Result<usize, NetError> {
        self.by_id
            .binary_search_by_key(&t.0, |e| e.0)
            .map(|i| self.by_id[i].1)
            .map_err(|_| NetError::Protocol(format!("{t} is not a task of the mission")))
    }
}
