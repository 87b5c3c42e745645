//! The allocators' hot path performs no heap allocation once its buffers are warm: a run's
//! worth of visits of every paper algorithm, counted by a counting global allocator.
#![cfg(feature = "testing")]

use frta_alloc::testing::{Situation, random_situation};
use frta_alloc::{Selection, Workspace, paper_algorithms};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

#[global_allocator]
static GLOBAL: frta_testkit::CountingAlloc = frta_testkit::CountingAlloc;

#[test]
fn visits_do_not_allocate_after_warm_up() {
    let mut cases = ChaCha8Rng::seed_from_u64(5);
    let situations: Vec<Situation> = (0..400).map(|_| random_situation(&mut cases)).collect();
    let biggest = situations
        .iter()
        .max_by_key(|s| s.tasks.len())
        .expect("non-empty")
        .clone();
    for alloc in paper_algorithms() {
        let mut ws = Workspace::new();
        let mut out = Selection::new();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // Warm-up: the largest candidate set, twice (buffers and the fuzzy engines' scratch).
        for _ in 0..2 {
            alloc
                .select_into(
                    &biggest.robot(),
                    &biggest.tasks,
                    &mut rng,
                    &mut ws,
                    &mut out,
                )
                .expect("valid");
        }
        out.picks.reserve(64);
        let before = frta_testkit::allocations();
        let mut picked = 0;
        for s in &situations {
            alloc
                .select_into(&s.robot(), &s.tasks, &mut rng, &mut ws, &mut out)
                .expect("valid");
            picked += out.len();
        }
        let n = frta_testkit::allocations() - before;
        assert_eq!(
            n,
            0,
            "{} allocated {n} times in {} visits",
            alloc.name(),
            situations.len()
        );
        assert!(
            picked > 0,
            "{} picked nothing: the visits must do real work",
            alloc.name()
        );
    }
    let b = frta_testkit::allocations();
    drop(std::hint::black_box(vec![0u8; 32]));
    assert!(frta_testkit::allocations() > b, "the counter works");
}
