//! Deterministic simulation test: the real state machines of a base station and its robots
//! ([`frta_proto`]) over an in-memory network and clock, one seed per schedule: frames
//! dropped, duplicated, reordered and delayed, partitions that split and heal, robots
//! crashed and paused past their lease, frames from outside the mission; after every event
//! the protocol's promises are checked ([`checks`]).
//!
//! - `FRTA_DST_SEED`: the first seed (schedule `i` runs on seed `FRTA_DST_SEED + i`);
//! - `FRTA_DST_SCHEDULES`: how many (default [`DEFAULT_SCHEDULES`]);
//! - `FRTA_DST_REPLAY=FILE`: the one schedule written to `FILE` by a failing run.
//!
//! A failing schedule prints its seed, writes its shrunk schedule to a file and prints the
//! commands that replay either.

mod checks;
mod explore;
mod net;
mod schedule;

use std::path::Path;
use std::time::Duration;

use frta_proto::mission::Mission;
use frta_proto::{Broken, EPOCH_EVERY_MS};

use crate::net::{Team, key_of, mission_for, mission_of};
use crate::schedule::Schedule;

/// The schedules a default run checks.
const DEFAULT_SCHEDULES: u64 = 1_000;

/// The first seed of a default run.
const DEFAULT_SEED: u64 = 1;

/// How many runs shrinking may spend on a failure.
const SHRINK_RUNS: usize = 200;

/// What one schedule did.
#[derive(Debug)]
struct Outcome {
    /// The first promise broken (or the harness's own failure), if any.
    failure: Option<String>,
    events: u64,
    quiet_checks: u64,
    report: Option<frta_proto::report::TeamReport>,
}

/// The bound by which every process of the schedule must be done: the mission's length,
/// its start, the end's announcements, a fence's silence, and a margin.
fn bound(s: &Schedule) -> Duration {
    let mission = Duration::from_millis(u64::from(s.mission_ticks + 2) * s.tick_ms);
    let fence = Duration::from_millis(s.lease_ms + 2 * EPOCH_EVERY_MS);
    let start = Duration::from_millis(frta_proto::base::SETTLE_MS + 100);
    if s.lockstep {
        // Lockstep ticks are as fast as the frames; a crash costs a lease.
        Duration::from_secs(60) + fence
    } else {
        start + mission + 2 * fence + Duration::from_secs(1)
    }
}

fn set_up_failure(e: String) -> Outcome {
    Outcome {
        failure: Some(format!("set-up: {e}")),
        events: 0,
        quiet_checks: 0,
        report: None,
    }
}

fn run(s: &Schedule, broken: Broken) -> Outcome {
    match mission_of(s) {
        Ok(mission) => run_mission(s, &mission, broken),
        Err(e) => set_up_failure(e),
    }
}

/// `mission` run under schedule `s`.
fn run_mission(s: &Schedule, mission: &Mission, broken: Broken) -> Outcome {
    let fail = set_up_failure;
    let checked = match mission.check(key_of(s, mission)) {
        Ok(c) => c,
        Err(e) => return fail(e.to_string()),
    };
    let mut team = match Team::new(s, mission, &checked, broken) {
        Ok(t) => t,
        Err(e) => return fail(e),
    };
    team.run(bound(s));
    let mut failure = team.checks.violation.take().or(team.error.take());
    if failure.is_none() {
        failure = team.detection_held().err();
    }
    if failure.is_none() {
        failure = match team.base.take_result() {
            Some(Ok(())) => None,
            Some(Err(e)) => Some(format!("the mission failed: {e}")),
            None => Some("the base station has no result".into()),
        };
    }
    Outcome {
        failure,
        events: team.events,
        quiet_checks: team.checks.quiet_checks,
        report: Some(team.base.report()),
    }
}

/// The smallest schedule found that still fails: faults removed one at a time, then the
/// network's rates set to none.
fn shrink(s: &Schedule, broken: Broken) -> Schedule {
    let mut best = s.clone();
    let mut runs = 0;
    let fails = |c: &Schedule, runs: &mut usize| {
        *runs += 1;
        run(c, broken).failure.is_some()
    };
    let mut i = 0;
    while i < best.faults.len() && runs < SHRINK_RUNS {
        let mut c = best.clone();
        c.faults.remove(i);
        if fails(&c, &mut runs) {
            best = c;
        } else {
            i += 1;
        }
    }
    for zero in [
        |c: &mut Schedule| c.duplicate = 0.0,
        |c: &mut Schedule| c.drop = 0.0,
        |c: &mut Schedule| c.max_delay_ms = 0,
    ] {
        let mut c = best.clone();
        zero(&mut c);
        if runs < SHRINK_RUNS && c != best && fails(&c, &mut runs) {
            best = c;
        }
    }
    best
}

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a decimal u64")),
        Err(_) => default,
    }
}

/// The schedules of this run: the replay file's one, or the seeds from the environment.
fn schedules() -> Vec<Schedule> {
    if let Ok(file) = std::env::var("FRTA_DST_REPLAY") {
        let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{file}: {e}"));
        let s = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        return vec![s];
    }
    let first = env_u64("FRTA_DST_SEED", DEFAULT_SEED);
    let count = env_u64("FRTA_DST_SCHEDULES", DEFAULT_SCHEDULES);
    (0..count)
        .map(|i| Schedule::generate(first.wrapping_add(i)))
        .collect()
}

