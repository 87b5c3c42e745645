//! Benchmarks of `frta-threshold` (tendency, accept draw) and `frta-token` (a token pass).
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use frta::threshold::{OneMinusCapability, ResponseThreshold, Stimulus, ThresholdMapping, accept};
use frta::token::{MissionToken, RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn tendency(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let caps: Vec<f64> = (0..1024).map(|_| frta_rng::uniform01(&mut rng)).collect();
    let s = Stimulus::new(0.6).expect("valid");
    let mut g = c.benchmark_group("threshold");
    for n in [2.0, 2.5] {
        let rt = ResponseThreshold::new(n).expect("valid");
        g.bench_with_input(BenchmarkId::new("tendency", n), &rt, |b, rt| {
            let mut k = 0;
            b.iter(|| {
                let theta = OneMinusCapability
                    .threshold(caps[k & 1023])
                    .expect("in [0, 1]");
                k += 1;
                black_box(rt.tendency(s, theta))
            });
        });
    }
    g.bench_function("accept_draw", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        b.iter(|| black_box(accept(black_box(0.6), &mut rng)));
    });
    g.finish();
}

fn token_pass(c: &mut Criterion) {
    let mut g = c.benchmark_group("token");
    for robots in [10u32, 100, 1000, 10_000] {
        g.bench_with_input(
            BenchmarkId::new("visit_and_pass", robots),
            &robots,
            |b, &robots| {
                let mut k =
                    MissionToken::new((0..robots).map(RobotId), (0..robots * 5).map(TaskId))
                        .expect("distinct");
                let mut rng = ChaCha8Rng::seed_from_u64(1);
                k.issue_random(&mut rng).expect("robots exist");
                // One visit without claims (so the token never runs out of tasks) and one pass.
                b.iter(|| {
                    let h = k.holder().expect("held");
                    k.finish_visit(h, true).expect("holder");
                    black_box(k.hand_over_random(&mut rng).expect("unvisited robots"))
                });
            },
        );
    }
    g.finish();
}

criterion_group!(benches, tendency, token_pass);
criterion_main!(benches);
