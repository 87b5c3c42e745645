//! What a task is worth to a robot under the market protocols, and the open tasks they are
//! offered, kept so that a valuation costs a few dozen operations rather than a pass over
//! every task.
//!
//! A robot values a task as FRTA does: the capability (the FRTA system's `C`, or the linear
//! one) of Eq. (9)'s normalised distance and affinity, from where its plan leaves it, over
//! the open tasks of non-zero affinity for it less those earlier in its plan: the reward
//! meter's yardstick ([`crate::reward`]), on the same normalisation. The normalisation needs
//! the farthest such task from the start; the farthest point of a set from any point is a
//! vertex of its convex hull, so [`OpenTasks`] keeps one hull per target type and a query
//! looks only at their vertices (a scan of the type's tasks only when its farthest vertex is
//! one of the plan's own).

use frta_alloc::{AllocError, Capability, Chain, CostModel, Point, RobotView, TaskView};

use super::Valuation;
use super::cbba::{self, Bidder};
use crate::reward::Normalised;

/// The open tasks on offer, with a convex hull per target type.
#[derive(Debug, Clone, Default)]
pub struct OpenTasks {
    /// Their views, in offer (token) order.
    views: Vec<TaskView>,
    /// Their indices among the scenario's tasks.
    index: Vec<usize>,
    /// Per target type: the positions (into `views`) of its tasks, and of its hull's vertices.
    by_type: Vec<Vec<usize>>,
    hulls: Vec<Vec<usize>>,
}

impl OpenTasks {
    /// The open tasks `index` (scenario indices, in offer order) of `tasks`, over `types`
    /// target types.
    pub fn new(tasks: &[TaskView], index: Vec<usize>, types: usize) -> Self {
        let mut o = OpenTasks {
            views: index.iter().map(|&k| tasks[k]).collect(),
            index,
            by_type: vec![Vec::new(); types],
            hulls: vec![Vec::new(); types],
        };
        for (p, v) in o.views.iter().enumerate() {
            if let Some(list) = o.by_type.get_mut(v.target_type) {
                list.push(p);
            }
        }
        for y in 0..types {
            o.hulls[y] = hull(&o.views, &o.by_type[y]);
        }
        o
    }

    /// Their views, in offer order.
    #[must_use]
    pub fn views(&self) -> &[TaskView] {
        &self.views
    }

    /// Their scenario indices, in offer order.
    #[must_use]
    pub fn indices(&self) -> &[usize] {
        &self.index
    }

    /// Whether none is open.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.views.is_empty()
    }

    /// Eq. (9)'s normalisation for `robot` starting at `start`, over the open tasks less
    /// the positions `skip` (into [`views`](Self::views)): as the reward's [`Normalised`] computes it.
    #[must_use]
    pub fn normalised(
        &self,
        cost: &CostModel,
        robot: &RobotView<'_>,
        start: (Point, bool),
        skip: &[usize],
    ) -> Normalised {
        let at = start.0;
        let d2 = |p: usize| {
            let c = self.views[p].position;
            let (dx, dy) = (at.x - c.x, at.y - c.y);
            dx * dx + dy * dy
        };
        let (mut far, mut qmax, mut any) = (0.0_f64, 0.0_f64, false);
        for (y, tasks) in self.by_type.iter().enumerate() {
            let q = robot.affinity.get(y).copied().unwrap_or(0.0);
            if q <= 0.0 || tasks.iter().all(|p| skip.contains(p)) {
                continue;
            }
            let vertex = self.hulls[y]
                .iter()
                .copied()
                .max_by(|&a, &b| d2(a).total_cmp(&d2(b)));
            let f = match vertex {
                Some(v) if !skip.contains(&v) => d2(v),
                // The farthest is one of the plan's own: the others' farthest, by a scan.
                _ => tasks
                    .iter()
                    .filter(|p| !skip.contains(p))
                    .map(|&p| d2(p))
                    .fold(0.0, f64::max),
            };
            far = far.max(f);
            qmax = qmax.max(q);
            any = true;
        }
        Normalised::from_extremes(at, start.1, cost, any.then_some((far, qmax)))
    }
}

