//! Reproduces the paper's experiments: instances 1-4, the static and the dynamic scenario,
//! FCFS, SAL, LAL, FIA, IFIS and FRTA, 100 runs each by default.
//!
//! ```text
//! cargo run --release --example reproduce_paper -- [--runs N] [--seed S] [--out DIR]
//!     [--instances 1,2,3,4] [--scenarios static,dynamic] [--algorithms FRTA,SAL,...]
//!     [--threads N]
//! ```
//!
//! Prints Tables 3 and 4 (mean ± sd), checks every comparison the paper states, and writes
//! `results.json`, `results.csv`, `claims.txt` and Figures 4-7 as SVG to `--out`
//! (default `target/frta-paper`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use frta::sim::paper::{self, ALGORITHMS};

const DEFAULT_SEED: u64 = 20_230_196;

const HELP: &str = "reproduce_paper: run the FRTA paper's experiments and check its claims

USAGE:
    cargo run --release --example reproduce_paper -- [OPTIONS]

OPTIONS:
    --runs N            runs per configuration (default 100)
    --seed S            master seed (default 20230196)
    --out DIR           output folder (default target/frta-paper)
    --instances LIST    comma-separated instance numbers (default 1,2,3,4)
    --scenarios LIST    static, dynamic or both (default static,dynamic)
    --algorithms LIST   any of FCFS,SAL,LAL,FIA,IFIS,FRTA (default all six)
    --threads N         worker threads (default: one per core)
    -h, --help          this help
";

struct Args {
    runs: u64,
    seed: u64,
    out: PathBuf,
    instances: Vec<u32>,
    scenarios: Vec<String>,
    algorithms: Vec<String>,
    threads: Option<usize>,
}

fn parse() -> Result<Option<Args>, String> {
    let mut a = Args {
        runs: 100,
        seed: DEFAULT_SEED,
        out: PathBuf::from("target/frta-paper"),
        instances: vec![1, 2, 3, 4],
        scenarios: vec!["static".into(), "dynamic".into()],
        algorithms: ALGORITHMS.iter().map(|s| (*s).to_owned()).collect(),
        threads: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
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
            "--out" => a.out = PathBuf::from(value("--out")?),
            "--threads" => {
                let n: usize = value("--threads")?
                    .parse()
                    .map_err(|_| "--threads needs a whole number".to_owned())?;
                if n == 0 {
                    return Err("--threads must be at least 1".into());
                }
                a.threads = Some(n);
            }
            "--instances" => {
                a.instances = value("--instances")?
                    .split(',')
                    .map(|s| match s.trim().parse::<u32>() {
                        Ok(n @ 1..=4) => Ok(n),
                        _ => Err(format!("unknown instance '{s}' (expected 1, 2, 3 or 4)")),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--scenarios" => {
                a.scenarios = value("--scenarios")?
                    .split(',')
                    .map(|s| match s.trim() {
                        "static" | "dynamic" => Ok(s.trim().to_owned()),
                        other => Err(format!(
                            "unknown scenario '{other}' (expected static or dynamic)"
                        )),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--algorithms" => {
                a.algorithms =
                    paper::parse_algorithms(&value("--algorithms")?).map_err(|e| e.to_string())?;
            }
            other => return Err(format!("unknown option '{other}' (see --help)")),
        }
    }
    Ok(Some(a))
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(Some(a)) => a,
        Ok(None) => {
            print!("{HELP}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("reproduce_paper: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("reproduce_paper: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(a: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let scen: Vec<&str> = a.scenarios.iter().map(String::as_str).collect();
    let algs: Vec<&str> = a.algorithms.iter().map(String::as_str).collect();
    let exp = paper::experiment(&a.instances, &scen, &algs, a.runs, a.seed, a.threads)?;
    let total = exp.cells.len() as u64 * a.runs;
    println!(
        "FRTA paper reproduction: instances {:?}, scenarios {}, algorithms {}, {} runs each, seed {} ({} runs in all)",
        a.instances,
        a.scenarios.join(","),
        a.algorithms.join(","),
        a.runs,
        a.seed,
        total
    );
    let started = Instant::now();
    let report = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs ({eta} left)",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        let r = exp.run(&|_, _| bar.inc(1));
        bar.finish_and_clear();
        r?
    } else {
        let step = (total / 10).max(1) as usize;
        exp.run(&|done, total| {
            if done % step == 0 || done == total {
                eprintln!("progress: {done}/{total} runs");
            }
        })?
    };
    let elapsed = started.elapsed().as_secs_f64();
    for (sc, name) in [
        ("static", "Table 3: static scenario"),
        ("dynamic", "Table 4: dynamic scenario"),
    ] {
        if a.scenarios.iter().any(|s| s == sc) {
            println!("\n{name} (mean ± sd over {} runs)\n", a.runs);
            print!("{}", paper::table(&report, sc));
        }
    }
    let results = paper::check_claims(&report, &paper::claims()?);
    let claims_text = paper::format_claims(&results);
    println!("\nThe paper's stated comparisons\n");
    print!("{claims_text}");
    std::fs::create_dir_all(&a.out)?;
    let aggregates = report.clone().without_runs();
    std::fs::write(a.out.join("results.json"), aggregates.to_json())?;
    std::fs::write(a.out.join("results.csv"), aggregates.to_csv())?;
    std::fs::write(a.out.join("claims.txt"), &claims_text)?;
    std::fs::write(
        a.out.join("claims.json"),
        serde_json::to_string_pretty(&results)?,
    )?;
    for (n, key, title) in [
        (4, "completed_pct", "Figure 4: completed tasks (%)"),
        (5, "normalized_affinity", "Figure 5: normalised affinity"),
        (6, "reward_sum", "Figure 6: reward sum"),
        (7, "resource_utilization", "Figure 7: resource utilisation"),
    ] {
        std::fs::write(
            a.out.join(format!("figure{n}_{key}.svg")),
            paper::figure_svg(&report, key, title),
        )?;
    }
    println!(
        "\nWrote results.json, results.csv, claims.txt, claims.json and figure4-7 SVGs to {} ({elapsed:.1} s for the runs).",
        a.out.display()
    );
    Ok(())
}
