//! The token visit over a [`TaskIndex`]: each evaluation gathers only the tasks within the
//! robot's reach, and takes Eq. (9)'s normalisers over all of `J_i` from the index (the
//! farthest task, the per-type counts). Everything after the gathering is the candidate-list
//! code itself, on the gathered tasks in candidate order; the draws are keyed by task, so the
//! selection is the candidate list's, draw for draw.

use rand_core::Rng;

use super::{Keyed, Plan, Procedure};
use crate::config::{CostBasis, Evaluation};
use crate::spatial::reach;
use crate::{AllocError, RobotView, Selection, TaskIndex, TaskView, Workspace, validate_views};

/// The gathered tasks of one evaluation and the visit's picks, taken out of the workspace for
/// the visit (so that the workspace's other buffers can be borrowed beside them).
struct Local {
    tasks: Vec<TaskView>,
    orders: Vec<u32>,
    taken: Vec<bool>,
    taken_list: Vec<u32>,
    taken_types: Vec<u32>,
}

impl Local {
    fn take(ws: &mut Workspace, index: &TaskIndex, types: usize) -> Self {
        let mut taken = std::mem::take(&mut ws.taken_order);
        if taken.len() < index.order_bound() {
            taken.resize(index.order_bound(), false);
        }
        let mut taken_types = std::mem::take(&mut ws.taken_types);
        taken_types.clear();
        taken_types.resize(types, 0);
        let mut taken_list = std::mem::take(&mut ws.taken_list);
        taken_list.clear();
        Local {
            tasks: std::mem::take(&mut ws.local),
            orders: std::mem::take(&mut ws.local_order),
            taken,
            taken_list,
            taken_types,
        }
    }

    fn give_back(mut self, ws: &mut Workspace) {
        for &o in &self.taken_list {
            self.taken[o as usize] = false;
        }
        ws.taken_order = self.taken;
        ws.taken_list = self.taken_list;
        ws.taken_types = self.taken_types;
        ws.local = self.tasks;
        ws.local_order = self.orders;
    }

    /// The tasks of `J_i` (non-zero affinity, not taken) within `radius` of `at`, in
    /// candidate order.
    fn gather(&mut self, index: &TaskIndex, at: crate::Point, radius: f64, affinity: &[f64]) {
        let mut found: Vec<(u32, TaskView)> = Vec::new();
        let taken = &self.taken;
        index.within(at, radius, |o, t| {
            if affinity[t.target_type] > 0.0 && !taken[o as usize] {
                found.push((o, *t));
            }
        });
        found.sort_unstable_by_key(|e| e.0);
        self.tasks.clear();
        self.orders.clear();
        for (o, t) in found {
            self.orders.push(o);
            self.tasks.push(t);
        }
    }

    fn mark(&mut self, c: usize) {
        let o = self.orders[c];
        self.taken[o as usize] = true;
        self.taken_list.push(o);
        self.taken_types[self.tasks[c].target_type] += 1;
    }

    /// `|J_i|`, the largest affinity over it and its farthest task's travel distance `D`
    /// (Eq. 9), from the index.
    fn normalisers(
        &self,
        p: &Procedure,
        index: &TaskIndex,
        robot: &RobotView<'_>,
        plan: Plan,
    ) -> (usize, f64, f64) {
        let (mut n_j, mut qmax) = (0usize, 0.0_f64);
        for (y, &q) in robot.affinity.iter().enumerate() {
            let left = index.count(y).saturating_sub(self.taken_types[y]);
            if q > 0.0 && left > 0 {
                n_j += left as usize;
                qmax = qmax.max(q);
            }
        }
        let dmax = index
            .farthest(plan.at, |o, t| {
                robot.affinity[t.target_type] > 0.0 && !self.taken[o as usize]
            })
            .map_or(0.0, |e| p.cfg.config().cost.distance_of(e, plan.busy));
        (n_j, dmax, qmax)
    }

    fn size(&self, ws: &mut Workspace) {
        let n = self.tasks.len();
        if ws.dist.len() < n {
            ws.dist.resize(n, 0.0);
            ws.cap.resize(n, 0.0);
            ws.key.resize(n, 0.0);
        }
        ws.taken.clear();
        ws.taken.resize(n, false);
    }
}

