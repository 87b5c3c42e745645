//! A team of robot processes passing the mission token over zenoh on loopback.
//!
//! ```text
//! cargo run --release -p frta-net --example team -- (--instance N | --scenario FILE | --robots N --tasks M)
//!     [--algorithm NAME] [--seed S] [--run R] [--dynamic] [--lockstep | --tick-ms MS]
//!     [--kill ROBOT@TICK]... [--pause ROBOT@TICK:MS]... [--partition GROUP@TICK:MS]...
//!     [--drop P] [--lease-ms MS]
//!     [--key FILE | --insecure] [--topology auto|mesh|router] [--robots-per-process K]
//!     [--stations N] [--compare-sim] [--reward common|own] [--out DIR]
//! ```
//!
//! It spawns the base station and one process per robot (this same program, in their
//! roles), waits for the mission to end, reaps every child, and writes `DIR/report.json`.
//! `ROBOT` is a robot id or `holder`. Exit codes: 0 the mission ended, 1 `--compare-sim`
//! found a difference (named on stderr), 2 anything else.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use frta_net::NetError;
use frta_net::plan::{Clock, Fault, Mission, Partition, Plan};
use frta_net::team::launch;
use frta_sim::{Reward, Scenario, SimConfig};

/// Instance 4's task density: 500 tasks in 750 x 750 px.
const INSTANCE_4_DENSITY: f64 = 500.0 / (750.0 * 750.0);

/// The seed the examples of the workspace use by default.
const DEFAULT_SEED: u64 = 20_230_196;

#[derive(Parser, Debug)]
#[command(
    group(clap::ArgGroup::new("what").required(true).args(["instance", "scenario", "robots"])),
    name = "team",
    version,
    about = "A team of robot processes passing the FRTA mission token over zenoh"
)]
struct Args {
    /// The paper's instance 1-4.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4))]
    instance: Option<u32>,
    /// A scenario file (JSON; docs/scenario-format.md).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// A random world like instance 4 with this many robots (its make-up, task mix and task
    /// density; seeded with --seed): a large team.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=2_000), requires = "tasks")]
    robots: Option<u32>,
    /// The tasks of the --robots world.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    tasks: Option<u32>,
    /// The allocator.
    #[arg(long, default_value = "FRTA")]
    algorithm: String,
    /// The master seed.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    seed: u64,
    /// The run index (the run's streams are those of run R of an experiment).
    #[arg(long, default_value_t = 0)]
    run: u64,
    /// The paper's dynamic scenario: failures drawn by Eq. 8 and applied as kills.
    #[arg(long)]
    dynamic: bool,
    /// The base station drives the ticks (the default): the simulator's computation.
    #[arg(long, conflicts_with = "tick_ms")]
    lockstep: bool,
    /// Free-running: each robot ticks every MS ms of real time.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    tick_ms: Option<u64>,
    /// SIGKILL robot ROBOT (an id or `holder`) at tick TICK.
    #[arg(long, value_name = "ROBOT@TICK", value_parser = Fault::parse_kill)]
    kill: Vec<Fault>,
    /// SIGSTOP robot ROBOT at tick TICK, SIGCONT MS ms later.
    #[arg(long, value_name = "ROBOT@TICK:MS", value_parser = Fault::parse_pause)]
    pause: Vec<Fault>,
    /// Cuts GROUP (comma-separated robot ids, `station:K`, `base`) off from the rest at tick
    /// TICK for MS ms: a real partition (every process in a network namespace of its own;
    /// root and iproute2). Repeatable; free-running only.
    #[arg(long, value_name = "GROUP@TICK:MS", value_parser = Partition::parse)]
    partition: Vec<Partition>,
    /// The fraction of token transmissions dropped at the sender (seeded).
    #[arg(long, default_value_t = 0.0, value_parser = fraction)]
    drop: f64,
    /// zenoh's link lease, ms: how long a silent robot takes to be declared lost.
    #[arg(long, default_value_t = 2_000, value_parser = clap::value_parser!(u64).range(100..=600_000))]
    lease_ms: u64,
    /// How long a hand-over waits for its acknowledgement before it is resent, ms.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=60_000))]
    ack_timeout_ms: u64,
    /// A file holding the mission's secret (at least 16 bytes): every envelope and message
    /// authenticated with HMAC-SHA256 under a key derived for the mission.
    #[arg(long)]
    key: Option<PathBuf>,
    /// No mission key: frames are not authenticated (a warning on stderr and in the
    /// report). Without --key and without this, the launcher makes a random key in
    /// DIR/mission.key.
    #[arg(long, conflicts_with = "key")]
    insecure: bool,
    /// A zenoh configuration (JSON5) every session starts from: TLS, a router.
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// Runs the simulator with the same seed and run index alongside (lockstep) and exits 1
    /// at the first difference.
    #[arg(long, conflicts_with = "tick_ms")]
    compare_sim: bool,
    /// Adds an intruder process that publishes forged, replayed, mutated and malformed
    /// frames on the mission's keys every MS ms (a test of belonging; use with --key).
    #[arg(long, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..=10_000))]
    intruder: Option<u64>,
    /// The reward's capability: common (the FRTA system for every algorithm, spec §7) or own
    /// (each algorithm's own capability).
    #[arg(long, default_value = "common", value_parser = str::parse::<Reward>, value_name = "common|own")]
    reward: Reward,
    /// How the sessions reach each other: a full mesh of peers, a zenoh router (a process
    /// the launcher starts; every session its client), or auto (a mesh up to 24 robots,
    /// a router above).
    #[arg(long, default_value = "auto", value_parser = ["auto", "mesh", "router"])]
    topology: String,
    /// Robots per process (each on a thread with its own session); faults by signal and
    /// --dynamic need 1.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=500))]
    robots_per_process: u32,
    /// Stations replicating the base station (Raft): 1 is the base station alone; 3 or 5
    /// survive the loss of one or two. `--kill base@TICK` kills whichever leads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=7))]
    stations: u32,
    /// Where the plan, the logs and report.json go.
    #[arg(long, default_value = "target/frta-team")]
    out: PathBuf,
}

