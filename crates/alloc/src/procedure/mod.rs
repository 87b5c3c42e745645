//! The token-visit procedure behind every named allocator.
//!
//! # Randomness
//!
//! Each visit takes exactly one `u64` from the caller's RNG: the *visit key*. Every other
//! random value is a hash of `(visit key, evaluation round, task id, purpose)` (splitmix64):
//! the tie-break rank that stands for the shuffle before the stable sort, and the accept draw
//! `u ∈ [0, 1)` of each task walked. A task's values therefore do not depend on which other
//! tasks were looked at, which is what makes pruning exact: a task the robot cannot afford is
//! never evaluated, and skipping it changes nothing else (spec, conventions: counter-based
//! draws, one contract for every allocator).

use frta_threshold::Stimulus;
use frta_token::TaskId;
use rand_core::Rng;

use crate::config::{Acceptance, CostBasis, Evaluation, Order, StimulusSource, ValidConfig};
use crate::{AllocError, Pick, Point, RobotView, Selection, TaskView, Workspace, validate_views};

use frta_rng::{splitmix64, unit_from_bits};

mod indexed;

const RANK: u64 = 1;
const DRAW: u64 = 2;

/// The per-visit keyed random values.
#[derive(Debug, Clone, Copy)]
struct Keyed(u64);

impl Keyed {
    #[inline]
    fn value(self, round: u32, task: TaskId, purpose: u64) -> u64 {
        splitmix64(
            self.0 ^ splitmix64(u64::from(task.0) | (u64::from(round) << 32) | (purpose << 56)),
        )
    }

    #[inline]
    fn unit(self, round: u32, task: TaskId) -> f64 {
        unit_from_bits(self.value(round, task, DRAW))
    }
}

/// A checked configuration, run as the token-visit procedure.
#[derive(Debug, Clone)]
pub(crate) struct Procedure {
    pub(crate) cfg: ValidConfig,
}

/// Where the robot's plan stands during a visit: the evaluation position, the resource left,
/// whether it is busy.
#[derive(Debug, Clone, Copy)]
struct Plan {
    at: Point,
    avail: u32,
    busy: bool,
}

impl Plan {
    fn take(&mut self, out: &mut Selection, t: &TaskView, capability: f64, cost: u32) {
        out.picks.push(Pick {
            task: t.id,
            capability,
            cost,
        });
        self.at = t.position;
        self.avail -= cost;
        self.busy = true;
    }
}

impl Procedure {
    pub(crate) fn new(cfg: ValidConfig) -> Self {
        Self { cfg }
    }

    /// Whether a task that costs `r` from the evaluation position can still be picked on this
    /// visit. Exact for the per-pick and visit-start cost bases (the same cost is tested);
    /// for costs measured from the moving plan, safe by the triangle inequality: after a pick,
    /// the remaining resource shrinks by at least the travel saved (spec §2(4) offsets), so a
    /// task out of reach stays out of reach; a margin of two ticks covers the rounding, and
    /// pruning is off for robot speeds other than 1.
    #[inline]
    fn reachable(&self, r: u32, avail: u32, speed: f64, moving_plan: bool) -> bool {
        let cfg = self.cfg.config();
        if !cfg.prune {
            return true;
        }
        if moving_plan {
            speed != 1.0 || r <= avail.saturating_add(2)
        } else {
            cfg.resource_test.fits(r, avail)
        }
    }

    /// Fills `ws.idx` with the reachable part of `J_i` (candidates with non-zero affinity, not
    /// yet picked) and, for each, its distance, capability and key from the plan's position;
    /// the normalisation (Eq. 9) is over all of `J_i`, unreachable tasks included. Returns
    /// `|J_i|`.
    fn evaluate(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        plan: Plan,
        moving_plan: bool,
        ws: &mut Workspace,
    ) -> Result<usize, AllocError> {
        let (n_j, dmax, qmax) = self.scan(robot, cands, plan, moving_plan, ws);
        self.capabilities(robot, cands, dmax, qmax, ws)?;
        Ok(n_j)
    }

