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

/// Every named allocator, with its pruning on, and some variants of cost basis and test.
fn indexed_allocators() -> Vec<Box<dyn Allocator>> {
    let mut v: Vec<Box<dyn Allocator>> = pairs().into_iter().map(|p| p.0).collect();
    v.push(Box::new(Fia::greedy()));
    v.push(Box::new(Ifis::greedy()));
    v.push(Box::new(
        Sal::builder().evaluate_once(true).build().expect("valid"),
    ));
    v.push(Box::new(
        Frta::builder().prune(false).build().expect("valid"),
    ));
    v
}

/// The index over `tasks` minus every `drop`-th one (from both), orders kept increasing.
fn indexed(
    tasks: &[frta_alloc::TaskView],
    drop: usize,
) -> (Vec<frta_alloc::TaskView>, frta_alloc::TaskIndex) {
    let mut index = frta_alloc::TaskIndex::new(750.0, 750.0, tasks.len()).expect("valid");
    let mut kept = Vec::new();
    for (o, t) in tasks.iter().enumerate() {
        index.insert(o as u32, *t).expect("inside");
        kept.push((o, *t));
    }
    if drop > 1 {
        for (o, _) in kept.iter().filter(|(o, _)| o % drop == 0) {
            assert!(index.remove(*o as u32).is_some());
        }
        kept.retain(|(o, _)| o % drop != 0);
    }
    (kept.into_iter().map(|e| e.1).collect(), index)
}

/// `select_with_index` gives `select_into`'s selection, draw for draw, with the same number
/// of capability evaluations: on the conformance suite's random situations and on crowded
/// worlds of up to 3 000 tasks.
#[test]
fn the_index_selects_as_the_candidate_list() {
    let mut cases = ChaCha8Rng::seed_from_u64(78);
    for alg in indexed_allocators() {
        let (mut wa, mut wb) = (Workspace::new(), Workspace::new());
        let (mut a, mut b) = (Selection::new(), Selection::new());
        for case in 0..1200 {
            let mut sit = random_situation(&mut cases);
            if case % 3 == 0 {
                // Crowded: many tasks, some shared positions and zero costs.
                let n = 500 + (cases.next_u64() % 2500) as u32;
                sit.tasks = (0..n)
                    .map(|k| frta_alloc::TaskView {
                        id: frta_alloc::TaskId(7 * k + 1),
                        position: frta_alloc::Point::new(
                            (cases.next_u64() % 751) as f64,
                            if k % 50 == 0 {
                                sit.planned.y
                            } else {
                                (cases.next_u64() % 751) as f64
                            },
                        ),
                        target_type: (cases.next_u64() % 4) as usize,
                        execution_ticks: (cases.next_u64() % 15) as u32,
                        stimulus: 0.6,
                    })
                    .collect();
            }
            let (cands, index) = indexed(&sit.tasks, 1 + (case % 4));
            let robot = sit.robot();
            let seed = cases.next_u64();
            let (ea, eb) = (wa.evaluations(), wb.evaluations());
            alg.select_into(
                &robot,
                &cands,
                &mut ChaCha8Rng::seed_from_u64(seed),
                &mut wa,
                &mut a,
            )
            .expect("valid");
            alg.select_with_index(
                &robot,
                &cands,
                &index,
                &mut ChaCha8Rng::seed_from_u64(seed),
                &mut wb,
                &mut b,
            )
            .expect("valid");
            assert_eq!(a, b, "{} case {case}", alg.name());
            assert_eq!(
                wa.evaluations() - ea,
                wb.evaluations() - eb,
                "{} case {case}",
                alg.name()
            );
        }
    }
}

/// An index that does not hold the candidates is refused, not trusted.
#[test]
fn a_stale_index_is_refused() {
    let mut cases = ChaCha8Rng::seed_from_u64(5);
    let sit = loop {
        let s = random_situation(&mut cases);
        if s.tasks.len() > 3 {
            break s;
        }
    };
    let (_, index) = indexed(&sit.tasks, 2);
    let e = Frta::new()
        .select_with_index(
            &sit.robot(),
            &sit.tasks,
            &index,
            &mut ChaCha8Rng::seed_from_u64(1),
            &mut Workspace::new(),
            &mut Selection::new(),
        )
        .expect_err("refused");
    assert!(e.to_string().contains("index"), "{e}");
}