/// The convex hull of the positions `of` (into `views`), its vertices in counter-clockwise
/// order (Andrew's monotone chain; collinear points dropped). Fewer than three points are
/// their own hull.
fn hull(views: &[TaskView], of: &[usize]) -> Vec<usize> {
    let mut pts: Vec<usize> = of.to_vec();
    let key = |p: usize| (views[p].position.x, views[p].position.y);
    pts.sort_by(|&a, &b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    pts.dedup_by(|a, b| key(*a) == key(*b));
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (views[o].position, views[a].position, views[b].position);
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut out: Vec<usize> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = out.len();
        let add = |p: usize, out: &mut Vec<usize>| {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0
            {
                out.pop();
            }
            out.push(p);
        };
        if pass == 0 {
            for &p in &pts {
                add(p, &mut out);
            }
        } else {
            for &p in pts.iter().rev() {
                add(p, &mut out);
            }
        }
        out.pop();
    }
    out
}

/// A valuation's capability, ready to evaluate.
#[derive(Debug, Clone)]
pub struct Valuer {
    capability: Capability,
    cost: CostModel,
}

impl Valuer {
    /// The valuer of `valuation` under the cost model `cost`.
    #[must_use]
    pub fn new(valuation: Valuation, cost: CostModel) -> Self {
        let capability = match valuation {
            Valuation::Common => Capability::Fuzzy(frta_fuzzy::presets::frta()),
            Valuation::Linear => Capability::linear(),
        };
        Valuer { capability, cost }
    }

    /// The cost model.
    #[must_use]
    pub fn cost(&self) -> &CostModel {
        &self.cost
    }

    /// The value of open task `p` (a position into `open`'s views) to `robot` with the
    /// normalisation `eq9` (from [`OpenTasks::normalised`]).
    ///
    /// # Errors
    /// The capability's evaluation error, or a normalisation input out of range.
    pub fn value(
        &self,
        open: &OpenTasks,
        robot: &RobotView<'_>,
        eq9: &Normalised,
        p: usize,
    ) -> Result<f64, AllocError> {
        let (d_hat, q_hat) = eq9.inputs(&self.cost, robot.affinity, &open.views[p])?;
        Ok(self.capability.eval(d_hat, q_hat)?.clamp(0.0, 1.0))
    }

    /// The score of `path` (positions into `open`'s views, in execution order) for `robot`:
    /// the sum of each task's value from where the one before leaves it (busy after the
    /// first), each normalised over the open tasks less the path's earlier ones; `None` if a
    /// task has no affinity or the path's cost exceeds what the robot can commit (Eq. 7).
    pub fn path_score(
        &self,
        open: &OpenTasks,
        robot: &RobotView<'_>,
        path: &[usize],
    ) -> Result<Option<f64>, AllocError> {
        let mut chain = Chain::of(robot);
        let mut total = 0.0;
        for (k, &p) in path.iter().enumerate() {
            let t = &open.views[p];
            let Some(c) = chain.allows(&self.cost, robot, t) else {
                return Ok(None);
            };
            let eq9 = open.normalised(&self.cost, robot, (chain.at, chain.busy), &path[..k]);
            total += self.value(open, robot, &eq9, p)?;
            chain = chain.then(t, c);
        }
        Ok(Some(total))
    }

    /// The value of every open task to `robot` from its plan into `out` (one per open task,
    /// in offer order): 0 for those it may not take (no affinity, or beyond what it can
    /// commit, Eq. 7). The assignment's weights.
    pub fn values(
        &self,
        open: &OpenTasks,
        robot: &RobotView<'_>,
        out: &mut [f64],
    ) -> Result<(), AllocError> {
        let eq9 = open.normalised(&self.cost, robot, (robot.planned, robot.busy), &[]);
        for (p, (t, w)) in open.views.iter().zip(out.iter_mut()).enumerate() {
            let q = robot.affinity.get(t.target_type).copied().unwrap_or(0.0);
            let c = self.cost.cost(
                robot.planned,
                t.position,
                robot.busy,
                robot.speed,
                t.execution_ticks,
            );
            *w = if q > 0.0 && c <= robot.available {
                self.value(open, robot, &eq9, p)?
            } else {
                0.0
            };
        }
        Ok(())
    }

