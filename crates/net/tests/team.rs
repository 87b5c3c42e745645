//! Teams of real processes on loopback: lockstep runs equal to the simulator's, and
//! free-running runs under real faults (SIGKILL, SIGSTOP past the lease, dropped
//! hand-overs, an intruder). Every run is bounded in time, sends traffic to 127.0.0.1 only,
//! and every child process is killed (by its own pid) and reaped by the launcher's guard.
//!
//! This test has its own `main`: the launcher starts this same binary in the team's roles.

use std::path::PathBuf;
use std::process::ExitCode;

use frta_net::plan::{Clock, Fault, Mission, Plan, Target};
use frta_net::report::TeamReport;
use frta_net::team::{Outcome, launch};
use frta_sim::{Scenario, SimConfig};
use frta_token::{RobotId, RobotStatus};

#[cfg(feature = "tls")]
#[path = "common/tls.rs"]
mod tls;

const SEED: u64 = 20_230_196;
const LEASE_MS: u64 = 1_000;

fn out(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("team")
        .join(name)
}

fn exe() -> PathBuf {
    std::env::current_exe().expect("the test's own path")
}

fn plan(name: &str, scenario: &Scenario, config: SimConfig) -> Plan {
    Plan::local(scenario, config, "FRTA", SEED, 0, out(name)).expect("ports")
}

fn instance1() -> Scenario {
    Scenario::paper_instance(1).expect("instance 1")
}

/// A lockstep run with the simulator alongside: `launch` fails with the first difference.
fn lockstep(
    name: &str,
    scenario: &Scenario,
    config: SimConfig,
    faults: Vec<Fault>,
) -> Result<(), String> {
    let p = {
        let base = plan(name, scenario, config);
        Plan {
            mission: Mission {
                compare_sim: true,
                faults,
                ..base.mission
            },
            ..base
        }
    };
    let o = launch(&p, &exe()).map_err(|e| e.to_string())?;
    all_reaped(&o)?;
    let r = &o.report;
    if r.net.processes != p.processes() {
        return Err(format!(
            "{} robot processes, {} robots",
            r.net.processes,
            scenario.robots.len()
        ));
    }
    once_at_most(r)?;
    println!(
        "    {name}: {} of {} completed, {} messages, {} failures, {} re-issues, hop p50 {:.3} ms",
        r.run.completed,
        r.run.tasks,
        r.run.messages,
        r.run.failures,
        r.net.reissues.len(),
        r.net.hop_latency_ms.p50
    );
    Ok(())
}

fn all_reaped(o: &Outcome) -> Result<(), String> {
    // Every robot process ended by itself (the mission's end, or its declared failure);
    // the killed ones were reaped.
    if o.killed_at_end > 0 {
        return Err(format!(
            "{} robot processes had to be killed at the end",
            o.killed_at_end
        ));
    }
    Ok(())
}

fn once_at_most(r: &TeamReport) -> Result<(), String> {
    if let Some(c) = r.completions.iter().find(|c| c.count > 1) {
        return Err(format!("task {} completed {} times", c.task, c.count));
    }
    let counted = r.completions.iter().filter(|c| c.count == 1).count() as u32;
    if counted != r.run.completed {
        return Err(format!(
            "{counted} completions counted, the report says {}",
            r.run.completed
        ));
    }
    Ok(())
}

/// After a fault: nothing completed twice, nothing lost (every task completed, claimed by a
/// live robot or unallocated), the token back within the lease plus 500 ms.
fn sound(r: &TeamReport, token_lost: bool) -> Result<(), String> {
    once_at_most(r)?;
    let t = &r.final_token;
    for &task in t.tasks() {
        let done = t.is_completed(task).map_err(|e| e.to_string())?;
        let by = t.claimant(task).map_err(|e| e.to_string())?;
        if let Some(robot) = by
            && !done
            && t.status(robot).map_err(|e| e.to_string())? == RobotStatus::Failed
        {
            return Err(format!("{task} is lost: claimed by failed {robot}"));
        }
        let counted = r
            .completions
            .iter()
            .any(|c| c.task == task.0 && c.count == 1);
        if done != counted {
            return Err(format!(
                "{task}: completed in the token {done}, counted {counted}"
            ));
        }
    }
    if token_lost {
        if r.net.reissues.is_empty() {
            return Err("the token was lost and never re-issued".into());
        }
        let back = r
            .net
            .recoveries_ms
            .first()
            .copied()
            .unwrap_or(f64::INFINITY);
        if back > (LEASE_MS + 500) as f64 {
            return Err(format!(
                "the token came back after {back:.0} ms (lease {LEASE_MS} ms)"
            ));
        }
    }
    Ok(())
}

