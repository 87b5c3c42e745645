//! The market protocols' algorithms against independent implementations, where the two agree
//! by definition: the assignment against `pathfinding`'s Kuhn-Munkres (integer weights) and
//! brute force; CBBA against `kefli`'s (scores that do not depend on the path, everyone
//! hearing everyone, no resource limit); the auction against a plain sequential greedy.

mod common;
use common::Fixed;
use frta_sim::market::auction::{Bid, bid_of, winner};
use frta_sim::market::cbba::{Agent, BruteForce};
use frta_sim::market::hungarian::max_weight_assignment;
use pathfinding::matrix::Matrix;
use pathfinding::prelude::kuhn_munkres;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn below(rng: &mut ChaCha8Rng, n: u64) -> usize {
    (rng.next_u64() % n) as usize
}

/// Capabilities scaled to integers: weights `round(c x 10^6)`.
const SCALE: f64 = 1e6;

#[test]
fn the_assignment_is_kuhn_munkres_on_integer_weights() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for case in 0..300 {
        let (rows, cols) = (1 + below(&mut rng, 12), 1 + below(&mut rng, 12));
        let ints: Vec<i64> = (0..rows * cols)
            .map(|_| (uniform(&mut rng) * SCALE).round() as i64)
            .collect();
        let w: Vec<f64> = ints.iter().map(|&x| x as f64).collect();
        let (total, picks) = max_weight_assignment(&w, rows, cols).expect("valid");
        // pathfinding wants rows <= columns: the transposed matrix otherwise.
        let (theirs, _) = if rows <= cols {
            kuhn_munkres(&Matrix::from_vec(rows, cols, ints.clone()).expect("shape"))
        } else {
            let t: Vec<i64> = (0..cols)
                .flat_map(|c| (0..rows).map(move |r| (r, c)))
                .map(|(r, c)| ints[r * cols + c])
                .collect();
            kuhn_munkres(&Matrix::from_vec(cols, rows, t).expect("shape"))
        };
        assert_eq!(total as i64, theirs, "case {case}: {rows} x {cols}");
        // A valid assignment: min(rows, cols) pairs, no column twice.
        let cols_used: Vec<usize> = picks.iter().flatten().copied().collect();
        assert_eq!(cols_used.len(), rows.min(cols));
        let mut sorted = cols_used.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), cols_used.len(), "case {case}: a column twice");
    }
}

/// The best total over every injective assignment of rows to columns (rows <= columns).
fn brute_force(w: &[f64], rows: usize, cols: usize) -> f64 {
    fn go(w: &[f64], r: usize, rows: usize, cols: usize, used: &mut Vec<bool>) -> f64 {
        if r == rows {
            return 0.0;
        }
        let mut best = f64::NEG_INFINITY;
        for c in 0..cols {
            if !used[c] {
                used[c] = true;
                best = best.max(w[r * cols + c] + go(w, r + 1, rows, cols, used));
                used[c] = false;
            }
        }
        best
    }
    go(w, 0, rows, cols, &mut vec![false; cols])
}

#[test]
fn the_assignment_is_the_brute_force_optimum_up_to_8_by_8() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for case in 0..400 {
        let (rows, cols) = (1 + below(&mut rng, 8), 1 + below(&mut rng, 8));
        let w: Vec<f64> = (0..rows * cols).map(|_| uniform(&mut rng)).collect();
        let (total, _) = max_weight_assignment(&w, rows, cols).expect("valid");
        let best = if rows <= cols {
            brute_force(&w, rows, cols)
        } else {
            let t: Vec<f64> = (0..cols)
                .flat_map(|c| (0..rows).map(move |r| (r, c)))
                .map(|(r, c)| w[r * cols + c])
                .collect();
            brute_force(&t, cols, rows)
        };
        assert!(
            (total - best).abs() < 1e-9,
            "case {case}: {total} vs {best}"
        );
    }
}

#[test]
fn a_deliberately_greedy_assignment_fails_the_brute_force_check() {
    // The check has teeth: row by row, each taking its best free column, is not optimal.
    let w = [0.9, 0.8, 0.85, 0.1];
    let greedy = 0.9 + 0.1;
    assert!((brute_force(&w, 2, 2) - greedy).abs() > 1e-9);
    let (total, _) = max_weight_assignment(&w, 2, 2).expect("valid");
    assert!((total - 1.65).abs() < 1e-12);
}