    /// The auction's bid of `robot`: the open task of the largest value from where its plan
    /// leaves it, among those it may take (the first in offer order on ties; none of value
    /// 0), and that value. What [`super::auction::bid_of`] finds by valuing every task.
    pub fn best_task(
        &self,
        open: &OpenTasks,
        robot: &RobotView<'_>,
    ) -> Result<Option<(usize, f64)>, AllocError> {
        self.best_next(open, robot, &[], f64::INFINITY, &|_, _| true)
    }

    /// The task to append to `path` (positions into `open`, in execution order) for `robot`:
    /// among the open tasks not in the path that it may take after it (affinity, and the
    /// resource the path leaves, Eq. 7), whose bid, the value from the path's end capped at
    /// `cap`, is above 0 and `beats(position, bid)`: the largest bid, ties to the larger
    /// value, then the earlier in offer order. CBBA's [`super::cbba::BruteForce`] over
    /// [`path_score`](Self::path_score) finds the same by scoring every task.
    ///
    /// It values few tasks: a value falls as the distance grows (the FRTA system's `C` and
    /// the linear capability both do, a test checks it), so within a target type the nearest
    /// task that qualifies is the best, and a type's tasks are looked at in order of distance
    /// only when its nearest does not beat its known bid.
    pub fn best_next(
        &self,
        open: &OpenTasks,
        robot: &RobotView<'_>,
        path: &[usize],
        cap: f64,
        beats: &dyn Fn(usize, f64) -> bool,
    ) -> Result<Option<(usize, f64)>, AllocError> {
        let Some(Chain {
            at,
            busy,
            remaining,
        }) = self.chain_end(open, robot, path)
        else {
            return Ok(None);
        };
        let eq9 = open.normalised(&self.cost, robot, (at, busy), path);
        let types = open.by_type.len();
        // Per type: its feasible tasks' travel distances, the nearest first.
        let mut nearest: Vec<Option<(f64, usize)>> = vec![None; types];
        let feasible = |p: usize| -> Option<f64> {
            let t = &open.views[p];
            if path.contains(&p) || robot.affinity.get(t.target_type).copied().unwrap_or(0.0) <= 0.0
            {
                return None;
            }
            let d = self.cost.distance(at, t.position, busy);
            (self
                .cost
                .cost_from_distance(d, robot.speed, t.execution_ticks)
                <= remaining)
                .then_some(d)
        };
        for (p, t) in open.views.iter().enumerate() {
            if let Some(d) = feasible(p)
                && nearest[t.target_type].is_none_or(|(bd, _)| d < bd)
            {
                nearest[t.target_type] = Some((d, p));
            }
        }
        let mut best: Option<(usize, f64, f64)> = None;
        let consider =
            |p: usize, best: &mut Option<(usize, f64, f64)>| -> Result<bool, AllocError> {
                let v = self.value(open, robot, &eq9, p)?;
                let bid = v.min(cap);
                if !(bid > 0.0 && beats(p, bid)) {
                    return Ok(false);
                }
                if best.is_none_or(|(bp, bb, bv)| {
                    bid > bb || (bid == bb && (v > bv || (v == bv && p < bp)))
                }) {
                    *best = Some((p, bid, v));
                }
                Ok(true)
            };
        for (y, first) in nearest.iter().enumerate() {
            let Some((_, p)) = *first else { continue };
            if consider(p, &mut best)? {
                continue;
            }
            // The nearest does not qualify: this type's others, nearest first.
            let mut rest: Vec<(f64, usize)> = open.by_type[y]
                .iter()
                .filter(|&&q| q != p)
                .filter_map(|&q| feasible(q).map(|d| (d, q)))
                .collect();
            rest.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (_, q) in rest {
                if consider(q, &mut best)? {
                    break;
                }
            }
        }
        Ok(best.map(|(p, bid, _)| (p, bid)))
    }

    /// Where `path` leaves `robot`; `None` if the path costs more than it can commit or
    /// holds a task of no affinity (as [`path_score`](Self::path_score) says).
    fn chain_end(&self, open: &OpenTasks, robot: &RobotView<'_>, path: &[usize]) -> Option<Chain> {
        let mut chain = Chain::of(robot);
        for &p in path {
            let t = &open.views[p];
            chain = chain.then(t, chain.allows(&self.cost, robot, t)?);
        }
        Some(chain)
    }
}

