//! The sequential single-item (SSI) auction (Lagoudakis et al., RSS 2005; Koenig, Tovey,
//! Lagoudakis et al., AAAI 2006): a round offers the open tasks, each robot bids on the one
//! it values most given the tasks it has already won (its plan), and the best bid overall
//! wins; one task per round.
//!
//! ```
//! use frta_sim::market::auction::{Bid, bid_of, winner};
//! // Robot r values task t at v[r][t]; robot 1 cannot do task 0.
//! let v = [[Some(0.9), Some(0.4)], [None, Some(0.7)]];
//! let bids: Vec<Bid> = (0..2).filter_map(|r| bid_of(r, &[0, 1], |t| v[r][t as usize])).collect();
//! assert_eq!(winner(&bids), Some(Bid { robot: 0, task: 0, value: 0.9 }));
//! ```

/// One robot's bid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bid {
    /// The bidder's index.
    pub robot: usize,
    /// The task (index) it bids on.
    pub task: u32,
    /// What the task is worth to it.
    pub value: f64,
}

impl Bid {
    /// Whether it beats `other`: a higher value; ties to the lower robot index, then the
    /// lower task index (so every run resolves them alike).
    #[must_use]
    pub fn beats(&self, other: &Bid) -> bool {
        self.value > other.value
            || (self.value == other.value && (self.robot, self.task) < (other.robot, other.task))
    }
}

/// The bid of robot `robot` over `tasks` (task indices, in offer order): the task of the
/// largest `value`, the first on ties; `value` is `None` for a task it cannot take (its plan's
/// resource, Eq. 7, or no affinity). `None` when it can take none or values all at 0.
pub fn bid_of(
    robot: usize,
    tasks: &[u32],
    mut value: impl FnMut(u32) -> Option<f64>,
) -> Option<Bid> {
    let mut best: Option<Bid> = None;
    for &task in tasks {
        let Some(v) = value(task) else { continue };
        if v > 0.0 && best.is_none_or(|b| v > b.value) {
            best = Some(Bid {
                robot,
                task,
                value: v,
            });
        }
    }
    best
}

/// The winning bid among `bids` ([`Bid::beats`]).
#[must_use]
pub fn winner(bids: &[Bid]) -> Option<Bid> {
    let mut best: Option<Bid> = None;
    for b in bids {
        if best.is_none_or(|w| b.beats(&w)) {
            best = Some(*b);
        }
    }
    best
}

/// The base station's announcement of the open tasks (their ids).
#[derive(serde::Serialize)]
struct Announcement<'a> {
    tick: u32,
    tasks: &'a [u32],
}

/// A robot's bid, to the base station.
#[derive(serde::Serialize)]
struct BidMessage {
    robot: u32,
    task: u32,
    value: f64,
}

/// The award of tasks to a robot, from the base station.
#[derive(serde::Serialize)]
pub(crate) struct Award<'a> {
    pub(crate) robot: u32,
    pub(crate) tasks: &'a [u32],
}

/// The auction's `rounds` rounds of this tick over `field`, the base station keeping `book`:
/// announce, bid, award, one task a round, while the budget lasts. A bid that needs a retry
/// arrives after its round has closed (it is counted, and lost); an award that needs one
/// reaches its robot that many ticks later. Returns the tasks awarded.
pub(crate) fn run(
    field: &mut super::Field<'_>,
    book: &mut super::book::Book,
    rounds: u32,
) -> Result<usize, crate::SimError> {
    use super::Node;
    book.hear(field);
    let mut claimed = 0;
    for _ in 0..rounds {
        if field.budget_left() == Some(0) {
            break;
        }
        let open = field.offer(book.open(field));
        if open.is_empty() {
            break;
        }
        let ids: Vec<u32> = open.views().iter().map(|t| t.id.0).collect();
        field.broadcast(&Announcement {
            tick: field.tick(),
            tasks: &ids,
        })?;
        let mut bids = Vec::new();
        for i in 0..field.robots() {
            field.check_stop()?;
            if !field.active(i) || !field.hears(Node::Base, Node::Robot(i)) {
                continue;
            }
            let best = field.timed(|f| f.valuer().best_task(&open, &f.robot(i)))?;
            let Some((p, value)) = best else { continue };
            let bid = BidMessage {
                robot: field.robot(i).id.0,
                task: ids[p],
                value,
            };
            if field.unicast(Node::Robot(i), Node::Base, &bid)? == Some(0) {
                bids.push(Bid {
                    robot: i,
                    task: p as u32,
                    value,
                });
            }
        }
        let Some(w) = field.timed(|_| winner(&bids)) else {
            break;
        };
        let p = w.task as usize;
        let award = Award {
            robot: field.robot(w.robot).id.0,
            tasks: &[ids[p]],
        };
        if let Some(delay) = field.unicast(Node::Base, Node::Robot(w.robot), &award)?
            && field.take(w.robot, &open, &[p], delay)? == super::field::Taken::Yes
        {
            book.award(open.indices()[p], w.robot);
            claimed += 1;
        }
    }
    Ok(claimed)
}
