//! Benchmarks of `frta-fuzzy`: single evaluations of the paper's systems and batch throughput.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use frta::fuzzy::{Defuzzifier, SampleGrid, presets};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn points(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..2 * n).map(|_| frta_rng::uniform01(&mut rng)).collect()
}

fn eval(c: &mut Criterion) {
    let pts = points(1024, 7);
    let frta = presets::frta();
    let sampled = |resolution, grid| {
        frta.with_defuzzifier(Defuzzifier::SampledCentroid { resolution, grid })
            .expect("valid")
    };
    let systems = [
        ("frta_exact", frta.clone()),
        ("frta_table_d_exact", presets::frta_table_d()),
        ("fia_exact", presets::fia()),
        (
            "frta_fuzzylite_midpoint_1000",
            sampled(1000, SampleGrid::Midpoint),
        ),
        (
            "frta_matlab_inclusive_101",
            sampled(101, SampleGrid::Inclusive),
        ),
    ];
    let mut g = c.benchmark_group("fuzzy_eval");
    for (name, e) in &systems {
        g.bench_function(*name, |b| {
            let mut k = 0;
            let mut out = [0.0];
            b.iter(|| {
                let x = &pts[k..k + 2];
                k = (k + 2) % pts.len();
                e.eval(black_box(x), &mut out).expect("in range");
                black_box(out[0])
            });
        });
    }
    let ifis = presets::ifis();
    g.bench_function("ifis_exact", |b| {
        let mut k = 0;
        let mut out = [0.0];
        b.iter(|| {
            let x = &pts[k..k + 2];
            k = (k + 2) % pts.len();
            ifis.eval(black_box(x), &mut out).expect("in range");
            black_box(out[0])
        });
    });
    g.finish();
}

fn batch(c: &mut Criterion) {
    let frta = presets::frta();
    let mut g = c.benchmark_group("fuzzy_batch");
    g.sample_size(20);
    for n in [1_000usize, 100_000] {
        let pts = points(n, 11);
        let mut out = vec![0.0; n];
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("frta_exact", n), &pts, |b, pts| {
            b.iter(|| {
                frta.eval_batch(black_box(pts), &mut out).expect("in range");
                black_box(out[n - 1])
            });
        });
    }
    g.finish();
}

criterion_group!(benches, eval, batch, weighted);
criterion_main!(benches);

/// One evaluation of a Takagi-Sugeno engine (2 inputs, 9 rules, Linear outputs) and of a
/// Tsukamoto engine (1 input, 3 rules, 2 monotonic outputs): `benches/data/*.fll`, which
/// `docs/benchmarks.md` also times in pyfuzzylite.
fn weighted(c: &mut Criterion) {
    let ts = frta::fuzzy::Engine::from_fll(include_str!("data/takagi_sugeno.fll")).expect("valid");
    let tsu = frta::fuzzy::Engine::from_fll(include_str!("data/tsukamoto.fll")).expect("valid");
    let pts = points(1024, 11);
    let mut g = c.benchmark_group("fuzzy_weighted");
    g.bench_function("takagi_sugeno_2_inputs_9_rules", |b| {
        let (mut k, mut out) = (0, [0.0]);
        b.iter(|| {
            let x = [10.0 * pts[k], 2.0 * pts[k + 1] - 1.0];
            k = (k + 2) % pts.len();
            ts.eval(black_box(&x), &mut out).expect("in range");
            black_box(out[0])
        });
    });
    g.bench_function("tsukamoto_1_input_3_rules_2_outputs", |b| {
        let (mut k, mut out) = (0, [0.0; 2]);
        b.iter(|| {
            let x = [20.0 * pts[k] - 10.0];
            k = (k + 1) % pts.len();
            tsu.eval(black_box(&x), &mut out).expect("in range");
            black_box(out[0])
        });
    });
    g.finish();
}
