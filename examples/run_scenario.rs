//! Runs a user's scenario file with the paper's algorithms and prints the same table as
//! `reproduce_paper`.
//!
//! ```text
//! cargo run --release --example run_scenario -- FILE.json [--algorithms FRTA,SAL] [--runs N]
//!     [--seed S] [--dynamic] [--h H] [--out DIR] [--threads N]
//! ```
//!
//! `--dynamic` adds robot failures with the per-robot model of Eq. (8) (`--h`, default
//! 150000). `--out DIR` writes `results.json` and `results.csv`. A bad file or flag prints one
//! line naming what is wrong and where, and exits with status 1 (bad flags: 2).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use frta::sim::paper::{self, ALGORITHMS};
use frta::sim::{Cell, Experiment, FailureModel, Scenario, SimConfig};

struct Args {
    file: PathBuf,
    algorithms: Vec<String>,
    runs: u64,
    seed: u64,
    dynamic: bool,
    h: f64,
    out: Option<PathBuf>,
    threads: Option<usize>,
}

const HELP: &str = "run_scenario FILE.json [--algorithms FRTA,SAL,...] [--runs N] [--seed S] [--dynamic] [--h H] [--out DIR] [--threads N]\n";

fn parse() -> Result<Option<Args>, String> {
    let mut file = None;
    let mut a = Args {
        file: PathBuf::new(),
        algorithms: ALGORITHMS.iter().map(|s| (*s).to_owned()).collect(),
        runs: 10,
        seed: 20_230_196,
        dynamic: false,
        h: frta::sim::DEFAULT_H,
        out: None,
        threads: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--algorithms" => {
                a.algorithms =
                    paper::parse_algorithms(&value("--algorithms")?).map_err(|e| e.to_string())?;
            }
            "--runs" => {
                a.runs = value("--runs")?
                    .parse()
                    .map_err(|_| "--runs needs a whole number".to_owned())?;
                if a.runs == 0 {
                    return Err("--runs must be at least 1".into());
                }
            }
            "--seed" => {
                a.seed = value("--seed")?
                    .parse()
                    .map_err(|_| "--seed needs a whole number".to_owned())?
            }
            "--dynamic" => a.dynamic = true,
            "--h" => {
                a.h = value("--h")?
                    .parse()
                    .map_err(|_| "--h needs a number".to_owned())?;
                if !(a.h.is_finite() && a.h > 0.0) {
                    return Err("--h must be a positive number".into());
                }
            }
            "--out" => a.out = Some(PathBuf::from(value("--out")?)),
            "--threads" => {
                let n: usize = value("--threads")?
                    .parse()
                    .map_err(|_| "--threads needs a whole number".to_owned())?;
                if n == 0 {
                    return Err("--threads must be at least 1".into());
                }
                a.threads = Some(n);
            }
            s if s.starts_with('-') => return Err(format!("unknown option '{s}'")),
            s => {
                if file.replace(PathBuf::from(s)).is_some() {
                    return Err("only one scenario file, please".into());
                }
            }
        }
    }
    a.file = file.ok_or("missing the scenario file (see --help)")?;
    Ok(Some(a))
}

fn main() -> ExitCode {
    let a = match parse() {
        Ok(Some(a)) => a,
        Ok(None) => {
            print!("{HELP}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("run_scenario: {e}");
            return ExitCode::from(2);
        }
    };
    let scenario = match Scenario::from_path(&a.file) {
        Ok(s) => Arc::new(s),
        Err(e) => {
            eprintln!("run_scenario: {}: {e}", a.file.display());
            return ExitCode::from(1);
        }
    };
    let (condition, config) = if a.dynamic {
        (
            "dynamic",
            SimConfig {
                failures: FailureModel::PerRobot { h: a.h },
                ..SimConfig::default()
            },
        )
    } else {
        ("static", SimConfig::default())
    };
    let cells = a
        .algorithms
        .iter()
        .filter_map(|n| frta::alloc::by_name(n))
        .map(|alg| Cell {
            scenario: scenario.clone(),
            condition: condition.into(),
            config: config.clone(),
            algorithm: alg.into(),
        })
        .collect();
    let exp = Experiment {
        cells,
        runs: a.runs,
        seed: a.seed,
        threads: a.threads,
    };
    let report = match exp.run(&|_, _| {}) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("run_scenario: {}: {e}", a.file.display());
            return ExitCode::from(1);
        }
    };
    println!(
        "{} ({} robots, {} tasks, {} mission ticks), {condition} scenario, {} runs, seed {}\n",
        scenario.name,
        scenario.robots.len(),
        scenario.tasks.len(),
        scenario.mission_ticks,
        a.runs,
        a.seed
    );
    print!("{}", paper::table(&report, condition));
    if let Some(dir) = &a.out {
        let agg = report.without_runs();
        let written = std::fs::create_dir_all(dir)
            .and_then(|()| std::fs::write(dir.join("results.json"), agg.to_json()))
            .and_then(|()| std::fs::write(dir.join("results.csv"), agg.to_csv()));
        if let Err(e) = written {
            eprintln!("run_scenario: cannot write to {}: {e}", dir.display());
            return ExitCode::from(1);
        }
        println!("\nWrote results.json and results.csv to {}", dir.display());
    }
    ExitCode::SUCCESS
}