fn free(
    name: &str,
    faults: Vec<Fault>,
    tweak: impl FnOnce(Plan) -> Plan,
) -> Result<TeamReport, String> {
    let p = tweak({
        let base = plan(name, &instance1(), SimConfig::static_scenario());
        Plan {
            mission: Mission {
                clock: Clock::FreeRunning { tick_ms: 10 },
                lease_ms: LEASE_MS,
                faults,
                ..base.mission
            },
            ..base
        }
    });
    let o = launch(&p, &exe()).map_err(|e| e.to_string())?;
    all_reaped(&o)?;
    let r = o.report;
    println!(
        "    {name}: {} of {} completed, {} failures, re-issues {:?}, detections {:?}, back after {:?} ms, {} transmissions ({} resent, {} dropped), refused {:?}",
        r.run.completed,
        r.run.tasks,
        r.run.failures,
        r.net.reissues,
        r.net.detections,
        r.net.recoveries_ms.first(),
        r.net.transmissions,
        r.net.retransmissions,
        r.net.dropped,
        r.net.refused
    );
    Ok(r)
}

fn kill(target: Target, tick: u32) -> Fault {
    Fault::Kill { target, tick }
}

/// A named test case.
type Case = (&'static str, fn() -> Result<(), String>);

fn cases() -> Vec<Case> {
    vec![
        ("lockstep_instance1_static_is_the_simulators_run", || {
            lockstep("static", &instance1(), SimConfig::static_scenario(), vec![])
        }),
        ("lockstep_instance1_dynamic_is_the_simulators_run", || {
            lockstep(
                "dynamic",
                &instance1(),
                SimConfig::dynamic_scenario(),
                vec![],
            )
        }),
        ("lockstep_firebird_is_the_simulators_run", || {
            let s = frta_lab::firebird::scenario().map_err(|e| e.to_string())?;
            lockstep("firebird", &s, SimConfig::static_scenario(), vec![])?;
            let d = frta_lab::firebird::dynamic_scenario().map_err(|e| e.to_string())?;
            lockstep("firebird-dynamic", &d, SimConfig::static_scenario(), vec![])
        }),
        (
            "lockstep_instance4_through_a_router_is_the_simulators_run",
            || {
                let s = Scenario::paper_instance(4).map_err(|e| e.to_string())?;
                lockstep("instance4", &s, SimConfig::static_scenario(), vec![])?;
                lockstep(
                    "instance4-dynamic",
                    &s,
                    SimConfig::dynamic_scenario(),
                    vec![],
                )
            },
        ),
        (
            "lockstep_three_robots_a_process_is_the_simulators_run",
            || {
                let s = Scenario::paper_instance(2).map_err(|e| e.to_string())?;
                let endpoint = format!(
                    "tcp/127.0.0.1:{}",
                    frta_net::transport::free_ports(1).map_err(|e| e.to_string())?[0]
                );
                let p = {
                    let base = plan("three-a-process", &s, SimConfig::static_scenario());
                    Plan {
                        mission: Mission {
                            compare_sim: true,
                            ..base.mission
                        },
                        robots_per_process: 3,
                        topology: frta_net::plan::Topology::Router { endpoint },
                        ..base
                    }
                };
                let o = launch(&p, &exe()).map_err(|e| e.to_string())?;
                all_reaped(&o)?;
                if o.report.net.processes != 3 {
                    return Err(format!(
                        "{} robot processes, 3 expected",
                        o.report.net.processes
                    ));
                }
                once_at_most(&o.report)
            },
        ),
        (
            "lockstep_kill_of_a_non_holder_is_the_simulators_run",
            || {
                lockstep(
                    "kill-3",
                    &instance1(),
                    SimConfig::static_scenario(),
                    vec![kill(Target::Robot(RobotId(3)), 40)],
                )
            },
        ),
        ("lockstep_kill_of_the_holder_is_the_simulators_run", || {
            lockstep(
                "kill-holder",
                &instance1(),
                SimConfig::static_scenario(),
                vec![kill(Target::Holder, 40)],
            )
        }),
        (
            "lockstep_with_an_intruder_is_still_the_simulators_run",
            || {
                let key = out("lockstep-key");
                std::fs::create_dir_all(out("")).map_err(|e| e.to_string())?;
                std::fs::write(&key, b"another mission secret, 32 bytes")
                    .map_err(|e| e.to_string())?;
                let p = {
                    let base = plan(
                        "lockstep-intruder",
                        &instance1(),
                        SimConfig::dynamic_scenario(),
                    );
                    Plan {
                        mission: Mission {
                            compare_sim: true,
                            ..base.mission
                        },
                        key_file: Some(key),
                        intruder_every_ms: Some(5),
                        ..base
                    }
                };
                let o = launch(&p, &exe()).map_err(|e| e.to_string())?;
                all_reaped(&o)?;
                let refused: u64 = o.report.net.refused.values().sum();
                println!("    lockstep-intruder: refused {:?}", o.report.net.refused);
                if refused == 0 {
                    return Err("the intruder's frames were not refused".into());
                }
                once_at_most(&o.report)
            },
        ),
        ("free_sigkill_of_a_non_holder", || {
            let r = free(
                "free-kill-3",
                vec![kill(Target::Robot(RobotId(3)), 40)],
                |p| p,
            )?;
            expect_failures(&r, 1)?;
            sound(&r, false)
        }),
        ("free_sigkill_of_the_holder", || {
            let r = free("free-kill-holder", vec![kill(Target::Holder, 40)], |p| p)?;
            expect_failures(&r, 1)?;
            sound(&r, true)
        }),
        ("free_sigstop_past_the_lease_then_sigcont", || {
            let pause = Fault::Pause {
                target: Target::Holder,
                tick: 40,
                ms: 3 * LEASE_MS,
            };
            let r = free("free-pause-holder", vec![pause], |p| p)?;
            expect_failures(&r, 1)?;
            let d = r.net.detections.first().map_or(f64::INFINITY, |d| d.ms);
            if d < (LEASE_MS / 2) as f64 || d > (LEASE_MS + 500) as f64 {
                return Err(format!(
                    "a paused robot detected after {d:.0} ms (lease {LEASE_MS} ms)"
                ));
            }
            sound(&r, true)
        }),
        ("free_twenty_percent_of_hand_overs_dropped", || {
            let r = free("free-drop", vec![], |p| Plan {
                mission: Mission {
                    drop: 0.2,
                    seed: SEED + 1,
                    ..p.mission
                },
                ..p
            })?;
            if r.net.dropped == 0 || r.net.retransmissions < r.net.dropped {
                return Err(format!(
                    "{} dropped, {} resent",
                    r.net.dropped, r.net.retransmissions
                ));
            }
            sound(&r, false)
        }),
        ("free_intruder_forged_and_replayed_frames_refused", || {
            let key = out("intruder-key");
            std::fs::create_dir_all(out("")).map_err(|e| e.to_string())?;
            std::fs::write(&key, b"the mission's own secret, 32 b..").map_err(|e| e.to_string())?;
            let r = free("free-intruder", vec![], |p| Plan {
                key_file: Some(key),
                intruder_every_ms: Some(5),
                ..p
            })?;
            for reason in ["tag", "replay"] {
                if r.net.refused.get(reason).copied().unwrap_or(0) == 0 {
                    return Err(format!(
                        "no frame refused for {reason}: {:?}",
                        r.net.refused
                    ));
                }
            }
            if r.run.failures != 0 || !r.net.reissues.is_empty() {
                return Err("the intruder changed the mission".into());
            }
            sound(&r, false)
        }),
        ("free_team_without_a_key_is_given_one", || {
            let r = free("free-default-key", vec![], |p| Plan {
                intruder_every_ms: Some(5),
                ..p
            })?;
            let key = out("free-default-key").join(frta_net::team::KEY_FILE);
            let meta = std::fs::metadata(&key).map_err(|e| format!("{}: {e}", key.display()))?;
            use std::os::unix::fs::PermissionsExt;
            if meta.len() != frta_net::team::KEY_BYTES as u64
                || meta.permissions().mode() & 0o077 != 0
            {
                return Err(format!(
                    "{}: {} bytes, mode {:o}",
                    key.display(),
                    meta.len(),
                    meta.permissions().mode()
                ));
            }
            if r.net.insecure || r.net.refused.get("tag").copied().unwrap_or(0) == 0 {
                return Err(format!(
                    "insecure {}, refused {:?}",
                    r.net.insecure, r.net.refused
                ));
            }
            sound(&r, false)
        }),
        ("free_team_over_mutual_tls_completes", tls_team),
        (
            "free_three_stations_survive_the_leaders_kill",
            three_stations_kill,
        ),
        ("free_one_station_killed_stops_the_mission", || {
            match free("free-one-station-kill", vec![kill(Target::Base, 40)], |p| p) {
                Err(e) if e.contains("the mission stopped") => Ok(()),
                other => Err(format!("expected the mission to stop, got {other:?}")),
            }
        }),
        (
            "free_three_stations_partition_of_the_leader_and_two_robots",
            three_stations_partition,
        ),
        (
            "free_three_stations_under_a_schedule_of_partitions",
            three_stations_nemesis,
        ),
        (
            "free_real_partition_leaves_the_base_stations_side_running",
            partition_of_two_robots,
        ),
    ]
}

/// A free-running team over `tls/127.0.0.1:PORT` endpoints with mutual TLS, certificates of
/// one authority made here (`--features tls`; skipped with a message without it).
#[cfg(feature = "tls")]
fn tls_team() -> Result<(), String> {
    let json5 = tls::authority(&out("tls-certs"), "team")?.peer();
    let to_tls = |e: &String| e.replacen("tcp/", "tls/", 1);
    let r = free("free-tls", vec![], |p| Plan {
        mission: Mission {
            lease_ms: 3 * LEASE_MS,
            ..p.mission
        },
        base_endpoint: to_tls(&p.base_endpoint),
        robot_endpoints: p.robot_endpoints.iter().map(to_tls).collect(),
        zenoh_json5: Some(json5),
        ..p
    })?;
    // zenoh-link-tls 1.10.2 (the newest) reads and writes one rustls stream from two tasks at
    // once (eclipse-zenoh/zenoh#2557, open): now and then a TLS link fails under traffic, and
    // its robot, alive, loses its liveliness and is declared failed (1 run in 7 here, with a
    // 3 s or a 10 s lease alike: no lease runs out). Safety holds whatever (`sound`); one such
    // false failure is reported, not failed on, until zenoh fixes its link.
    if r.run.completed == 0 || r.run.failures > TLS_FALSE_FAILURES {
        return Err(format!(
            "{} completed, {} failures",
            r.run.completed, r.run.failures
        ));
    }
    if r.run.failures > 0 {
        println!(
            "    note: {} robot declared failed by a TLS link's loss (zenoh#2557)",
            r.run.failures
        );
    }
    sound(&r, false)
}

/// The false failures a TLS team may show (see `tls_team`).
#[cfg(feature = "tls")]
const TLS_FALSE_FAILURES: u32 = 1;

#[cfg(not(feature = "tls"))]
fn tls_team() -> Result<(), String> {
    println!("    skipped: built without the tls feature (cargo test --features tls)");
    Ok(())
}

/// A plan of three stations on loopback.
fn three_stations(p: Plan) -> Plan {
    let ports = frta_net::transport::free_ports(2).expect("ports for the stations");
    Plan {
        stations: 3,
        station_endpoints: ports.iter().map(|p| format!("tcp/127.0.0.1:{p}")).collect(),
        ..p
    }
}

fn leaders_changed(r: &TeamReport) -> Result<(), String> {
    if r.net.leaders.len() < 2 || r.net.failovers_ms.is_empty() {
        return Err(format!(
            "leaders {:?}, fail-overs {:?} ms",
            r.net.leaders, r.net.failovers_ms
        ));
    }
    println!(
        "    leaders {:?}, fail-overs {:?} ms",
        r.net.leaders, r.net.failovers_ms
    );
    Ok(())
}

/// Three stations, the leader killed at tick 40: another takes over and the mission ends,
/// nothing doubled or lost.
fn three_stations_kill() -> Result<(), String> {
    let r = free(
        "free-stations-kill",
        vec![kill(Target::Base, 40)],
        three_stations,
    )?;
    leaders_changed(&r)?;
    if r.run.completed == 0 {
        return Err("nothing completed".into());
    }
    sound(&r, false)
}

/// A run with real partitions, or `None` (and a line saying so) when this machine cannot make
/// network namespaces and `FRTA_REQUIRE_NETNS` is not set.
fn partitioned(run: Result<TeamReport, String>) -> Result<Option<TeamReport>, String> {
    match run {
        Err(e) if e.starts_with("unavailable") && std::env::var("FRTA_REQUIRE_NETNS").is_err() => {
            println!("    skipped (set FRTA_REQUIRE_NETNS=1 to require it): {e}");
            Ok(None)
        }
        other => other.map(Some),
    }
}

/// No completion counted from `robots` while `applied` cut them off (50 ms after its start,
/// as the launcher saw it, to its end).
fn nothing_counted_while_cut_off(
    r: &TeamReport,
    applied: &frta_net::nemesis::AppliedPartition,
    robots: &[u32],
) -> Result<(), String> {
    let to = applied.to_ms.ok_or("a partition never healed")?;
    match r
        .net
        .counted
        .iter()
        .find(|c| robots.contains(&c.robot) && c.ms > applied.from_ms + 50.0 && c.ms < to)
    {
        Some(c) => Err(format!(
            "{c:?} counted from {robots:?} while cut off ({applied:?})"
        )),
        None => Ok(()),
    }
}

/// Three stations; the leader and robots 0 and 1 cut off for 2 s from tick 40 (20 ms
/// ticks): the majority side elects a new leader and goes on, the minority counts nothing
/// while cut off, the mission ends with nothing doubled or lost. Needs root (skipped
/// without, unless `FRTA_REQUIRE_NETNS=1`).
fn three_stations_partition() -> Result<(), String> {
    let cut = frta_net::plan::Partition::parse("0,1,base@40:2000").map_err(|e| e.to_string())?;
    let Some(r) = partitioned(free("free-stations-partition", vec![], |p| {
        three_stations(Plan {
            mission: Mission {
                clock: Clock::FreeRunning { tick_ms: 20 },
                ..p.mission
            },
            partitions: vec![cut],
            ..p
        })
    }))?
    else {
        return Ok(());
    };
    leaders_changed(&r)?;
    let [applied] = r.net.partitions.as_slice() else {
        return Err(format!("partitions carried out: {:?}", r.net.partitions));
    };
    nothing_counted_while_cut_off(&r, applied, &[0, 1])?;
    sound(&r, false)
}

/// A schedule of real partitions over three stations, in the manner of Jepsen's nemesis:
/// the leader cut off alone, then a minority of robots, then a split of one station and
/// half the robots from the rest, each healed after 1.2 s. Afterwards: nothing completed
/// twice, nothing lost, the mission ended, and no robot on a side without a majority of
/// stations had a completion counted while it was cut off. Needs root (skipped without,
/// unless `FRTA_REQUIRE_NETNS=1`).
fn three_stations_nemesis() -> Result<(), String> {
    let schedule = ["base@30:1200", "4,5@110:1200", "station:0,0,1,2@190:1200"];
    let cuts = schedule
        .iter()
        .map(|p| frta_net::plan::Partition::parse(p).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(r) = partitioned(free("free-stations-nemesis", vec![], |p| {
        three_stations(Plan {
            mission: Mission {
                clock: Clock::FreeRunning { tick_ms: 20 },
                ..p.mission
            },
            partitions: cuts,
            ..p
        })
    }))?
    else {
        return Ok(());
    };
    if r.net.partitions.len() != schedule.len() {
        return Err(format!("partitions carried out: {:?}", r.net.partitions));
    }
    for applied in &r.net.partitions {
        let stations_in = applied
            .group
            .iter()
            .filter(|m| {
                matches!(
                    m,
                    frta_net::plan::Member::Base | frta_net::plan::Member::Station(_)
                )
            })
            .count();
        let group_robots: Vec<u32> = applied
            .group
            .iter()
            .filter_map(|m| match m {
                frta_net::plan::Member::Robot(r) => Some(r.0),
                _ => None,
            })
            .collect();
        // The side without two of the three stations.
        let minority: Vec<u32> = if stations_in >= 2 {
            (0..6).filter(|r| !group_robots.contains(r)).collect()
        } else {
            group_robots
        };
        nothing_counted_while_cut_off(&r, applied, &minority)?;
    }
    println!(
        "    leaders {:?}, fail-overs {:?} ms",
        r.net.leaders, r.net.failovers_ms
    );
    sound(&r, false)
}

/// A real partition of robots 0 and 1 (every process in a network namespace of its own):
/// the base station's side runs to the end, the cut-off robots are declared failed and
/// fence themselves, and nothing they did while cut off is counted. Needs root and
/// iproute2: skipped with a message without them, unless `FRTA_REQUIRE_NETNS=1`.
fn partition_of_two_robots() -> Result<(), String> {
    // Longer than the lease and the fence together (1 000 + 1 400 ms): a link that lingers
    // on close would silence the base station's side for longer than its robots wait.
    let cut = frta_net::plan::Partition::parse("0,1@40:3000").map_err(|e| e.to_string())?;
    let Some(r) = partitioned(free("free-partition", vec![], |p| Plan {
        mission: Mission {
            clock: Clock::FreeRunning { tick_ms: 20 },
            ..p.mission
        },
        partitions: vec![cut],
        ..p
    }))?
    else {
        return Ok(());
    };
    expect_failures(&r, 2)?;
    sound(&r, false)?;
    let [applied] = r.net.partitions.as_slice() else {
        return Err(format!("partitions carried out: {:?}", r.net.partitions));
    };
    nothing_counted_while_cut_off(&r, applied, &[0, 1])?;
    for id in 0..6 {
        let log = std::fs::read_to_string(out("free-partition").join(format!("robot-{id}.log")))
            .map_err(|e| e.to_string())?;
        let end = log.lines().last().unwrap_or("");
        let want = if id <= 1 {
            ["CutOff", "DeclaredFailed"]
        } else {
            ["MissionEnded"; 2]
        };
        if !want.iter().any(|w| end.ends_with(w)) {
            return Err(format!("robot {id} ended {end:?}, expected {want:?}"));
        }
    }
    Ok(())
}

fn expect_failures(r: &TeamReport, n: u32) -> Result<(), String> {
    if r.run.failures != n {
        return Err(format!("{} failures, {n} expected", r.run.failures));
    }
    Ok(())
}

fn main() -> ExitCode {
    frta_net::team::exit_if_role();
    // As libtest: names to run (any that contains one), `--skip NAME` to leave out.
    let (mut filters, mut skips) = (Vec::new(), Vec::new());
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--skip" {
            skips.extend(args.next());
        } else if !a.starts_with('-') {
            filters.push(a);
        }
    }
    let mut failed = 0;
    let cases = cases();
    let chosen: Vec<_> = cases
        .iter()
        .filter(|(name, _)| filters.is_empty() || filters.iter().any(|f| name.contains(f.as_str())))
        .filter(|(name, _)| !skips.iter().any(|s| name.contains(s.as_str())))
        .collect();
    println!("\nrunning {} tests", chosen.len());
    for (name, case) in chosen {
        // Each case's wall time, as `cargo test -- --report-time` would: the team step is
        // the test step's longest, and CI's budget is spent case by case.
        let started = std::time::Instant::now();
        let result = case();
        let secs = started.elapsed().as_secs_f64();
        match result {
            Ok(()) => println!("test {name} ... ok ({secs:.1} s)"),
            Err(e) => {
                failed += 1;
                println!("test {name} ... FAILED ({secs:.1} s): {e}");
            }
        }
    }
    println!(
        "\ntest result: {}. {failed} failed",
        if failed == 0 { "ok" } else { "FAILED" }
    );
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
