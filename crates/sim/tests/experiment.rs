//! The experiment runner: reproducible whatever the thread count, aggregates, reports.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use frta_alloc::{Allocator, Frta, Lal};
use frta_sim::{Cell, Experiment, ExperimentReport, Scenario, SimConfig, Stat};

fn experiment(threads: Option<usize>) -> Experiment {
    let s = Arc::new(Scenario::paper_instance(1).expect("shipped"));
    let algos: Vec<Arc<dyn Allocator>> = vec![Arc::new(Frta::new()), Arc::new(Lal::new())];
    let mut cells = Vec::new();
    for (condition, cfg) in [
        ("static", SimConfig::static_scenario()),
        ("dynamic", SimConfig::dynamic_scenario()),
    ] {
        for a in &algos {
            cells.push(Cell {
                scenario: s.clone(),
                condition: condition.into(),
                config: cfg.clone(),
                algorithm: a.clone(),
            });
        }
    }
    Experiment {
        cells,
        runs: 6,
        seed: 2023,
        threads,
    }
}

fn strip(mut r: ExperimentReport) -> ExperimentReport {
    for c in &mut r.results {
        c.metrics.runtime_ms = Stat {
            mean: 0.0,
            sd: 0.0,
            ci95: 0.0,
        };
        for rep in &mut c.reports {
            rep.runtime_ms = 0.0;
        }
    }
    r
}

#[test]
fn same_results_whatever_the_thread_count() {
    let calls = AtomicUsize::new(0);
    let one = experiment(Some(1)).run(&|_, _| {
        calls.fetch_add(1, Ordering::Relaxed);
    });
    let one = strip(one.expect("runs"));
    assert_eq!(
        calls.load(Ordering::Relaxed),
        24,
        "progress is reported once per run"
    );
    let two = strip(experiment(Some(2)).run(&|_, _| {}).expect("runs"));
    let default = strip(experiment(None).run(&|_, _| {}).expect("runs"));
    assert_eq!(one, two);
    assert_eq!(one, default);
    assert_eq!(one.to_json(), two.to_json(), "bit for bit");
}

#[test]
fn report_layout_and_aggregates() {
    let r = experiment(None).run(&|_, _| {}).expect("runs");
    assert_eq!(r.results.len(), 4);
    assert_eq!(r.run_seeds.len(), 6);
    let cell = r.cell("instance1", "static", "FRTA").expect("present");
    assert_eq!(cell.runs, 6);
    let xs: Vec<f64> = cell.reports.iter().map(|x| x.completed_pct).collect();
    let mean = xs.iter().sum::<f64>() / 6.0;
    assert!((cell.metrics.completed_pct.mean - mean).abs() < 1e-12);
    let json: serde_json::Value =
        serde_json::from_str(&r.clone().without_runs().to_json()).expect("json");
    assert_eq!(json["seed"], 2023);
    assert_eq!(json["results"][0]["algorithm"], "FRTA");
    assert!(json["results"][0]["metrics"]["completed_pct"]["mean"].is_number());
    assert!(json["results"][0]["metrics"]["completed_pct"]["sd"].is_number());
    let csv = r.to_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(
        lines[0]
            .starts_with("scenario,condition,algorithm,runs,completed_pct_mean,completed_pct_sd")
    );
    assert!(lines[1].starts_with("instance1,static,FRTA,6,"));
    // Dynamic runs fail robots; static ones never do.
    assert_eq!(
        r.cell("instance1", "static", "LAL")
            .expect("present")
            .metrics
            .failures
            .mean,
        0.0
    );
    assert!(
        r.cell("instance1", "dynamic", "LAL")
            .expect("present")
            .metrics
            .failures
            .mean
            > 0.0
    );
}

#[test]
fn statistics() {
    let s = Stat::of(&[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(s.mean, 2.5);
    assert!((s.sd - 1.290_994_448_735_805_6).abs() < 1e-12);
    assert!((s.ci95 - 3.182 * s.sd / 2.0).abs() < 1e-12);
    assert_eq!(Stat::of(&[5.0]).sd, 0.0);
    assert_eq!(Stat::of(&[]).mean, 0.0);
    assert!(experiment(Some(0)).run(&|_, _| {}).is_err());
}