/// The first schedule of `list` that fails with `broken` behaviour and passes without it,
/// and what failed.
fn first_failure(list: &[Schedule], broken: Broken) -> Option<(usize, String)> {
    list.iter().enumerate().find_map(|(i, s)| {
        let f = run(s, broken).failure?;
        run(s, Broken::default())
            .failure
            .is_none()
            .then_some((i, f))
    })
}

/// A failure told: its seed, its shrunk schedule in a file, the commands that replay them.
fn report_failure(s: &Schedule, failure: &str) -> String {
    let small = shrink(s, Broken::default());
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("dst-failures");
    let _ = std::fs::create_dir_all(&dir);
    let file = dir.join(format!("seed-{}.json", s.seed));
    let _ = std::fs::write(
        &file,
        serde_json::to_string_pretty(&small).unwrap_or_default(),
    );
    let again = run(&small, Broken::default()).failure.unwrap_or_default();
    format!(
        "schedule of seed {} failed: {failure}\n\
         shrunk to {} faults ({again}), written to {}\n\
         replay: FRTA_DST_SEED={} FRTA_DST_SCHEDULES=1 cargo test -p frta-net --test dst\n\
         or:     FRTA_DST_REPLAY={} cargo test -p frta-net --test dst every_schedule",
        s.seed,
        small.faults.len(),
        file.display(),
        s.seed,
        file.display(),
    )
}

#[test]
fn every_schedule_holds_every_promise() {
    let list = schedules();
    let started = std::time::Instant::now();
    let (mut events, mut quiet, mut faults, mut replicated, mut changes) = (0, 0, 0, 0, 0);
    for s in &list {
        let o = run(s, Broken::default());
        if let Some(f) = &o.failure {
            panic!("{}", report_failure(s, f));
        }
        events += o.events;
        quiet += o.quiet_checks;
        faults += s.faults.len();
        replicated += usize::from(s.stations > 1);
        changes += o
            .report
            .as_ref()
            .map_or(0, |r| r.net.leaders.len().saturating_sub(1));
    }
    println!(
        "dst: {replicated} schedules with 3 stations, {changes} leader changes (the leader crashed)"
    );
    let secs = started.elapsed().as_secs_f64();
    println!(
        "dst: {} schedules, {faults} faults, {events} events, {quiet} quiet checks, {:.1} s ({:.0} schedules/s)",
        list.len(),
        secs,
        list.len() as f64 / secs.max(1e-9)
    );
}

/// The schedule of `seed`, lockstep, with no fault of any kind.
fn faultless_lockstep(seed: u64) -> Schedule {
    let mut s = Schedule::generate(seed);
    s.lockstep = true;
    s.faults.clear();
    s.plan_kills.clear();
    s.stations = 1;
    (s.drop, s.duplicate, s.max_delay_ms) = (0.0, 0.0, 0);
    s
}

#[test]
fn lockstep_without_faults_is_the_simulators_run() {
    for seed in 0..40 {
        let s = faultless_lockstep(seed);
        let o = run(&s, Broken::default());
        assert_eq!(o.failure, None, "seed {seed}");
        let mission = mission_of(&s).expect("mission");
        let scenario = mission.scenario().expect("scenario");
        let frta = frta_alloc::Frta::new();
        let sim = frta_sim::simulate(
            &scenario,
            &frta,
            &mission.config,
            mission.run_seed(),
            0,
            &mut frta_sim::NoObserver,
        )
        .expect("simulate");
        let net = o.report.expect("a report").run;
        assert_eq!(net.without_runtime(), sim.without_runtime(), "seed {seed}");
    }
}

/// The lockstep team of every allocator, on `scenario` under `config`, computes the
/// simulator's run (the real machines over the simulated network, no faults).
fn every_allocator_is_the_simulators(scenario: &frta_sim::Scenario, config: &frta_sim::SimConfig) {
    for alg in ["FRTA", "SAL", "LAL", "FCFS", "FIA", "IFIS"] {
        for seed in 0..2 {
            let s = faultless_lockstep(seed);
            let mission = mission_for(&s, scenario, config.clone(), alg);
            let o = run_mission(&s, &mission, Broken::default());
            assert_eq!(o.failure, None, "{alg} seed {seed}");
            let allocator = frta_alloc::by_name(alg).expect("named");
            let sim = frta_sim::simulate(
                scenario,
                allocator.as_ref(),
                config,
                mission.run_seed(),
                0,
                &mut frta_sim::NoObserver,
            )
            .expect("simulate");
            let net = o.report.expect("a report").run;
            assert_eq!(
                net.without_runtime(),
                sim.without_runtime(),
                "{alg} seed {seed}"
            );
        }
    }
}

#[test]
fn lockstep_teams_are_the_simulators_static() {
    every_allocator_is_the_simulators(
        &frta_sim::Scenario::paper_instance(1).expect("instance"),
        &frta_sim::SimConfig::static_scenario(),
    );
}