#[test]
fn the_auction_is_sequential_greedy_over_the_same_valuations() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for case in 0..300 {
        let (n, m) = (1 + below(&mut rng, 6), below(&mut rng, 10));
        // Some pairs cannot be taken (None), as a robot without affinity or resource.
        let v: Vec<Vec<Option<f64>>> = (0..n)
            .map(|_| {
                (0..m)
                    .map(|_| (below(&mut rng, 5) > 0).then(|| uniform(&mut rng)))
                    .collect()
            })
            .collect();
        // The auction: rounds of bids on the open tasks, the best bid wins.
        let mut open: Vec<u32> = (0..m as u32).collect();
        let mut auction = Vec::new();
        loop {
            let bids: Vec<Bid> = (0..n)
                .filter_map(|r| bid_of(r, &open, |t| v[r][t as usize]))
                .collect();
            let Some(w) = winner(&bids) else { break };
            auction.push((w.robot, w.task));
            open.retain(|&t| t != w.task);
        }
        // Greedy: the best remaining (robot, task) pair, ties to the lower robot then task.
        let mut left: Vec<bool> = vec![true; m];
        let mut greedy = Vec::new();
        loop {
            let mut best: Option<(f64, usize, usize)> = None;
            for (r, row) in v.iter().enumerate() {
                for (t, x) in row.iter().enumerate() {
                    if let Some(x) = *x
                        && left[t]
                        && x > 0.0
                        && best.is_none_or(|(b, br, bt)| x > b || (x == b && (r, t) < (br, bt)))
                    {
                        best = Some((x, r, t));
                    }
                }
            }
            let Some((_, r, t)) = best else { break };
            greedy.push((r, t as u32));
            left[t] = false;
        }
        assert_eq!(auction, greedy, "case {case}");
    }
}

/// Our CBBA over `v` with bundles of `limit`, everyone hearing everyone: the converged
/// winner of each task.
fn ours(v: &[Vec<f64>], limit: usize) -> Vec<Option<usize>> {
    let (n, m) = (v.len(), v[0].len());
    let mut scores = Fixed(v.to_vec());
    let candidates: Vec<u32> = (0..m as u32).collect();
    let mut agents: Vec<Agent> = (0..n).map(|i| Agent::new(i, m, n)).collect();
    for now in 1..=200u64 {
        for a in &mut agents {
            a.build(
                limit,
                &mut BruteForce {
                    scores: &mut scores,
                    candidates: &candidates,
                },
            );
        }
        let messages: Vec<_> = agents.iter_mut().map(|a| a.message(now)).collect();
        for (i, a) in agents.iter_mut().enumerate() {
            for (k, msg) in messages.iter().enumerate() {
                if k != i {
                    a.receive(msg, now);
                }
            }
            a.release_outbid();
        }
        if agents.iter().all(|a| a.stable_rounds() >= 3) {
            break;
        }
    }
    let mut winners = vec![None; m];
    for (i, a) in agents.iter().enumerate() {
        for &t in a.bundle() {
            assert!(winners[t as usize].is_none(), "task {t} in two bundles");
            winners[t as usize] = Some(i);
        }
    }
    winners
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct KTask(usize);

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct KAgent(usize);

struct KScore(Vec<Vec<f64>>);

impl kefli::CostFunction<KTask, KAgent> for KScore {
    fn calculate_cost(
        &self,
        agent: KAgent,
        task: &KTask,
        _: &kefli::AssignmentContext<KTask, KAgent>,
    ) -> f64 {
        self.0[agent.0][task.0]
    }
}

/// kefli's CBBA over the same scores: each agent broadcasts its own bundle's bids to all;
/// the converged winner of each task.
fn theirs(v: &[Vec<f64>], limit: usize) -> Vec<Option<usize>> {
    let (n, m) = (v.len(), v[0].len());
    let tasks: Vec<KTask> = (0..m).map(KTask).collect();
    let mut agents: Vec<_> = (0..n)
        .map(|i| {
            kefli::CBBA::new(
                KAgent(i),
                KScore(v.to_vec()),
                tasks.clone(),
                Some(kefli::AuctionConfig::cbba(limit)),
            )
        })
        .collect();
    let mut last = Vec::new();
    for _ in 0..200 {
        for a in &mut agents {
            a.bundle_construction_phase().expect("builds");
        }
        let messages: Vec<_> = agents
            .iter()
            .map(|a| {
                let mine: std::collections::HashMap<KTask, f64> = a
                    .get_bundle()
                    .tasks()
                    .iter()
                    .map(|t| (t.clone(), a.get_winning_bids()[t]))
                    .collect();
                kefli::ConsensusMessage::WinningBids {
                    agent_id: a.get_agent_id(),
                    bids: mine,
                }
            })
            .collect();
        for (i, a) in agents.iter_mut().enumerate() {
            let others: Vec<_> = messages
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != i)
                .map(|(_, msg)| msg.clone())
                .collect();
            // Twice: kefli's release sets the winning bid of the task it was outbid on to 0
            // (forgetting the bid that outbid it, so it would bid on it again every round);
            // the second pass learns that bid again. Nothing else changes: every other bid
            // is already as high.
            a.conflict_resolution_phase(others.clone())
                .expect("resolves");
            a.conflict_resolution_phase(others).expect("resolves");
        }
        let now: Vec<Vec<KTask>> = agents
            .iter()
            .map(|a| a.get_bundle().tasks().to_vec())
            .collect();
        if now == last {
            break;
        }
        last = now;
    }
    let mut winners = vec![None; m];
    for (i, a) in agents.iter().enumerate() {
        for t in a.get_bundle().tasks() {
            winners[t.0] = Some(i);
        }
    }
    winners
}