fn fraction(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    (0.0..1.0)
        .contains(&v)
        .then_some(v)
        .ok_or_else(|| format!("{v} is outside [0, 1)"))
}

fn main() -> ExitCode {
    // The launcher starts this same program as the base station and the robots.
    frta_net::team::exit_if_role();
    let args = Args::parse();
    let result = lead(&args);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.difference() {
            Some(d) => {
                eprintln!("team: {d}");
                ExitCode::from(1)
            }
            None => {
                eprintln!("team: {e}");
                ExitCode::from(2)
            }
        },
    }
}

/// The scenario the arguments name.
fn scenario_of(args: &Args) -> Result<Scenario, NetError> {
    Ok(
        match (&args.scenario, args.instance, args.robots, args.tasks) {
            (Some(path), ..) => Scenario::from_path(path)?,
            (None, Some(n), ..) => Scenario::paper_instance(n)?,
            (None, None, Some(robots), Some(tasks)) => frta_lab::study::worlds::like_instance_4(
                robots,
                tasks,
                500,
                INSTANCE_4_DENSITY,
                args.seed,
            )?,
            _ => {
                return Err(NetError::InvalidParameter {
                    name: "scenario",
                    reason: "give --instance N, --scenario FILE or --robots N --tasks M".into(),
                });
            }
        },
    )
}

/// The plan the arguments ask for, on loopback.
fn plan_of(args: &Args, scenario: &Scenario) -> Result<Plan, NetError> {
    let config = SimConfig {
        reward: args.reward,
        ..if args.dynamic {
            SimConfig::dynamic_scenario()
        } else {
            SimConfig::static_scenario()
        }
    };
    let zenoh_json5 = match &args.zenoh_config {
        Some(p) => Some(
            std::fs::read_to_string(p).map_err(|e| NetError::InvalidParameter {
                name: "zenoh_config",
                reason: format!("{}: {e}", p.display()),
            })?,
        ),
        None => None,
    };
    let out = std::path::absolute(&args.out).unwrap_or_else(|_| args.out.clone());
    let mut plan = Plan::local(scenario, config, &args.algorithm, args.seed, args.run, out)?;
    plan.set_topology(&args.topology)?;
    plan.set_local_stations(args.stations)?;
    Ok(Plan {
        mission: Mission {
            clock: args
                .tick_ms
                .map_or(Clock::Lockstep, |tick_ms| Clock::FreeRunning { tick_ms }),
            ack_timeout_ms: args.ack_timeout_ms,
            drop: args.drop,
            lease_ms: args.lease_ms,
            faults: args.kill.iter().chain(&args.pause).copied().collect(),
            compare_sim: args.compare_sim,
            ..plan.mission
        },
        robots_per_process: args.robots_per_process,
        key_file: args
            .key
            .as_ref()
            .map(|k| std::path::absolute(k).unwrap_or_else(|_| k.clone())),
        zenoh_json5,
        intruder_every_ms: args.intruder,
        partitions: args.partition.clone(),
        insecure: args.insecure,
        ..plan
    })
}

fn lead(args: &Args) -> Result<(), NetError> {
    let plan = plan_of(args, &scenario_of(args)?)?;
    let started = std::time::Instant::now();
    let exe = std::env::current_exe().map_err(|e| NetError::Io {
        what: "finding this program".into(),
        source: e,
    })?;
    let outcome = launch(&plan, &exe)?;
    let r = &outcome.report;
    println!(
        "team: {} robots in {} processes, {} ({}): {} of {} tasks completed, {} ticks, {} messages; {} transmissions, {} re-issues, hop p50 {:.3} ms p99 {:.3} ms; {:.1} s",
        plan.robot_endpoints.len(),
        r.net.processes,
        r.run.algorithm,
        r.net.clock,
        r.run.completed,
        r.run.tasks,
        r.run.ticks,
        r.run.messages,
        r.net.transmissions,
        r.net.reissues.len(),
        r.net.hop_latency_ms.p50,
        r.net.hop_latency_ms.p99,
        started.elapsed().as_secs_f64()
    );
    if args.compare_sim {
        println!(
            "team: the same run as the simulator (seed {}, run {})",
            args.seed, args.run
        );
    }
    println!("team: wrote {}", plan.out.join("report.json").display());
    Ok(())
}
