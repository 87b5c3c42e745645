//! Each algorithm's distinguishing behaviour, pinned.

mod common;

use common::{golden, robot, task};
use frta_alloc::{
    AffinityTable, AllocError, Allocator, Capability, CostModel, Fcfs, Fia, Frta, Ifis, Lal, Point,
    Sal, TaskView,
};
use frta_fuzzy::presets;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// A grid of 40 tasks of type 0 near the origin.
fn many() -> Vec<TaskView> {
    (0..40)
        .map(|k| task(k, f64::from(k % 8) * 12.0, f64::from(k / 8) * 12.0, 0))
        .collect()
}

const A0: [f64; 4] = [1.0, 0.0, 0.3, 0.5];

#[test]
fn lal_takes_at_most_one_task() {
    let tasks = many();
    let r = robot(&A0, 0.0, 0.0, 500);
    for seed in 0..50 {
        let s = Lal::new()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        assert_eq!(s.len(), 1, "seed {seed}");
    }
}

#[test]
fn sal_fills_its_resource_in_one_visit() {
    let tasks = many();
    let r = robot(&A0, 0.0, 0.0, 500);
    for seed in 0..20 {
        let s = Sal::new()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        assert!(s.len() >= 8, "seed {seed}: only {} tasks", s.len());
        assert!(
            s.total_cost() >= 400,
            "seed {seed}: used {} of 500",
            s.total_cost()
        );
        assert!(s.total_cost() < 500, "strict test: R_avail > r");
    }
}

#[test]
fn fcfs_walks_the_token_order() {
    let tasks = many();
    let r = robot(&A0, 0.0, 0.0, 500);
    let pos = |id| tasks.iter().position(|t| t.id == id).expect("candidate");
    for seed in 0..20 {
        let s = Fcfs::new()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        let idx: Vec<usize> = s.tasks().map(pos).collect();
        assert!(
            idx.windows(2).all(|w| w[0] < w[1]),
            "seed {seed}: {idx:?} not in token order"
        );
        assert!(s.len() >= 2);
    }
    // Greedy FCFS takes the first tasks of the token that fit, whatever their distance.
    let greedy = Fcfs::builder()
        .acceptance(frta_alloc::Acceptance::Greedy)
        .build()
        .expect("valid");
    let s = greedy
        .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(0))
        .expect("valid");
    assert_eq!(s.tasks().next(), Some(tasks[0].id));
}

/// FRTA's second pick is evaluated from the first pick's location: its reported capability is
/// the fuzzy system at the distances measured from there, normalised over the remaining tasks.
#[test]
fn frta_re_evaluates_after_its_first_pick() {
    let (aff, tasks) = golden();
    let r = robot(&aff, 0.0, 0.0, 150);
    let cost = CostModel::default();
    let fis = presets::frta();
    for seed in 0..30 {
        let s = Frta::new()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        assert!(s.len() <= 2);
        if s.len() < 2 {
            continue;
        }
        let first = tasks
            .iter()
            .find(|t| t.id == s.picks[0].task)
            .expect("candidate");
        let second = tasks
            .iter()
            .find(|t| t.id == s.picks[1].task)
            .expect("candidate");
        let rest: Vec<&TaskView> = tasks
            .iter()
            .filter(|t| t.id != first.id && aff[t.target_type] > 0.0)
            .collect();
        let d = |t: &TaskView| cost.distance(first.position, t.position, true);
        let dmax = rest.iter().map(|t| d(t)).fold(0.0, f64::max);
        let qmax = rest.iter().map(|t| aff[t.target_type]).fold(0.0, f64::max);
        let want = fis
            .eval_one(&[d(second) / dmax, aff[second.target_type] / qmax])
            .expect("in range");
        assert!((s.picks[1].capability - want).abs() < 1e-12, "seed {seed}");
        assert_eq!(
            s.picks[1].cost,
            cost.cost(first.position, second.position, true, 1.0, 10)
        );
    }
    // With evaluate_once, the second pick keeps its capability from the visit's start.
    let once = Frta::builder().evaluate_once(true).build().expect("valid");
    let mut differs = false;
    for seed in 0..30 {
        let a = Frta::new()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        let b = once
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        differs |= a != b;
    }
    assert!(differs, "re-evaluation must change some selections");
}

