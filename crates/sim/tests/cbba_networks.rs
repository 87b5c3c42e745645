//! CBBA on networks that are not complete: a line, a ring and random geometric graphs, each
//! robot hearing only its neighbours. With scores that do not depend on the path, converged
//! CBBA is the sequential greedy assignment (Choi, Brunet and How, IEEE T-RO 2009, Theorem 1:
//! within the number of assigned tasks times the network's diameter rounds). The consensus
//! table's timestamp rules are what carry a winner's news across robots that do not hear it
//! directly: a variant that ignores them must fail here (on a complete network it cannot).

mod common;
use common::Fixed;
use frta_sim::market::cbba::{Agent, BruteForce};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// The sequential greedy: the largest value among the robots with room and the tasks left,
/// until none is left (ties to the lower robot, then the lower task).
fn greedy(v: &[Vec<f64>], limit: usize) -> Vec<Option<usize>> {
    let (n, m) = (v.len(), v[0].len());
    let mut winners = vec![None; m];
    let mut room = vec![limit; n];
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for r in (0..n).filter(|&r| room[r] > 0) {
            for t in (0..m).filter(|&t| winners[t].is_none()) {
                let x = v[r][t];
                if x > 0.0 && best.is_none_or(|(b, _, _)| x > b) {
                    best = Some((x, r, t));
                }
            }
        }
        let Some((_, r, t)) = best else { break };
        winners[t] = Some(r);
        room[r] -= 1;
    }
    winners
}

/// Who hears whom.
type Graph = Vec<Vec<usize>>;

fn line(n: usize) -> Graph {
    (0..n)
        .map(|i| {
            [i.wrapping_sub(1), i + 1]
                .into_iter()
                .filter(|&j| j < n)
                .collect()
        })
        .collect()
}

fn ring(n: usize) -> Graph {
    (0..n).map(|i| vec![(i + n - 1) % n, (i + 1) % n]).collect()
}

/// Points in the unit square joined within `radius`; `None` unless connected and not
/// complete.
fn geometric(n: usize, radius: f64, rng: &mut ChaCha8Rng) -> Option<Graph> {
    let p: Vec<(f64, f64)> = (0..n).map(|_| (uniform(rng), uniform(rng))).collect();
    let near = |a: usize, b: usize| (p[a].0 - p[b].0).hypot(p[a].1 - p[b].1) <= radius;
    let g: Graph = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && near(i, j)).collect())
        .collect();
    let complete = g.iter().all(|e| e.len() == n - 1);
    (diameter(&g).is_some() && !complete).then_some(g)
}

/// The longest shortest path, `None` if not connected.
fn diameter(g: &Graph) -> Option<usize> {
    let n = g.len();
    let mut worst = 0;
    for s in 0..n {
        let mut d = vec![usize::MAX; n];
        d[s] = 0;
        let mut queue = std::collections::VecDeque::from([s]);
        while let Some(u) = queue.pop_front() {
            for &w in &g[u] {
                if d[w] == usize::MAX {
                    d[w] = d[u] + 1;
                    queue.push_back(w);
                }
            }
        }
        worst = worst.max(*d.iter().max()?);
        if worst == usize::MAX {
            return None;
        }
    }
    Some(worst)
}

/// CBBA over `g` until every bundle has stayed the same for longer than the diameter (or
/// a bound of rounds): the winner of each task.
fn cbba(v: &[Vec<f64>], limit: usize, g: &Graph, blind: bool) -> Vec<Option<usize>> {
    let (n, m) = (v.len(), v[0].len());
    let mut scores = Fixed(v.to_vec());
    let candidates: Vec<u32> = (0..m as u32).collect();
    let mut agents: Vec<Agent> = (0..n)
        .map(|i| {
            let a = Agent::new(i, m, n);
            if blind {
                a.ignoring_third_party_stamps()
            } else {
                a
            }
        })
        .collect();
    let d = diameter(g).expect("connected") as u32;
    // Choi et al.: at most (assigned tasks) x diameter rounds; twice that, and more.
    let bound = 2 * (m as u64) * u64::from(d.max(1)) + 50;
    for now in 1..=bound {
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
            for &k in &g[i] {
                a.receive(&messages[k], now);
            }
            a.release_outbid();
        }
        if agents.iter().all(|a| a.stable_rounds() > d + 2) {
            break;
        }
    }
    let mut winners = vec![None; m];
    for (i, a) in agents.iter().enumerate() {
        for &t in a.bundle() {
            if winners[t as usize].is_some() {
                // Two bundles hold it: not converged to an assignment.
                return vec![Some(usize::MAX); m];
            }
            winners[t as usize] = Some(i);
        }
    }
    winners
}

/// The cases: (values, bundle limit, graph, its kind).
fn cases() -> Vec<(Vec<Vec<f64>>, usize, Graph, &'static str)> {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut out = Vec::new();
    while out.len() < 300 {
        let n = 3 + (rng.next_u64() % 6) as usize;
        let m = 2 + (rng.next_u64() % 10) as usize;
        let limit = 1 + (rng.next_u64() % 3) as usize;
        let v: Vec<Vec<f64>> = (0..n)
            .map(|_| (0..m).map(|_| uniform(&mut rng)).collect())
            .collect();
        let (g, kind) = match out.len() % 3 {
            0 => (line(n), "line"),
            1 if n > 3 => (ring(n), "ring"),
            1 => (line(n), "line"),
            _ => match geometric(n, 0.5, &mut rng) {
                Some(g) => (g, "geometric"),
                None => continue,
            },
        };
        out.push((v, limit, g, kind));
    }
    out
}

#[test]
fn converged_cbba_is_the_greedy_on_networks_that_are_not_complete() {
    for (case, (v, limit, g, kind)) in cases().iter().enumerate() {
        assert_eq!(
            cbba(v, *limit, g, false),
            greedy(v, *limit),
            "case {case}: {kind} of {} robots, {} tasks, bundles of {limit}",
            v.len(),
            v[0].len()
        );
    }
}

#[test]
fn a_cbba_that_ignores_third_party_timestamps_fails_it() {
    let all = cases();
    let matched = all
        .iter()
        .filter(|(v, limit, g, _)| cbba(v, *limit, g, true) == greedy(v, *limit))
        .count();
    println!(
        "the defective variant matches the greedy in {matched} of {}",
        all.len()
    );
    assert!(
        matched < all.len() * 9 / 10,
        "the defective variant matched {matched} of {}: the check has no teeth",
        all.len()
    );
}
