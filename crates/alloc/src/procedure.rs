//! The token-visit procedure behind every named allocator.

use frta_threshold::{ResponseThreshold, Stimulus, uniform01};
use rand_core::Rng;

use crate::config::{Acceptance, CostBasis, Evaluation, Order, StimulusSource};
use crate::{
    AllocError, Config, Pick, Point, RobotView, Selection, TaskView, Workspace, validate_views,
};

/// An index in `0..len` (`len > 0`) from one `u64`, by the multiply-high method (the same
/// mapping the token uses for the next holder).
#[inline]
fn uniform_index(len: usize, rng: &mut dyn Rng) -> usize {
    ((u128::from(rng.next_u64()) * len as u128) >> 64) as usize
}

/// A validated configuration with its response-threshold function ready.
#[derive(Debug, Clone)]
pub(crate) struct Procedure {
    pub(crate) cfg: Config,
    rt: ResponseThreshold,
}

impl Procedure {
    pub(crate) fn new(cfg: Config) -> Self {
        let rt = ResponseThreshold::new(cfg.exponent).unwrap_or_default();
        Self { cfg, rt }
    }

    /// Fills `ws.idx` with `J_i` (candidates with non-zero affinity not yet picked) and, for
    /// each, its distance, capability and key from position `at`. Returns `|J_i|`.
    fn evaluate(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        at: Point,
        busy: bool,
        taken: &[bool],
        ws: &mut Workspace,
    ) -> Result<usize, AllocError> {
        let cfg = &self.cfg;
        ws.idx.clear();
        let (mut dmax, mut qmax) = (0.0_f64, 0.0_f64);
        for (c, t) in cands.iter().enumerate() {
            let q = robot.affinity[t.target_type];
            if q > 0.0 && !taken[c] {
                let d = cfg.cost.distance(at, t.position, busy);
                ws.dist[c] = d;
                dmax = dmax.max(d);
                qmax = qmax.max(q);
                ws.idx.push(c as u32);
            }
        }
        let need_tendency = cfg.acceptance == Acceptance::Threshold || cfg.order == Order::Tendency;
        for &c in &ws.idx {
            let c = c as usize;
            let t = &cands[c];
            // Eq. (9); with max D = 0 every d̂ is 0.
            let d_hat = if dmax > 0.0 { ws.dist[c] / dmax } else { 0.0 };
            let q_hat = robot.affinity[t.target_type] / qmax;
            let cap = cfg.capability.eval(d_hat, q_hat)?;
            ws.cap[c] = cap;
            ws.key[c] = if need_tendency {
                let s = match cfg.stimulus {
                    StimulusSource::PerTask => t.stimulus,
                    StimulusSource::Fixed(s) => s,
                };
                // Both validated (views and configuration), so these never fall back.
                let s = Stimulus::new(s).map_err(AllocError::from)?;
                self.rt.tendency(s, cfg.threshold.threshold(cap))
            } else {
                cap
            };
        }
        Ok(ws.idx.len())
    }

    /// Fills `ws.order` with `J_i` in walking order.
    fn order(&self, ws: &mut Workspace, rng: &mut dyn Rng) {
        let sorted_by = match self.cfg.order {
            Order::Token => None,
            Order::Tendency => Some(true),
            Order::Capability => Some(false),
        };
        if sorted_by.is_some() {
            // Fisher-Yates: NetLogo's random `ask` order, so ties keep a random order.
            for i in (1..ws.idx.len()).rev() {
                let j = uniform_index(i + 1, rng);
                ws.idx.swap(i, j);
            }
        }
        ws.order.clear();
        for (rank, &c) in ws.idx.iter().enumerate() {
            let key = match sorted_by {
                Some(true) => ws.key[c as usize],
                Some(false) => ws.cap[c as usize],
                None => 0.0,
            };
            ws.order.push((key, rank as u32, c));
        }
        if sorted_by.is_some() {
            // Highest key first; equal keys keep the shuffled order (a stable sort after the
            // shuffle, done without the allocation of a stable sort).
            ws.order
                .sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        }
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
        let cfg = &self.cfg;
        let n = cands.len();
        if ws.dist.len() < n {
            ws.dist.resize(n, 0.0);
            ws.cap.resize(n, 0.0);
            ws.key.resize(n, 0.0);
        }
        ws.taken.clear();
        ws.taken.resize(n, false);
        let mut at = robot.planned;
        let mut avail = robot.available;
        let mut busy = robot.busy;
        let full = |out: &Selection| cfg.max_picks.is_some_and(|m| out.len() >= m);
        let threshold = cfg.acceptance == Acceptance::Threshold;
        match cfg.evaluation {
            Evaluation::PerPick => {
                while !full(out) {
                    let taken = std::mem::take(&mut ws.taken);
                    let found = self.evaluate(robot, cands, at, busy, &taken, ws);
                    ws.taken = taken;
                    if found? == 0 {
                        break;
                    }
                    self.order(ws, rng);
                    let mut picked = false;
                    for k in 0..ws.order.len() {
                        let c = ws.order[k].2 as usize;
                        let t = &cands[c];
                        let cost = cfg.cost.cost_from_distance(ws.dist[c], t.execution_ticks);
                        let accept = !threshold || uniform01(rng) < ws.key[c];
                        if accept && cfg.resource_test.fits(cost, avail) {
                            out.picks.push(Pick {
                                task: t.id,
                                capability: ws.cap[c],
                                cost,
                            });
                            ws.taken[c] = true;
                            at = t.position;
                            avail -= cost;
                            busy = true;
                            picked = true;
                            break;
                        }
                    }
                    if !picked {
                        break;
                    }
                }
            }
            Evaluation::Once => {
                let taken = std::mem::take(&mut ws.taken);
                let found = self.evaluate(robot, cands, at, busy, &taken, ws);
                ws.taken = taken;
                if found? == 0 {
                    return Ok(());
                }
                self.order(ws, rng);
                for k in 0..ws.order.len() {
                    if full(out) {
                        break;
                    }
                    let c = ws.order[k].2 as usize;
                    let t = &cands[c];
                    let cost = match cfg.cost_basis {
                        CostBasis::CurrentPlan => {
                            cfg.cost.cost(at, t.position, busy, t.execution_ticks)
                        }
                        CostBasis::VisitStart => {
                            cfg.cost.cost_from_distance(ws.dist[c], t.execution_ticks)
                        }
                    };
                    let accept = !threshold || uniform01(rng) < ws.key[c];
                    if accept && cfg.resource_test.fits(cost, avail) {
                        out.picks.push(Pick {
                            task: t.id,
                            capability: ws.cap[c],
                            cost,
                        });
                        at = t.position;
                        avail -= cost;
                        busy = true;
                    }
                }
            }
        }
        Ok(())
    }
}
