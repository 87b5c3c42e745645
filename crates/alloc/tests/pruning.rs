//! Pruning never changes a selection: pruned and unpruned allocators agree on random
//! situations (robot speeds from 0.25 to 4 among them), and the pruned ones evaluate fewer
//! capabilities.
#![cfg(feature = "testing")]

use frta_alloc::testing::random_situation;
use frta_alloc::{Allocator, CostModel, Fcfs, Fia, Frta, Ifis, Lal, Sal, Selection, Workspace};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

fn pairs() -> Vec<(Box<dyn Allocator>, Box<dyn Allocator>)> {
    macro_rules! both {
        ($b:expr) => {
            (
                Box::new($b.build().expect("valid")) as Box<dyn Allocator>,
                Box::new($b.prune(false).build().expect("valid")) as Box<dyn Allocator>,
            )
        };
    }
    vec![
        both!(Frta::builder()),
        both!(Frta::builder().evaluate_once(true)),
        both!(Sal::builder()),
        both!(Lal::builder()),
        both!(Fcfs::builder()),
        both!(Fia::builder()),
        both!(Ifis::builder()),
        both!(Sal::builder().cost_model(CostModel::without_offsets())),
        both!(Fcfs::builder().cost_model(CostModel {
            busy_ticks: 5,
            turn_ticks: 0,
        })),
    ]
}

#[test]
fn pruned_and_unpruned_select_the_same() {
    let mut cases = ChaCha8Rng::seed_from_u64(77);
    let mut saved = 0u64;
    let mut total = 0u64;
    for (pruned, full) in pairs() {
        let (mut wa, mut wb) = (Workspace::new(), Workspace::new());
        let (mut a, mut b) = (Selection::new(), Selection::new());
        for case in 0..1500 {
            let sit = random_situation(&mut cases);
            let robot = sit.robot();
            let seed = cases.next_u64();
            pruned
                .select_into(
                    &robot,
                    &sit.tasks,
                    &mut ChaCha8Rng::seed_from_u64(seed),
                    &mut wa,
                    &mut a,
                )
                .expect("valid");
            full.select_into(
                &robot,
                &sit.tasks,
                &mut ChaCha8Rng::seed_from_u64(seed),
                &mut wb,
                &mut b,
            )
            .expect("valid");
            assert_eq!(a, b, "{} case {case}", pruned.name());
        }
        assert!(wa.evaluations() <= wb.evaluations());
        saved += wb.evaluations() - wa.evaluations();
        total += wb.evaluations();
    }
    assert!(
        saved * 10 > total,
        "pruning should save evaluations: {saved} of {total}"
    );
}