/// In their greedy reading, FIA and IFIS take the affordable candidate of highest capability
/// first, whatever the seed.
#[test]
fn greedy_fia_and_ifis_take_the_most_capable_first() {
    let (aff, tasks) = golden();
    let r = robot(&aff, 0.0, 0.0, 150);
    let cost = CostModel::default();
    let fia = presets::fia();
    let ifis = presets::ifis();
    let j: Vec<&TaskView> = tasks.iter().filter(|t| aff[t.target_type] > 0.0).collect();
    let d = |t: &TaskView| cost.distance(Point::new(0.0, 0.0), t.position, false);
    let dmax = j.iter().map(|t| d(t)).fold(0.0, f64::max);
    let cap = |e: &dyn Fn(&[f64]) -> f64, t: &TaskView| e(&[d(t) / dmax, aff[t.target_type]]);
    let best = |e: &dyn Fn(&[f64]) -> f64| {
        j.iter()
            .copied()
            .max_by(|a, b| cap(e, a).total_cmp(&cap(e, b)))
            .expect("non-empty")
            .id
    };
    let fia_eval = |x: &[f64]| fia.eval_one(x).expect("in range");
    let ifis_eval = |x: &[f64]| ifis.eval_one(x).expect("in range");
    for seed in 0..10 {
        let s = Fia::greedy()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        assert_eq!(s.picks[0].task, best(&fia_eval));
        assert_eq!(s.len(), 2);
        let s = Ifis::greedy()
            .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
            .expect("valid");
        assert_eq!(s.picks[0].task, best(&ifis_eval));
        assert_eq!(s.len(), 2);
    }
}

/// By default FIA and IFIS take a task through the response threshold: a lone affordable
/// candidate of capability `C` is taken with probability `T = s^2 / (s^2 + (1 - C)^2)`, where
/// the greedy reading always takes it.
#[test]
fn fia_and_ifis_take_tasks_through_the_threshold() {
    let aff = [1.0];
    let r = robot(&aff, 0.0, 0.0, 1000);
    let lone = [task(0, 30.0, 40.0, 0)]; // d̂ = 1 (the only distance is the largest), q̂ = 1
    let tendency = |c: f64| 0.36 / (0.36 + (1.0 - c) * (1.0 - c));
    type Case = (Box<dyn Allocator>, Box<dyn Allocator>, f64); // threshold form, greedy form, C
    let cases: [Case; 2] = [
        (
            Box::new(Fia::new()),
            Box::new(Fia::greedy()),
            presets::fia().eval_one(&[1.0, 1.0]).expect("in range"),
        ),
        (
            Box::new(Ifis::new()),
            Box::new(Ifis::greedy()),
            presets::ifis().eval_one(&[1.0, 1.0]).expect("in range"),
        ),
    ];
    let n = 4000;
    for (threshold, greedy, c) in &cases {
        let taken = |a: &dyn Allocator| {
            (0..n)
                .filter(|&seed| {
                    !a.select(&r, &lone, &mut ChaCha8Rng::seed_from_u64(seed))
                        .expect("valid")
                        .is_empty()
                })
                .count()
        };
        let p = tendency(*c);
        let got = taken(threshold.as_ref()) as f64 / n as f64;
        let sd = (p * (1.0 - p) / n as f64).sqrt();
        assert!(
            (got - p).abs() < 4.0 * sd,
            "{}: taken {got}, tendency {p} (C = {c})",
            threshold.name()
        );
        assert!(p < 0.9, "the case must tell the readings apart");
        assert_eq!(taken(greedy.as_ref()), n as usize, "{}", greedy.name());
    }
}

/// The threshold default walks the list sorted by tendency, so with several candidates the
/// first pick is not always the most capable one; IFIS re-evaluates after its first pick.
#[test]
fn threshold_fia_and_ifis_vary_with_the_seed() {
    let tasks = many();
    let r = robot(&A0, 50.0, 30.0, 500);
    for a in [
        Box::new(Fia::new()) as Box<dyn Allocator>,
        Box::new(Ifis::new()),
    ] {
        let firsts: std::collections::BTreeSet<u32> = (0..40)
            .map(|seed| {
                let s = a
                    .select(&r, &tasks, &mut ChaCha8Rng::seed_from_u64(seed))
                    .expect("valid");
                assert!(s.len() <= 2, "{}: at most two picks", a.name());
                s.picks[0].task.0
            })
            .collect();
        assert!(
            firsts.len() > 1,
            "{}: the first pick never varied",
            a.name()
        );
    }
}

#[test]
fn zero_affinity_and_unaffordable_tasks_are_never_taken() {
    let only_type1 = [task(0, 1.0, 0.0, 1), task(1, 2.0, 0.0, 1)];
    let r = robot(&A0, 0.0, 0.0, 1000);
    for a in frta_alloc::paper_algorithms() {
        let s = a
            .select(&r, &only_type1, &mut ChaCha8Rng::seed_from_u64(1))
            .expect("valid");
        assert!(s.is_empty(), "{}", a.name());
    }
    let far = [task(0, 500.0, 0.0, 0)];
    let poor = robot(&A0, 0.0, 0.0, 100);
    for a in frta_alloc::paper_algorithms() {
        let s = a
            .select(&poor, &far, &mut ChaCha8Rng::seed_from_u64(1))
            .expect("valid");
        assert!(s.is_empty(), "{}", a.name());
    }
}