#[test]
fn lockstep_teams_are_the_simulators_dynamic() {
    let config = frta_sim::SimConfig {
        failures: frta_sim::FailureModel::PerRobot { h: 3_000.0 },
        ..frta_sim::SimConfig::default()
    };
    every_allocator_is_the_simulators(
        &frta_sim::Scenario::paper_instance(1).expect("instance"),
        &config,
    );
    every_allocator_is_the_simulators(
        &frta_sim::Scenario::paper_instance(3).expect("instance"),
        &frta_sim::SimConfig::dynamic_scenario(),
    );
}

#[test]
fn lockstep_teams_are_the_simulators_firebird() {
    every_allocator_is_the_simulators(
        &frta_lab::firebird::dynamic_scenario().expect("firebird"),
        &frta_sim::SimConfig::static_scenario(),
    );
}

/// Every state of the small team within `bounds` holds every promise.
fn exhaustive(bounds: explore::Bounds) {
    let mission = explore::small_mission();
    let started = std::time::Instant::now();
    let e = explore::explore(&mission, bounds, Broken::default());
    println!(
        "exhaustive: 2 robots, 3 tasks, {} ticks, free-running, at most {} frames lost, {} \
         duplicated, {} robot crashed: {} states, {} transitions, {} distinct ends, depth {}, \
         {:.1} s",
        explore::MISSION_TICKS,
        bounds.drops,
        bounds.dups,
        bounds.crashes,
        e.states,
        e.transitions,
        e.ended,
        e.deepest,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(e.violation, None);
    assert!(e.ended > 0, "no run of the small team ended");
}

#[test]
fn every_state_of_a_small_team_with_two_frames_lost() {
    exhaustive(explore::Bounds {
        drops: 2,
        dups: 0,
        crashes: 0,
    });
}

#[test]
fn every_state_of_a_small_team_with_a_frame_duplicated() {
    exhaustive(explore::Bounds {
        drops: 0,
        dups: 1,
        crashes: 0,
    });
}

#[test]
fn every_state_of_a_small_team_with_a_robot_crashed() {
    exhaustive(explore::Bounds {
        drops: 0,
        dups: 0,
        crashes: 1,
    });
}

#[test]
fn the_exhaustive_search_catches_a_duplicated_hand_over_applied() {
    let mission = explore::small_mission();
    let broken = Broken {
        apply_duplicate_hand_over: true,
        ..Broken::default()
    };
    let bounds = explore::Bounds {
        drops: 0,
        dups: 1,
        crashes: 0,
    };
    let e = explore::explore(&mission, bounds, broken);
    println!("exhaustive, broken: {:?}", e.violation);
    assert!(e.violation.is_some(), "{e:?}");
}

#[test]
#[ignore = "a deeper search: about 100 000 states, 20 s in release"]
fn every_state_of_a_small_team_with_two_kinds_of_fault() {
    exhaustive(explore::Bounds {
        drops: 1,
        dups: 1,
        crashes: 0,
    });
    exhaustive(explore::Bounds {
        drops: 1,
        dups: 0,
        crashes: 1,
    });
}

/// A broken variant must fail within the default schedules.
fn caught(broken: Broken) -> String {
    let list: Vec<Schedule> = (0..DEFAULT_SCHEDULES)
        .map(|i| Schedule::generate(DEFAULT_SEED + i))
        .collect();
    let (i, failure) = first_failure(&list, broken)
        .unwrap_or_else(|| panic!("{broken:?} passed all {DEFAULT_SCHEDULES} default schedules"));
    println!(
        "{broken:?}: caught by schedule {i} (seed {}): {failure}",
        list[i].seed
    );
    failure
}

#[test]
fn accepting_an_older_epoch_is_caught() {
    caught(Broken {
        accept_older_epoch: true,
        ..Broken::default()
    });
}

#[test]
fn applying_a_duplicated_hand_over_is_caught() {
    caught(Broken {
        apply_duplicate_hand_over: true,
        ..Broken::default()
    });
}

#[test]
fn counting_a_completion_from_a_failed_robot_is_caught() {
    caught(Broken {
        count_failed_completion: true,
        ..Broken::default()
    });
}

#[test]
fn a_new_leader_that_does_not_reconcile_who_is_there_is_caught() {
    caught(Broken {
        skip_reconcile: true,
        ..Broken::default()
    });
}

#[test]
#[ignore = "a look at a few schedules"]
fn show() {
    for seed in 1..=8 {
        let s = Schedule::generate(seed);
        let o = run(&s, Broken::default());
        let r = o.report.as_ref().expect("report");
        println!(
            "seed {seed}: lockstep {} robots {} tasks {} ticks {} faults {} -> {:?} events {} completed {}/{} ticks {} transmissions {} refused {:?} reissues {}",
            s.lockstep,
            s.robots,
            s.tasks,
            s.mission_ticks,
            s.faults.len(),
            o.failure,
            o.events,
            r.run.completed,
            r.run.tasks,
            r.run.ticks,
            r.net.transmissions,
            r.net.refused,
            r.net.reissues.len()
        );
    }
}