/// CBBA's [`Bidder`] on a [`Valuer`]: the valuation's nearest-first search over the open
/// tasks ([`Valuer::best_next`]), tasks named by their scenario index. The world's bidder,
/// and the benches'.
pub struct NearestBidder<'a> {
    valuer: &'a Valuer,
    open: &'a OpenTasks,
    robot: &'a RobotView<'a>,
    error: Option<AllocError>,
}

impl<'a> NearestBidder<'a> {
    /// The bidder of `robot` over `open`, valued by `valuer`.
    #[must_use]
    pub fn new(valuer: &'a Valuer, open: &'a OpenTasks, robot: &'a RobotView<'a>) -> Self {
        NearestBidder {
            valuer,
            open,
            robot,
            error: None,
        }
    }

    /// The valuation's error, if a search met one (the search then found nothing): a
    /// [`Bidder`] answers only `Option`, so the error waits here for the caller.
    pub fn take_error(&mut self) -> Option<AllocError> {
        self.error.take()
    }
}

impl Bidder for NearestBidder<'_> {
    fn next(
        &mut self,
        robot: usize,
        path: &[u32],
        cap: f64,
        known: &dyn Fn(u32) -> (f64, u32),
    ) -> Option<(u32, f64)> {
        let index = self.open.indices();
        // A path of tasks no longer open finds nothing (the world drops them before a build).
        let path: Option<Vec<usize>> = path
            .iter()
            .map(|&t| index.iter().position(|&k| k == t as usize))
            .collect();
        let beats = |p: usize, bid: f64| {
            let (y, z) = known(index[p] as u32);
            cbba::beats(bid, robot as u32, y, z)
        };
        match self
            .valuer
            .best_next(self.open, self.robot, &path?, cap, &beats)
        {
            Ok(found) => found.map(|(p, bid)| (index[p] as u32, bid)),
            Err(e) => {
                self.error = Some(e);
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use frta_alloc::{RobotId, TaskId};
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    use super::*;
    use crate::market::auction::bid_of;
    use crate::market::cbba::{Bidder, BruteForce, PathScore, beats};

    fn uniform(rng: &mut ChaCha8Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random world: tasks, the open ones, a robot's affinity, speed, plan and resource.
    fn world(rng: &mut ChaCha8Rng) -> (Vec<TaskView>, OpenTasks, Vec<f64>, [f64; 4], u32) {
        let types = 1 + (rng.next_u64() % 4) as usize;
        let n = (rng.next_u64() % 40) as usize;
        let tasks: Vec<TaskView> = (0..n)
            .map(|k| TaskView {
                id: TaskId(k as u32),
                // Coarse positions: equal distances and ties happen.
                position: Point::new(
                    (rng.next_u64() % 20) as f64 * 10.0,
                    (rng.next_u64() % 20) as f64 * 10.0,
                ),
                target_type: (rng.next_u64() % types as u64) as usize,
                execution_ticks: 1 + (rng.next_u64() % 20) as u32,
                stimulus: 0.6,
            })
            .collect();
        let open_idx: Vec<usize> = (0..n)
            .filter(|_| !rng.next_u64().is_multiple_of(4))
            .collect();
        let open = OpenTasks::new(&tasks, open_idx, types);
        let affinity: Vec<f64> = (0..types)
            .map(|_| [0.0, 0.3, 0.5, 1.0][(rng.next_u64() % 4) as usize])
            .collect();
        let plan = [
            uniform(rng) * 200.0,
            uniform(rng) * 200.0,
            0.5 + 2.0 * uniform(rng),
            uniform(rng),
        ];
        let available = (rng.next_u64() % 400) as u32;
        (tasks, open, affinity, plan, available)
    }

    fn robot<'a>(affinity: &'a [f64], plan: [f64; 4], available: u32) -> RobotView<'a> {
        RobotView {
            id: RobotId(0),
            position: Point::new(plan[0], plan[1]),
            planned: Point::new(plan[0], plan[1]),
            available,
            busy: plan[3] < 0.5,
            speed: plan[2],
            affinity,
        }
    }

    struct Scores<'a> {
        v: &'a Valuer,
        open: &'a OpenTasks,
        robot: &'a RobotView<'a>,
    }

    impl PathScore for Scores<'_> {
        fn score(&mut self, _: usize, path: &[u32]) -> Option<f64> {
            let p: Vec<usize> = path.iter().map(|&t| t as usize).collect();
            self.v.path_score(self.open, self.robot, &p).expect("valid")
        }
    }

    #[test]
    fn values_fall_as_the_distance_grows() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for cap in [
            Capability::Fuzzy(frta_fuzzy::presets::frta()),
            Capability::linear(),
        ] {
            for _ in 0..20_000 {
                let (a, b, q) = (uniform(&mut rng), uniform(&mut rng), uniform(&mut rng));
                let (near, far) = if a < b { (a, b) } else { (b, a) };
                if near == far {
                    continue;
                }
                let (cn, cf) = (
                    cap.eval(near, q).expect("eval"),
                    cap.eval(far, q).expect("eval"),
                );
                assert!(cn > cf, "C({near}, {q}) = {cn} <= C({far}, {q}) = {cf}");
            }
        }
    }

    #[test]
    fn the_auction_s_bid_is_the_best_of_every_valuation() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for valuation in [Valuation::Common, Valuation::Linear] {
            let v = Valuer::new(valuation, CostModel::default());
            for case in 0..2_000 {
                let (_, open, affinity, plan, available) = world(&mut rng);
                let r = robot(&affinity, plan, available);
                let eq9 = open.normalised(&v.cost, &r, (r.planned, r.busy), &[]);
                let positions: Vec<u32> = (0..open.views().len() as u32).collect();
                let brute = bid_of(0, &positions, |p| {
                    let t = &open.views()[p as usize];
                    let ok = affinity[t.target_type] > 0.0
                        && v.cost
                            .cost(r.planned, t.position, r.busy, r.speed, t.execution_ticks)
                            <= available;
                    ok.then(|| v.value(&open, &r, &eq9, p as usize).expect("valid"))
                });
                let fast = v.best_task(&open, &r).expect("valid");
                assert_eq!(
                    fast,
                    brute.map(|b| (b.task as usize, b.value)),
                    "case {case}"
                );
            }
        }
    }

    #[test]
    fn cbba_s_nearest_first_bid_is_the_brute_force_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let v = Valuer::new(Valuation::Common, CostModel::default());
        let mut found = 0;
        for case in 0..3_000 {
            let (_, open, affinity, plan, available) = world(&mut rng);
            let n = open.views().len();
            let r = robot(&affinity, plan, available + 200);
            let path: Vec<u32> = (0..(rng.next_u64() % 2) as usize)
                .filter(|_| n > 0)
                .map(|_| (rng.next_u64() % n as u64) as u32)
                .collect();
            let known: Vec<(f64, u32)> = (0..n)
                .map(|_| match rng.next_u64() % 3 {
                    0 => (0.0, crate::market::cbba::NOBODY),
                    1 => (uniform(&mut rng), 1 + (rng.next_u64() % 3) as u32),
                    _ => (0.4, 0),
                })
                .collect();
            let cap = if rng.next_u64() % 2 == 0 {
                f64::INFINITY
            } else {
                uniform(&mut rng)
            };
            let candidates: Vec<u32> = (0..n as u32).collect();
            let mut scores = Scores {
                v: &v,
                open: &open,
                robot: &r,
            };
            let brute = BruteForce {
                scores: &mut scores,
                candidates: &candidates,
            }
            .next(2, &path, cap, &|t| known[t as usize]);
            let p: Vec<usize> = path.iter().map(|&t| t as usize).collect();
            let fast = v
                .best_next(&open, &r, &p, cap, &|q, bid| {
                    let (y, z) = known[q];
                    beats(bid, 2, y, z)
                })
                .expect("valid")
                .map(|(q, bid)| (q as u32, bid));
            // A path that repeats a task is the brute force's own business: skip it.
            if p.len() == 2 && p[0] == p[1] {
                continue;
            }
            // The brute force's gain is a difference of sums: equal to the value within
            // rounding.
            assert_eq!(
                fast.map(|f| f.0),
                brute.map(|b| b.0),
                "case {case}: path {path:?}, cap {cap}"
            );
            if let (Some(f), Some(b)) = (fast, brute) {
                assert!(
                    (f.1 - b.1).abs() < 1e-12,
                    "case {case}: bids {} and {}",
                    f.1,
                    b.1
                );
            }
            found += usize::from(fast.is_some());
        }
        assert!(found > 500, "the cases choose something often ({found})");
    }
}
