//! The experiment runner: reproducible whatever the thread count, aggregates, reports.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use frta_alloc::{Allocator, Frta, Lal};
use frta_sim::{
    Accumulator, Aggregates, Cell, CellRun, Experiment, ExperimentReport, RunReport, Scenario,
    Shard, SimConfig, Stat,
};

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
    let mut xs = Vec::new();
    let r = experiment(None)
        .run_with(None, &|_, _| {}, &mut |job, rep| {
            if job.cell == 0 {
                xs.push(rep.completed_pct);
            }
            Ok(())
        })
        .expect("runs");
    assert_eq!(r.results.len(), 4);
    assert_eq!(r.run_seeds.len(), 6);
    let cell = r.cell("instance1", "static", "FRTA").expect("present");
    assert_eq!(cell.runs, 6);
    assert_eq!((cell.robots, cell.tasks), (6, 64));
    assert_eq!(xs.len(), 6);
    let mean = xs.iter().sum::<f64>() / 6.0;
    assert!((cell.metrics.completed_pct.mean - mean).abs() < 1e-12);
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).expect("json");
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

/// The streamed statistics agree with the two-pass formulas.
#[test]
fn streaming_statistics_agree_with_two_pass() {
    let xs: Vec<f64> = (0..1000).map(|k| 0.997 + f64::from(k % 7) * 1e-3).collect();
    let mut a = Accumulator::default();
    for &x in &xs {
        a.add(x);
    }
    let mean = xs.iter().sum::<f64>() / 1000.0;
    let sd = (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / 999.0).sqrt();
    assert!((a.stat().mean - mean).abs() < 1e-14);
    assert!((a.stat().sd - sd).abs() < 1e-14);
    // Equal values give an sd of exactly 0.
    assert_eq!(Stat::of(&[500.0; 37]).sd, 0.0);
}

fn collect(exp: &Experiment, shard: Option<Shard>) -> Vec<(CellRun, RunReport)> {
    let mut out = Vec::new();
    exp.run_with(shard, &|_, _| {}, &mut |job, rep| {
        out.push((job, rep.clone()));
        Ok(())
    })
    .expect("runs");
    out
}

/// Shards split the jobs without overlap; merging their run reports in order gives the
/// unsharded aggregates bit for bit.
#[test]
fn shards_merge_into_the_unsharded_report() {
    let exp = experiment(Some(2));
    let whole = strip(exp.run(&|_, _| {}).expect("runs"));
    for n in [1u32, 2, 3, 7] {
        let mut all: Vec<(CellRun, RunReport)> = (0..n)
            .flat_map(|i| collect(&exp, Some(Shard::new(i, n).expect("valid"))))
            .collect();
        assert_eq!(all.len(), 24, "{n} shards cover every job once");
        all.sort_by_key(|(j, _)| (j.cell, j.run));
        all.dedup_by_key(|(j, _)| (j.cell, j.run));
        assert_eq!(all.len(), 24, "{n} shards overlap");
        let mut m = Aggregates::new(&exp);
        for (job, rep) in &all {
            m.add(*job, rep).expect("in order");
        }
        assert!(m.missing().is_empty());
        assert_eq!(strip(m.finish()).to_json(), whole.to_json(), "{n} shards");
    }
    // Out of order, twice, or past the runs is refused; a gap shows as missing.
    let mut m = Aggregates::new(&exp);
    let all = collect(&exp, None);
    m.add(CellRun { cell: 0, run: 1 }, &all[0].1)
        .expect("a gap");
    assert!(m.add(CellRun { cell: 0, run: 1 }, &all[0].1).is_err());
    assert!(m.add(CellRun { cell: 0, run: 0 }, &all[0].1).is_err());
    assert!(m.add(CellRun { cell: 0, run: 6 }, &all[0].1).is_err());
    assert!(m.add(CellRun { cell: 9, run: 0 }, &all[0].1).is_err());
    assert_eq!(m.missing()[0], (0, 1));
    assert!(Shard::parse("3/3").is_err());
    assert!(Shard::parse("1/0").is_err());
    assert!(Shard::parse("two/4").is_err());
    assert_eq!(Shard::parse("2/4").expect("valid").to_string(), "2/4");
}