impl Procedure {
    /// Whether the index can bound what this robot reaches: pruning on, and for costs
    /// measured from the moving plan a speed of 1 (the only case pruning covers there).
    fn index_applies(&self, robot: &RobotView<'_>, index: &TaskIndex) -> bool {
        let cfg = self.cfg.config();
        let moving = cfg.evaluation
            == (Evaluation::Once {
                cost_basis: CostBasis::CurrentPlan,
            });
        let types_known = (robot.affinity.len()..index.types()).all(|y| index.count(y) == 0);
        cfg.prune
            && (!moving || robot.speed == 1.0)
            && reach(robot.available, robot.speed).is_some()
            && types_known
    }

    /// One token visit over `index` (which holds exactly `cands`' tasks).
    pub(crate) fn visit_indexed(
        &self,
        robot: &RobotView<'_>,
        cands: &[TaskView],
        index: &TaskIndex,
        rng: &mut dyn Rng,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        if index.len() != cands.len() {
            return Err(AllocError::InvalidParameter {
                name: "task index",
                reason: format!(
                    "the index holds {} tasks, the candidate list {}",
                    index.len(),
                    cands.len()
                ),
            });
        }
        if !self.index_applies(robot, index) {
            return self.visit(robot, cands, rng, ws, out);
        }
        validate_views(robot, &[])?;
        out.clear();
        let keyed = Keyed(rng.next_u64());
        let plan = Plan {
            at: robot.planned,
            avail: robot.available,
            busy: robot.busy,
        };
        let mut local = Local::take(ws, index, robot.affinity.len());
        let result = match self.cfg.config().evaluation {
            Evaluation::PerPick => {
                self.per_pick_indexed(robot, index, keyed, plan, &mut local, ws, out)
            }
            Evaluation::Once { cost_basis } => {
                self.once_indexed(robot, index, keyed, plan, cost_basis, &mut local, ws, out)
            }
        };
        local.give_back(ws);
        result
    }

    /// One evaluation from `plan` over the tasks within reach: `J_i`'s size (0: nothing to
    /// walk), `ws.idx` and the capabilities of the reachable tasks, then the walking order.
    #[allow(clippy::too_many_arguments)]
    fn evaluate_indexed(
        &self,
        robot: &RobotView<'_>,
        index: &TaskIndex,
        plan: Plan,
        moving: bool,
        keyed: Keyed,
        round: u32,
        local: &mut Local,
        ws: &mut Workspace,
    ) -> Result<usize, AllocError> {
        let (n_j, dmax, qmax) = local.normalisers(self, index, robot, plan);
        if n_j == 0 {
            return Ok(0);
        }
        let radius = reach(plan.avail, robot.speed).unwrap_or(f64::INFINITY);
        local.gather(index, plan.at, radius, robot.affinity);
        validate_views(robot, &local.tasks)?;
        local.size(ws);
        // The gathered tasks' own normalisers are discarded: Eq. (9) is over all of J_i.
        let _ = self.scan(robot, &local.tasks, plan, moving, ws);
        self.capabilities(robot, &local.tasks, dmax, qmax, ws)?;
        self.order(ws, &local.tasks, keyed, round);
        Ok(n_j)
    }

    /// [`visit_per_pick`](Procedure::visit_per_pick) over the index.
    #[allow(clippy::too_many_arguments)]
    fn per_pick_indexed(
        &self,
        robot: &RobotView<'_>,
        index: &TaskIndex,
        keyed: Keyed,
        mut plan: Plan,
        local: &mut Local,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        let mut round = 0;
        while !self.full(out) {
            if self.evaluate_indexed(robot, index, plan, false, keyed, round, local, ws)? == 0 {
                break;
            }
            let Some(c) = self.take_first(robot, &local.tasks, keyed, round, &mut plan, ws, out)
            else {
                break;
            };
            local.mark(c);
            round += 1;
        }
        Ok(())
    }

    /// [`visit_once`](Procedure::visit_once) over the index.
    #[allow(clippy::too_many_arguments)]
    fn once_indexed(
        &self,
        robot: &RobotView<'_>,
        index: &TaskIndex,
        keyed: Keyed,
        plan: Plan,
        basis: CostBasis,
        local: &mut Local,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        let moving = basis == CostBasis::CurrentPlan;
        if self.evaluate_indexed(robot, index, plan, moving, keyed, 0, local, ws)? == 0 {
            return Ok(());
        }
        self.walk_once(robot, &local.tasks, keyed, plan, basis, ws, out);
        Ok(())
    }
}
