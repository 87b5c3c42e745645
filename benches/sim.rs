//! Benchmarks of `frta-sim`: one whole run per paper instance with FRTA and SAL.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use frta::alloc::{Allocator, Frta, Sal};
use frta_sim::{NoObserver, Scenario, SimConfig, simulate};
use rand_chacha::rand_core::SeedableRng;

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

criterion_group!(benches, runs, radio, scale_out);
criterion_main!(benches);

/// The radio: range queries over 10 000 robots (the grid against a linear scan), and one tick
/// of a 10 000-robot run with a range-limited hand-over.
fn radio(c: &mut Criterion) {
    use frta::alloc::Point;
    use frta::sim::grid::Grid;
    use frta::sim::{Comm, RobotSpec, TaskSpec, World, WorldSize};
    let mut g = c.benchmark_group("radio");
    g.sample_size(10);
    let side = 10_000.0;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let pts: Vec<Point> = (0..10_000)
        .map(|_| {
            Point::new(
                frta_rng::uniform01(&mut rng) * side,
                frta_rng::uniform01(&mut rng) * side,
            )
        })
        .collect();
    let mut grid = Grid::default();
    g.bench_function("grid_build_and_100_queries_10000_robots_range_200", |b| {
        b.iter(|| {
            grid.build(&pts, side, side, 200.0);
            let mut n = 0;
            for q in &pts[..100] {
                grid.within(&pts, *q, 200.0, |_| n += 1);
            }
            n
        });
    });
    g.bench_function("linear_100_queries_10000_robots_range_200", |b| {
        b.iter(|| {
            let mut n = 0;
            for q in &pts[..100] {
                n += pts.iter().filter(|p| p.distance(*q) <= 200.0).count();
            }
            n
        });
    });
    let base = Scenario::paper_instance(4).expect("shipped");
    let s = Scenario {
        world: WorldSize {
            width: side,
            height: side,
        },
        robots: pts
            .iter()
            .enumerate()
            .map(|(k, p)| RobotSpec {
                id: k as u32,
                as_combinations: base.robots[k % base.robots.len()].as_combinations.clone(),
                x: p.x.round(),
                y: p.y.round(),
                speed: None,
                fail_at: None,
            })
            .collect(),
        tasks: pts
            .iter()
            .take(2_000)
            .enumerate()
            .map(|(k, p)| TaskSpec {
                id: k as u32,
                target_type: k % 4,
                x: (side - p.x).round(),
                y: p.y.round(),
                execution_ticks: 10,
                stimulus: 0.6,
                arrival_tick: None,
                deadline_tick: None,
            })
            .collect(),
        ..base
    };
    let frta = Frta::new();
    let cfg = SimConfig {
        comm: Comm {
            range: Some(200.0),
            ..Comm::default()
        },
        measure_runtime: false,
        ..SimConfig::default()
    };
    g.bench_function("tick_10000_robots_range_200", |b| {
        b.iter_batched(
            || World::new(&s, &frta, &cfg, 1, 0).expect("valid"),
            |mut w| {
                w.step().expect("steps");
                w.step().expect("steps")
            },
            criterion::BatchSize::LargeInput,
        );
    });
    g.finish();
}

/// A random scenario with instance 4's make-up and density: `n` robots, `10 n` tasks.
fn like_instance_4(n: u32, mission: u32) -> Scenario {
    let base = Scenario::paper_instance(4).expect("shipped");
    let side = (f64::from(10 * n) * 750.0 * 750.0 / 500.0).sqrt().round();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut at = || {
        (
            (frta_rng::uniform01(&mut rng) * side).round(),
            (frta_rng::uniform01(&mut rng) * side).round(),
        )
    };
    let robots = (0..n)
        .map(|k| {
            let (x, y) = at();
            frta_sim::RobotSpec {
                id: k,
                x,
                y,
                ..base.robots[k as usize % base.robots.len()].clone()
            }
        })
        .collect();
    let tasks = (0..10 * n)
        .map(|k| {
            let (x, y) = at();
            frta_sim::TaskSpec {
                id: k,
                x,
                y,
                ..base.tasks[k as usize % base.tasks.len()].clone()
            }
        })
        .collect();
    Scenario {
        world: frta_sim::WorldSize {
            width: side,
            height: side,
        },
        mission_ticks: mission,
        robots,
        tasks,
        ..base
    }
}

/// The scale-out mode against the paper's single token: a whole 1 000-robot, 10 000-task run
/// of 1 000 ticks with one token and with one token per region of about 50 robots.
fn scale_out(c: &mut Criterion) {
    use frta_sim::Tokens;
    let mut g = c.benchmark_group("scale_out");
    g.sample_size(10);
    let s = like_instance_4(1_000, 1_000);
    let frta = Frta::new();
    for (name, tokens) in [("one_token", Tokens::One), ("tokens_auto", Tokens::Auto)] {
        let cfg = SimConfig {
            tokens,
            measure_runtime: false,
            ..SimConfig::default()
        };
        g.bench_function(format!("frta_1000_robots_10000_tasks_{name}"), |b| {
            b.iter(|| simulate(&s, &frta, &cfg, 1, 0, &mut NoObserver).expect("runs"));
        });
    }
    g.finish();
}
