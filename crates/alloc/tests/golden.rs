//! Fixed-seed golden selections: any change in how an allocator consumes randomness, or in
//! what it computes, shows up here.

mod common;

use frta_alloc::{Allocator, Fia, Ifis, paper_algorithms};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn run(a: &dyn Allocator, seed: u64) -> Vec<(u32, u32, String)> {
    let (aff, tasks) = common::golden();
    let robot = common::robot(&aff, 0.0, 0.0, 150);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    a.select(&robot, &tasks, &mut rng)
        .expect("valid views")
        .picks
        .iter()
        .map(|p| (p.task.0, p.cost, format!("{:.6}", p.capability)))
        .collect()
}

#[test]
fn golden_selections() {
    let mut got = String::new();
    // The paper's six, then the greedy readings of FIA and IFIS (spec §6.5, §6.6).
    let mut all = paper_algorithms();
    all.push(Box::new(Fia::greedy()));
    all.push(Box::new(Ifis::greedy()));
    for a in all {
        for seed in [1u64, 2, 3] {
            got.push_str(&format!(
                "{} {seed}: {:?}\n",
                a.name(),
                run(a.as_ref(), seed)
            ));
        }
    }
    let want = include_str!("golden.txt");
    assert_eq!(got, want, "golden selections changed:\n{got}");
}
