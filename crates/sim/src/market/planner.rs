//! The central planner ([`super::Coordination::Assignment`]): every tick, the one-task-each
//! assignment of the largest total value ([`super::hungarian`]) of the robots it believes
//! free to the tasks its book has not awarded. It sees the robots only through their
//! reports: each active robot sends its state (position, where its plan leaves it, the
//! resource it can commit, whether it is busy) to the base station each tick that state has
//! changed, through the radio; the planner plans on the last reports it has.

use frta_alloc::{Point, RobotView};
use serde::Serialize;

use super::Node;
use super::auction::Award;
use super::book::Book;
use super::field::Field;
use super::hungarian;
use crate::SimError;

/// One robot's report to the base station.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
struct Report {
    robot: u32,
    position: (f64, f64),
    planned: (f64, f64),
    available: u32,
    busy: bool,
}

/// The planner's state: its book, and what it knows of each robot.
#[derive(Debug, Clone)]
pub(crate) struct Planner {
    book: Book,
    /// The last report each robot sent that arrived (robot side: it resends a change).
    sent: Vec<Option<Report>>,
    /// Reports on their way (arrival tick, robot, report), and the last one arrived.
    inbox: Vec<(u32, usize, Report)>,
    seen: Vec<Option<Report>>,
    failed: Vec<bool>,
}

impl Planner {
    /// A planner for `robots` robots and `tasks` tasks, knowing nothing yet.
    pub(crate) fn new(robots: usize, tasks: usize) -> Self {
        Planner {
            book: Book::new(tasks),
            sent: vec![None; robots],
            inbox: Vec::new(),
            seen: vec![None; robots],
            failed: vec![false; robots],
        }
    }

    /// Every active robot's report, when its state changed; those that arrive by now read.
    fn reports(&mut self, field: &mut Field<'_>) -> Result<(), SimError> {
        for i in 0..field.robots() {
            if !field.active(i) {
                continue;
            }
            let v = field.robot(i);
            let r = Report {
                robot: v.id.0,
                position: (v.position.x, v.position.y),
                planned: (v.planned.x, v.planned.y),
                available: v.available,
                busy: v.busy,
            };
            if self.sent[i] == Some(r) {
                continue;
            }
            if let Some(delay) = field.unicast(Node::Robot(i), Node::Base, &r)? {
                self.sent[i] = Some(r);
                self.inbox.push((field.tick().saturating_add(delay), i, r));
            }
        }
        let now = field.tick();
        let seen = &mut self.seen;
        self.inbox.retain(|&(due, i, r)| {
            if due <= now {
                seen[i] = Some(r);
            }
            due > now
        });
        Ok(())
    }

    /// The robots it believes free, and how it sees each.
    fn free(&self) -> Vec<(usize, Report)> {
        self.seen
            .iter()
            .enumerate()
            .filter_map(|(i, r)| Some((i, (*r)?)))
            .filter(|(i, r)| !self.failed[*i] && !r.busy && r.available > 0)
            .collect()
    }

    /// This tick: reports, then the assignment, its awards sent most valued first while the
    /// budget lasts. Returns the tasks awarded.
    pub(crate) fn run(&mut self, field: &mut Field<'_>) -> Result<usize, SimError> {
        self.book.hear(field);
        for (r, _) in field.failures() {
            self.failed[*r] = true;
        }
        self.reports(field)?;
        let open = field.offer(self.book.open(field));
        let free = self.free();
        if open.is_empty() || free.is_empty() {
            return Ok(0);
        }
        let cols = open.views().len();
        let mut weights = vec![0.0; free.len() * cols];
        for (row, (i, r)) in free.iter().enumerate() {
            field.check_stop()?;
            let out = &mut weights[row * cols..(row + 1) * cols];
            field.timed(|f| {
                let view = RobotView {
                    position: Point::new(r.position.0, r.position.1),
                    planned: Point::new(r.planned.0, r.planned.1),
                    available: r.available,
                    busy: r.busy,
                    ..f.robot(*i)
                };
                f.valuer().values(&open, &view, out)
            })?;
        }
        let stop = || field.stopped();
        let (_, rows) = {
            let started = std::time::Instant::now();
            let solved = hungarian::max_weight_assignment_until(&weights, free.len(), cols, &stop)
                .map_err(|e| match e {
                    SimError::Cancelled { .. } => super::field::cancelled(),
                    e => e,
                })?;
            field.add_decision_time(started);
            solved
        };
        let mut awards: Vec<(f64, usize, usize)> = rows
            .into_iter()
            .enumerate()
            .filter_map(|(row, col)| col.map(|p| (weights[row * cols + p], row, p)))
            .filter(|&(w, ..)| w > 0.0)
            .collect();
        awards.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        self.award(field, &open, &free, &awards)
    }

    /// The `awards` (value, row into `free`, position into `open`) sent most valued first
    /// while the budget lasts. Returns the tasks awarded.
    fn award(
        &mut self,
        field: &mut Field<'_>,
        open: &super::value::OpenTasks,
        free: &[(usize, Report)],
        awards: &[(f64, usize, usize)],
    ) -> Result<usize, SimError> {
        let mut claimed = 0;
        for &(_, row, p) in awards {
            if field.budget_left() == Some(0) {
                break;
            }
            let i = free[row].0;
            let award = Award {
                robot: free[row].1.robot,
                tasks: &[open.views()[p].id.0],
            };
            if let Some(delay) = field.unicast(Node::Base, Node::Robot(i), &award)?
                && field.take(i, open, &[p], delay)? == super::field::Taken::Yes
            {
                self.book.award(open.indices()[p], i);
                if let Some(s) = &mut self.seen[i] {
                    s.busy = true;
                }
                claimed += 1;
            }
        }
        Ok(claimed)
    }
}
