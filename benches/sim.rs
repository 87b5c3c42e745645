//! Benchmarks of `frta-sim`: one whole run per paper instance with FRTA and SAL.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use frta::alloc::{Allocator, Frta, Sal};
use frta_sim::{NoObserver, Scenario, SimConfig, simulate};

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_run");
    g.sample_size(10);
    let algos: Vec<Box<dyn Allocator>> = vec![Box::new(Frta::new()), Box::new(Sal::new())];
    for n in [1u32, 2, 3, 4] {
        let s = Scenario::paper_instance(n).expect("shipped");
        for a in &algos {
            g.bench_with_input(
                BenchmarkId::new(a.name(), format!("instance{n}")),
                &s,
                |b, s| {
                    let mut seed = 0;
                    b.iter(|| {
                        seed += 1;
                        simulate(
                            s,
                            a.as_ref(),
                            &SimConfig::default(),
                            seed,
                            0,
                            &mut NoObserver,
                        )
                        .expect("runs")
                    });
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, runs);
criterion_main!(benches);