    /// `J_i`'s size and normalisers over `cands` (not yet taken, non-zero affinity), and its
    /// reachable part with distances into `ws.idx` and `ws.dist`.
    fn scan(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        plan: Plan,
        moving_plan: bool,
        ws: &mut Workspace,
    ) -> (usize, f64, f64) {
        let cfg = self.cfg.config();
        ws.idx.clear();
        let (mut dmax, mut qmax) = (0.0_f64, 0.0_f64);
        let mut n_j = 0;
        for (c, t) in cands.iter().enumerate() {
            let q = robot.affinity[t.target_type];
            if q > 0.0 && !ws.taken[c] {
                let d = cfg.cost.distance(plan.at, t.position, plan.busy);
                ws.dist[c] = d;
                dmax = dmax.max(d);
                qmax = qmax.max(q);
                n_j += 1;
                let r = cfg
                    .cost
                    .cost_from_distance(d, robot.speed, t.execution_ticks);
                if self.reachable(r, plan.avail, robot.speed, moving_plan) {
                    ws.idx.push(c as u32);
                }
            }
        }
        (n_j, dmax, qmax)
    }

    /// Capability and key (Eq. 9 with `dmax` and `qmax`) of every candidate in `ws.idx`.
    fn capabilities(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        dmax: f64,
        qmax: f64,
        ws: &mut Workspace,
    ) -> Result<(), AllocError> {
        let cfg = self.cfg.config();
        let need_tendency = cfg.acceptance == Acceptance::Threshold || cfg.order == Order::Tendency;
        for &c in &ws.idx {
            let c = c as usize;
            let t = &cands[c];
            // Eq. (9); with max D = 0 every d̂ is 0.
            let d_hat = if dmax > 0.0 { ws.dist[c] / dmax } else { 0.0 };
            let q_hat = robot.affinity[t.target_type] / qmax;
            let cap = cfg.capability.eval(d_hat, q_hat)?;
            ws.evaluations += 1;
            ws.cap[c] = cap;
            ws.key[c] = if need_tendency {
                let s = match cfg.stimulus {
                    StimulusSource::PerTask => t.stimulus,
                    StimulusSource::Fixed(s) => s,
                };
                let s = Stimulus::new(s).map_err(AllocError::from)?;
                self.cfg.response().tendency(s, self.cfg.threshold(cap))
            } else {
                cap
            };
        }
        Ok(())
    }

