//! Records a run and writes a self-contained replay page (one HTML file, no network), and on
//! request the trace as JSON Lines and an MCAP file for Foxglove and Rerun.
//!
//! ```text
//! cargo run --release --example view -- (--instance N | --scenario FILE) [--algorithm NAME]
//!     [--compare NAME] [--seed S] [--dynamic] [--out run.html] [--trace run.jsonl]
//!     [--mcap run.mcap]
//! ```
//!
//! The run is run 0 of an experiment with master seed S (`run_seed(S, 0)`), as `run_scenario`
//! numbers them. `--compare` plays a second algorithm on the same seed beside the first.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use frta::lab::trace::{Record, write_jsonl};
use frta::sim::{Scenario, SimConfig};

mod common;

/// Records a run and writes its replay page (and, if asked, its trace and an MCAP file).
#[derive(clap::Parser, Debug)]
#[command(name = "view", version)]
#[command(group(clap::ArgGroup::new("world").required(true).args(["instance", "scenario"])))]
struct Args {
    /// One of the paper's instances, 1 to 4.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4))]
    instance: Option<u32>,
    /// A scenario file (docs/scenario-format.md).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// The algorithm, one of FCFS, SAL, LAL, FIA, IFIS, FRTA.
    #[arg(long, default_value = "FRTA", value_parser = common::algorithm)]
    algorithm: String,
    /// A second algorithm, played beside the first on the same seed.
    #[arg(long, value_parser = common::algorithm)]
    compare: Option<String>,
    /// Master seed (the run is run 0 of it).
    #[arg(long, default_value_t = common::DEFAULT_SEED)]
    seed: u64,
    /// The paper's dynamic scenario (robot failures, Eq. 8).
    #[arg(long)]
    dynamic: bool,
    /// The page to write.
    #[arg(long, default_value = "target/frta-view/run.html", value_parser = common::out_dir)]
    out: PathBuf,
    /// Also write the (first) run's trace as JSON Lines.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Also write the (first) run's trace as MCAP.
    #[arg(long)]
    mcap: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args: Args = common::parse_args("view");
    common::exit("view", run(&args))
}

/// One traced run of `algorithm` (run 0 of master seed `seed`).
fn traced(
    s: &Scenario,
    cfg: &SimConfig,
    algorithm: &str,
    seed: u64,
) -> Result<Vec<Record>, String> {
    let alg =
        frta::alloc::by_name(algorithm).ok_or_else(|| format!("unknown algorithm {algorithm}"))?;
    frta::lab::trace::traced_run(s, alg.as_ref(), cfg, seed, 0).map_err(|e| e.to_string())
}

fn create(path: &Path) -> Result<std::fs::File, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn run(a: &Args) -> Result<(), String> {
    let scenario = match (&a.scenario, a.instance) {
        (Some(path), _) => Scenario::from_path(path),
        (None, Some(n)) => Scenario::paper_instance(n),
        (None, None) => return Err("name --instance N or --scenario FILE".into()),
    }
    .map_err(|e| e.to_string())?;
    let cfg = if a.dynamic {
        SimConfig::dynamic_scenario()
    } else {
        SimConfig::static_scenario()
    };
    let t0 = std::time::Instant::now();
    let mut traces = vec![traced(&scenario, &cfg, &a.algorithm, a.seed)?];
    if let Some(other) = &a.compare {
        traces.push(traced(&scenario, &cfg, other, a.seed)?);
    }
    let views: Vec<&[Record]> = traces.iter().map(Vec::as_slice).collect();
    let html = frta::lab::viewer::page(&views).map_err(|e| e.to_string())?;
    std::io::Write::write_all(&mut create(&a.out)?, html.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", a.out.display()))?;
    println!("{} ({} bytes)", a.out.display(), html.len());
    if let Some(path) = &a.trace {
        let mut out = std::io::BufWriter::new(create(path)?);
        write_jsonl(&traces[0], &mut out).map_err(|e| e.to_string())?;
        println!("{} ({} records)", path.display(), traces[0].len());
    }
    if let Some(path) = &a.mcap {
        let file = std::io::BufWriter::new(create(path)?);
        let c = frta::lab::mcap_export::write(&traces[0], file).map_err(|e| e.to_string())?;
        println!(
            "{}: /robots {}, /tasks {}, /token {}, /events {}, /figures {} messages",
            path.display(),
            c.robots,
            c.tasks,
            c.token,
            c.events,
            c.figures
        );
    }
    for t in &traces {
        if let Some(Record::End(r)) = t.last() {
            println!(
                "{}: {:.2} % completed, {} messages, reward {:.3}, {} ticks",
                r.algorithm, r.completed_pct, r.messages, r.reward_sum, r.ticks
            );
        }
    }
    println!(
        "{:.2} s; open it with a browser (file://), no server needed",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