/// The sequential greedy assignment with at most `limit` tasks a robot: the best remaining
/// (robot, task) pair first, ties to the lower robot, then task. CBBA converges to it when
/// scores do not depend on the path (Choi et al., Theorem 1).
fn greedy(v: &[Vec<f64>], limit: usize) -> Vec<Option<usize>> {
    let (n, m) = (v.len(), v[0].len());
    let (mut winners, mut load) = (vec![None; m], vec![0usize; n]);
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for (r, row) in v.iter().enumerate() {
            for (t, &x) in row.iter().enumerate() {
                if load[r] < limit
                    && winners[t].is_none()
                    && best.is_none_or(|(b, br, bt)| x > b || (x == b && (r, t) < (br, bt)))
                {
                    best = Some((x, r, t));
                }
            }
        }
        let Some((_, r, t)) = best else { break };
        winners[t] = Some(r);
        load[r] += 1;
    }
    winners
}

fn total(v: &[Vec<f64>], winners: &[Option<usize>]) -> f64 {
    winners
        .iter()
        .enumerate()
        .filter_map(|(t, w)| w.map(|r| v[r][t]))
        .sum()
}

#[test]
fn cbba_converges_to_kefli_s_assignment() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for case in 0..300 {
        let (n, m) = (2 + below(&mut rng, 4), 2 + below(&mut rng, 7));
        let limit = 1 + below(&mut rng, 2);
        let v: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..m).map(|_| 0.05 + 0.9 * uniform(&mut rng)).collect())
            .collect();
        let a = ours(&v, limit);
        // Ours is CBBA's fixed point, the greedy assignment.
        assert_eq!(
            a,
            greedy(&v, limit),
            "case {case}: ours against the greedy assignment"
        );
        let b = theirs(&v, limit);
        // Distinct random scores leave no tie to break: the assignments themselves agree
        // (where they did not, the totals would have to).
        if a != b {
            assert!(
                (total(&v, &a) - total(&v, &b)).abs() < 1e-12,
                "case {case}: {a:?} ({}) vs kefli {b:?} ({})",
                total(&v, &a),
                total(&v, &b)
            );
        }
        assert_eq!(a, b, "case {case}");
    }
}

#[test]
fn a_deliberately_broken_consensus_disagrees_with_kefli() {
    // The check has teeth: robots that never hear each other keep their own greedy bundles,
    // which double-book tasks kefli's consensus gives to one robot.
    let v = vec![vec![0.9, 0.5], vec![0.8, 0.6]];
    let (n, m) = (2, 2);
    let mut scores = Fixed(v.clone());
    let candidates: Vec<u32> = (0..m as u32).collect();
    let mut agents: Vec<Agent> = (0..n).map(|i| Agent::new(i, m, n)).collect();
    for a in &mut agents {
        a.build(
            1,
            &mut BruteForce {
                scores: &mut scores,
                candidates: &candidates,
            },
        );
    }
    let deaf: Vec<Option<usize>> = (0..m)
        .map(|t| agents.iter().position(|a| a.bundle().contains(&(t as u32))))
        .collect();
    assert_ne!(deaf, theirs(&v, 1));
    assert_eq!(ours(&v, 1), theirs(&v, 1));
}