    /// Fills `ws.order` with the evaluated candidates in walking order.
    fn order(&self, ws: &mut Workspace, cands: &[TaskView], keyed: Keyed, round: u32) {
        let sorted_by = match self.cfg.config().order {
            Order::Token => None,
            Order::Tendency => Some(true),
            Order::Capability => Some(false),
        };
        ws.order.clear();
        for &c in &ws.idx {
            let (key, rank) = match sorted_by {
                Some(by_tendency) => (
                    if by_tendency {
                        ws.key[c as usize]
                    } else {
                        ws.cap[c as usize]
                    },
                    keyed.value(round, cands[c as usize].id, RANK),
                ),
                None => (0.0, 0),
            };
            ws.order.push((key, rank, c));
        }
        if sorted_by.is_some() {
            // Highest key first; equal keys in the random order of their ranks (the shuffle
            // before a stable sort), then in candidate order.
            ws.order.sort_unstable_by(|a, b| {
                b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2))
            });
        }
    }

    /// Whether the walked candidate `c` is accepted in evaluation round `round`: always when
    /// greedy, else by its keyed draw `u < T`.
    #[inline]
    fn accepts(&self, keyed: Keyed, round: u32, t: &TaskView, tendency: f64) -> bool {
        self.cfg.config().acceptance != Acceptance::Threshold || keyed.unit(round, t.id) < tendency
    }

    /// One token visit.
    pub(crate) fn visit(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        rng: &mut dyn Rng,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        validate_views(robot, cands)?;
        out.clear();
        let keyed = Keyed(rng.next_u64());
        let n = cands.len();
        if ws.dist.len() < n {
            ws.dist.resize(n, 0.0);
            ws.cap.resize(n, 0.0);
            ws.key.resize(n, 0.0);
        }
        ws.taken.clear();
        ws.taken.resize(n, false);
        let plan = Plan {
            at: robot.planned,
            avail: robot.available,
            busy: robot.busy,
        };
        match self.cfg.config().evaluation {
            Evaluation::PerPick => self.visit_per_pick(robot, cands, keyed, plan, ws, out),
            Evaluation::Once { cost_basis } => {
                self.visit_once(robot, cands, keyed, plan, cost_basis, ws, out)
            }
        }
    }

    fn full(&self, out: &Selection) -> bool {
        self.cfg.config().max_picks.is_some_and(|m| out.len() >= m)
    }

    /// Algorithm 1's loop: evaluate from the plan, walk, take the first accepted task that
    /// fits, re-evaluate from its location; until the limit or no pick.
    fn visit_per_pick(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        keyed: Keyed,
        mut plan: Plan,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        let mut round = 0;
        while !self.full(out) {
            if self.evaluate(robot, cands, plan, false, ws)? == 0 {
                break;
            }
            self.order(ws, cands, keyed, round);
            let Some(c) = self.take_first(robot, cands, keyed, round, &mut plan, ws, out) else {
                break;
            };
            ws.taken[c] = true;
            round += 1;
        }
        Ok(())
    }

    /// Walks the ordered candidates of evaluation `round` and takes the first accepted one
    /// that fits, its cost from `plan`; returns its index in `cands`.
    #[allow(clippy::too_many_arguments)]
    fn take_first(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        keyed: Keyed,
        round: u32,
        plan: &mut Plan,
        ws: &Workspace,
        out: &mut Selection,
    ) -> Option<usize> {
        let cfg = self.cfg.config();
        for k in 0..ws.order.len() {
            let c = ws.order[k].2 as usize;
            let t = &cands[c];
            let cost = cfg
                .cost
                .cost_from_distance(ws.dist[c], robot.speed, t.execution_ticks);
            if self.accepts(keyed, round, t, ws.key[c]) && cfg.resource_test.fits(cost, plan.avail)
            {
                plan.take(out, t, ws.cap[c], cost);
                return Some(c);
            }
        }
        None
    }

    /// One evaluation from the visit's start; the list walked once, each accepted task taken
    /// if it fits, its cost measured from `basis`.
    #[allow(clippy::too_many_arguments)]
    fn visit_once(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        keyed: Keyed,
        plan: Plan,
        basis: CostBasis,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        let moving = basis == CostBasis::CurrentPlan;
        if self.evaluate(robot, cands, plan, moving, ws)? == 0 {
            return Ok(());
        }
        self.order(ws, cands, keyed, 0);
        self.walk_once(robot, cands, keyed, plan, basis, ws, out);
        Ok(())
    }

    /// The one walk of a visit evaluated once: each accepted candidate taken if it fits, its
    /// cost measured from `basis`.
    #[allow(clippy::too_many_arguments)]
    fn walk_once(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        keyed: Keyed,
        mut plan: Plan,
        basis: CostBasis,
        ws: &Workspace,
        out: &mut Selection,
    ) {
        let cfg = self.cfg.config();
        for k in 0..ws.order.len() {
            if self.full(out) {
                break;
            }
            let c = ws.order[k].2 as usize;
            let t = &cands[c];
            let cost = match basis {
                CostBasis::CurrentPlan => cfg.cost.cost(
                    plan.at,
                    t.position,
                    plan.busy,
                    robot.speed,
                    t.execution_ticks,
                ),
                CostBasis::VisitStart => {
                    cfg.cost
                        .cost_from_distance(ws.dist[c], robot.speed, t.execution_ticks)
                }
            };
            if self.accepts(keyed, 0, t, ws.key[c]) && cfg.resource_test.fits(cost, plan.avail) {
                plan.take(out, t, ws.cap[c], cost);
            }
        }
    }
}
