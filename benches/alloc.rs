//! Benchmarks of `frta-alloc`: one `select` per algorithm over the paper's largest instance
//! size (500 candidate tasks), and a sweep of candidate counts for FRTA.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use frta::alloc::{
    AffinityTable, Point, RobotView, Selection, TaskView, Workspace, paper_algorithms,
};
use frta::token::{RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn tasks(n: u32, seed: u64) -> Vec<TaskView> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = move || frta_rng::uniform01(&mut rng);
    (0..n)
        .map(|k| TaskView {
            id: TaskId(k),
            position: Point::new((750.0 * u()).round(), (750.0 * u()).round()),
            target_type: (u() * 4.0) as usize,
            execution_ticks: 10,
            stimulus: 0.6,
        })
        .collect()
}

/// Tasks per square pixel in instance 4 (500 on 750 x 750).
const DENSITY: f64 = 500.0 / (750.0 * 750.0);

fn tasks_at_density(n: u32, seed: u64) -> Vec<TaskView> {
    let side = (f64::from(n) / DENSITY).sqrt();
    tasks(n, seed)
        .into_iter()
        .map(|mut t| {
            t.position = Point::new(
                (t.position.x / 750.0 * side).round(),
                (t.position.y / 750.0 * side).round(),
            );
            t
        })
        .collect()
}

fn select(c: &mut Criterion) {
    let affinity = AffinityTable::paper()
        .robot_affinity(&[0, 3])
        .expect("known");
    let robot = RobotView {
        id: RobotId(0),
        position: Point::new(375.0, 375.0),
        planned: Point::new(375.0, 375.0),
        available: 500,
        busy: false,
        speed: 1.0,
        affinity: &affinity,
    };
    let cands = tasks(500, 3);
    let mut g = c.benchmark_group("select_500");
    for a in paper_algorithms() {
        g.bench_function(a.name(), |b| {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let mut ws = Workspace::new();
            let mut out = Selection::new();
            b.iter(|| {
                a.select_into(&robot, black_box(&cands), &mut rng, &mut ws, &mut out)
                    .expect("valid");
                black_box(out.len())
            });
        });
    }
    g.finish();
    // Every allocator over growing candidate sets, in a world of instance 4's task density.
    let mut g = c.benchmark_group("select");
    for n in [50u32, 500, 5_000] {
        let cands = tasks_at_density(n, 4);
        let side = (f64::from(n) / DENSITY).sqrt();
        let centre = RobotView {
            position: Point::new(side / 2.0, side / 2.0),
            planned: Point::new(side / 2.0, side / 2.0),
            ..robot
        };
        for a in paper_algorithms() {
            g.bench_with_input(BenchmarkId::new(a.name(), n), &cands, |b, cands| {
                let mut rng = ChaCha8Rng::seed_from_u64(1);
                let mut ws = Workspace::new();
                let mut out = Selection::new();
                b.iter(|| {
                    a.select_into(&centre, black_box(cands), &mut rng, &mut ws, &mut out)
                        .expect("valid");
                    black_box(out.len())
                });
            });
        }
    }
    g.finish();
}

criterion_group!(benches, select, indexed);
criterion_main!(benches);

/// One FRTA visit over 100 000 candidates at instance 4's density (a 10 600 px world, the
/// robot at its centre with 500 ticks of resource): the candidate list against the grid.
fn indexed(c: &mut Criterion) {
    use frta::alloc::{Allocator, Frta, TaskIndex};
    let affinity = AffinityTable::paper()
        .robot_affinity(&[0, 3])
        .expect("known");
    let n = 100_000;
    let cands = tasks_at_density(n, 5);
    let side = (f64::from(n) / DENSITY).sqrt();
    let robot = RobotView {
        id: RobotId(0),
        position: Point::new(side / 2.0, side / 2.0),
        planned: Point::new(side / 2.0, side / 2.0),
        available: 500,
        busy: false,
        speed: 1.0,
        affinity: &affinity,
    };
    let mut index = TaskIndex::new(side.ceil(), side.ceil(), cands.len()).expect("valid");
    for (o, t) in cands.iter().enumerate() {
        index.insert(o as u32, *t).expect("inside");
    }
    let frta = Frta::new();
    let mut g = c.benchmark_group("select_100000");
    g.bench_function("FRTA_candidate_list", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (mut ws, mut out) = (Workspace::new(), Selection::new());
        b.iter(|| {
            frta.select_into(&robot, black_box(&cands), &mut rng, &mut ws, &mut out)
                .expect("valid");
            black_box(out.len())
        });
    });
    g.bench_function("FRTA_task_index", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (mut ws, mut out) = (Workspace::new(), Selection::new());
        b.iter(|| {
            frta.select_with_index(
                &robot,
                black_box(&cands),
                &index,
                &mut rng,
                &mut ws,
                &mut out,
            )
            .expect("valid");
            black_box(out.len())
        });
    });
    g.finish();
}