#[test]
fn bad_views_and_configurations_are_refused() {
    let r = robot(&A0, 0.0, 0.0, 100);
    let mut bad = task(0, f64::NAN, 0.0, 0);
    let a = Frta::new();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    assert!(matches!(
        a.select(&r, &[bad], &mut rng),
        Err(AllocError::NonFinitePosition { .. })
    ));
    bad.position = Point::new(1.0, 1.0);
    bad.target_type = 9;
    assert!(matches!(
        a.select(&r, &[bad], &mut rng),
        Err(AllocError::UnknownTargetType { target_type: 9, .. })
    ));
    bad.target_type = 0;
    bad.stimulus = -1.0;
    assert!(matches!(
        a.select(&r, &[bad], &mut rng),
        Err(AllocError::InvalidStimulus { .. })
    ));
    let dup = [task(3, 1.0, 1.0, 0), task(3, 2.0, 2.0, 0)];
    assert!(matches!(
        a.select(&r, &dup, &mut rng),
        Err(AllocError::DuplicateCandidate(_))
    ));
    let wild = [2.0, 0.0];
    let r2 = robot(&wild, 0.0, 0.0, 100);
    assert!(matches!(
        a.select(&r2, &[task(0, 1.0, 1.0, 0)], &mut rng),
        Err(AllocError::RobotAffinityOutOfRange { .. })
    ));

    assert!(Frta::builder().max_picks(Some(0)).build().is_err());
    assert!(Frta::builder().exponent(0.0).build().is_err());
    assert!(Frta::builder().fixed_stimulus(-0.2).build().is_err());
    assert!(Sal::builder().alpha(1.5).build().is_err());
    assert!(Frta::builder().name(" ").build().is_err());
    let mut stopped = robot(&A0, 0.0, 0.0, 100);
    stopped.speed = 0.0;
    assert!(matches!(
        Frta::new().select(&stopped, &[task(0, 1.0, 1.0, 0)], &mut rng),
        Err(AllocError::InvalidParameter { name: "speed", .. })
    ));
    let three_inputs = frta_fuzzy::Engine::builder("x")
        .input(frta_fuzzy::InputVariable::new("a", 0.0, 1.0).term(
            "t",
            frta_fuzzy::Membership::Ramp {
                start: 0.0,
                end: 1.0,
            },
        ))
        .output(frta_fuzzy::OutputVariable::new("o", 0.0, 1.0).term(
            "t",
            frta_fuzzy::Membership::Ramp {
                start: 0.0,
                end: 1.0,
            },
        ))
        .build()
        .expect("valid");
    assert!(
        Frta::builder()
            .capability(Capability::Fuzzy(three_inputs))
            .build()
            .is_err()
    );

    assert!(AffinityTable::new(vec![]).is_err());
    assert!(AffinityTable::new(vec![vec![0.5], vec![0.5, 0.5]]).is_err());
    assert!(matches!(
        AffinityTable::new(vec![vec![1.2]]),
        Err(AllocError::AffinityOutOfRange { .. })
    ));
    assert!(matches!(
        AffinityTable::paper().robot_affinity(&[7]),
        Err(AllocError::UnknownCombination(7))
    ));
    assert!(matches!(
        AffinityTable::paper().robot_affinity(&[]),
        Err(AllocError::NoCombination)
    ));
}

#[test]
fn allocators_are_send_sync_and_boxable() {
    fn check<T: Send + Sync>() {}
    check::<Frta>();
    check::<Box<dyn Allocator>>();
    let names: Vec<String> = frta_alloc::paper_algorithms()
        .iter()
        .map(|a| a.name().to_owned())
        .collect();
    assert_eq!(names, ["FCFS", "SAL", "LAL", "FIA", "IFIS", "FRTA"]);
    assert_eq!(
        frta_alloc::by_name("frta").map(|a| a.name().to_owned()),
        Some("FRTA".to_owned())
    );
    assert!(frta_alloc::by_name("nope").is_none());
}

#[test]
fn availability_test_is_strict() {
    let t = [task(0, 9.0, 0.0, 0)]; // D = 9 + 1, r = 20
    assert!(CostModel::default().any_affordable(&robot(&A0, 0.0, 0.0, 21), &t));
    assert!(!CostModel::default().any_affordable(&robot(&A0, 0.0, 0.0, 20), &t));
}
