//! The conformance suite every allocator must pass (feature `testing`).
//!
//! [`check`] runs an allocator on many random, seeded situations and verifies the contract of
//! [`Allocator`]: picks are a subset of the candidates without duplicates, no zero-affinity
//! task (Eq. 5), total cost within the available resource (Eq. 7), the per-visit limit, the
//! same RNG state gives the same selection (with fresh or reused buffers), and a non-empty
//! name. Use it in your own tests when you write a new allocator:
//!
//! ```
//! frta_alloc::testing::check(&frta_alloc::Frta::new(), 100, 1).expect("FRTA conforms");
//! ```

use std::fmt;

use frta_token::{RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::{AffinityTable, Allocator, Point, RobotView, Selection, TaskView, Workspace};

/// A broken contract.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// The case number (reproducible from the seed).
    pub case: usize,
    /// The property broken.
    pub property: &'static str,
    /// What happened.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "case {}: {}: {}", self.case, self.property, self.detail)
    }
}

impl std::error::Error for Violation {}

/// One random situation: the holder and the unallocated tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct Situation {
    /// The robot's affinity per target type.
    pub affinity: Vec<f64>,
    /// Its position.
    pub position: Point,
    /// Its planned position.
    pub planned: Point,
    /// Its available resource.
    pub available: u32,
    /// Whether it has scheduled work.
    pub busy: bool,
    /// The candidates, in token order.
    pub tasks: Vec<TaskView>,
}

impl Situation {
    /// The robot view of this situation.
    #[must_use]
    pub fn robot(&self) -> RobotView<'_> {
        RobotView {
            id: RobotId(0),
            position: self.position,
            planned: self.planned,
            available: self.available,
            busy: self.busy,
            affinity: &self.affinity,
        }
    }
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    frta_rng::uniform01(rng)
}

fn below(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    frta_rng::index_from_bits(rng.next_u64(), n)
}

/// A random situation: up to 60 tasks in a world of up to 750 x 750, affinities from the
/// paper's table or random (zeros included), any resource from 0 to 1 000 ticks.
#[must_use]
pub fn random_situation(rng: &mut ChaCha8Rng) -> Situation {
    let table = AffinityTable::paper();
    let affinity = match below(rng, 3) {
        0 => {
            let a = below(rng, 4) as usize;
            let b = below(rng, 4) as usize;
            table
                .robot_affinity(&[a, b])
                .unwrap_or_else(|_| vec![1.0; 4])
        }
        1 => (0..4)
            .map(|_| if below(rng, 3) == 0 { 0.0 } else { unit(rng) })
            .collect(),
        _ => vec![0.0, 0.0, 0.0, 1.0],
    };
    let w = 10.0 + 740.0 * unit(rng);
    let point = |rng: &mut ChaCha8Rng| Point::new((w * unit(rng)).round(), (w * unit(rng)).round());
    let n = below(rng, 61) as u32;
    let tasks = (0..n)
        .map(|k| TaskView {
            id: TaskId(1000 + 3 * k),
            position: point(rng),
            target_type: below(rng, 4) as usize,
            execution_ticks: below(rng, 21) as u32,
            stimulus: if below(rng, 4) == 0 { 0.6 } else { unit(rng) },
        })
        .collect();
    let position = point(rng);
    let planned = if below(rng, 2) == 0 {
        position
    } else {
        point(rng)
    };
    Situation {
        affinity,
        position,
        planned,
        available: below(rng, 1001) as u32,
        busy: below(rng, 2) == 0,
        tasks,
    }
}

/// Checks `alloc` on `cases` random situations derived from `seed`.
///
/// # Errors
/// The first [`Violation`] found.
pub fn check(alloc: &dyn Allocator, cases: usize, seed: u64) -> Result<(), Violation> {
    let fail = |case, property, detail: String| {
        Err(Violation {
            case,
            property,
            detail,
        })
    };
    if alloc.name().trim().is_empty() {
        return fail(0, "non-empty name", "name() is empty".into());
    }
    let mut cases_rng = ChaCha8Rng::seed_from_u64(seed);
    let mut reused = Workspace::new();
    let mut out = Selection::new();
    for case in 0..cases {
        let sit = random_situation(&mut cases_rng);
        let robot = sit.robot();
        let draw_seed = cases_rng.next_u64();
        let mut rng = ChaCha8Rng::seed_from_u64(draw_seed);
        let sel = match alloc.select(&robot, &sit.tasks, &mut rng) {
            Ok(s) => s,
            Err(e) => return fail(case, "valid views are accepted", e.to_string()),
        };
        for (k, p) in sel.picks.iter().enumerate() {
            let Some(t) = sit.tasks.iter().find(|t| t.id == p.task) else {
                return fail(
                    case,
                    "picks are candidates",
                    format!("{} is not a candidate", p.task),
                );
            };
            if sel.picks[..k].iter().any(|q| q.task == p.task) {
                return fail(
                    case,
                    "no duplicate picks",
                    format!("{} picked twice", p.task),
                );
            }
            if sit.affinity[t.target_type] <= 0.0 {
                return fail(
                    case,
                    "no zero-affinity task (Eq. 5)",
                    format!("{} has affinity 0", p.task),
                );
            }
            if !(0.0..=1.0).contains(&p.capability) {
                return fail(
                    case,
                    "capability in [0, 1]",
                    format!("{}: {}", p.task, p.capability),
                );
            }
        }
        if sel.total_cost() > u64::from(sit.available) {
            return fail(
                case,
                "total cost within the available resource (Eq. 7)",
                format!("{} > {}", sel.total_cost(), sit.available),
            );
        }
        if let Some(m) = alloc.max_picks()
            && sel.len() > m
        {
            return fail(
                case,
                "per-visit limit",
                format!("{} picks > {m}", sel.len()),
            );
        }
        let mut again = ChaCha8Rng::seed_from_u64(draw_seed);
        if let Err(e) = alloc.select_into(&robot, &sit.tasks, &mut again, &mut reused, &mut out) {
            return fail(case, "valid views are accepted", e.to_string());
        }
        if out != sel {
            return fail(
                case,
                "same seed, same selection (reused buffers too)",
                format!("{:?} vs {:?}", sel.picks, out.picks),
            );
        }
    }
    Ok(())
}
