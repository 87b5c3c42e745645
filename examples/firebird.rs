//! The paper's real-robot experiment (three FireBird V robots, twelve colour tasks on a
//! 12 x 12 grid), static and dynamic (MR3 fails at 15 s), with FRTA. Prints a text picture of
//! the grid and the final allocation per robot in the layout of the paper's Table 6.
//!
//! `cargo run --release --example firebird [-- --seed S]`

use std::collections::BTreeMap;
use std::process::ExitCode;

mod common;

use frta::lab::firebird::{self, CELL, ROBOT_NAMES, TASK_NAMES, TICKS_PER_SECOND};
use frta::sim::{Observer, PassEvent, Scenario, SimConfig, WorldView, simulate};
use frta::token::{RobotId, TaskId};

#[derive(Default)]
struct Log {
    picks: BTreeMap<u32, Vec<(TaskId, u32)>>,
    done: BTreeMap<u32, u32>,
    failed: Vec<(u32, u32)>,
    released: Vec<(u32, TaskId)>,
}

impl Observer for Log {
    fn on_pass(&mut self, tick: u32, pass: &PassEvent<'_>) {
        for p in &pass.selection.picks {
            self.picks
                .entry(pass.holder.0)
                .or_default()
                .push((p.task, tick));
        }
    }
    fn on_tick(&mut self, tick: u32, w: &WorldView<'_>) {
        for t in w.tasks {
            if w.token.is_completed(TaskId(t.id)).unwrap_or(false) {
                self.done.entry(t.id).or_insert(tick);
            }
        }
    }
    fn on_failure(
        &mut self,
        tick: u32,
        robot: RobotId,
        released: &[TaskId],
        _reissued: Option<RobotId>,
    ) {
        self.failed.push((robot.0, tick));
        self.released.extend(released.iter().map(|t| (robot.0, *t)));
    }
}

fn picture(s: &Scenario) -> String {
    let mut grid = vec![vec![" . ".to_owned(); 12]; 12];
    for t in &s.tasks {
        let (c, r) = ((t.x / CELL) as usize, (t.y / CELL) as usize);
        grid[r][c] = format!("{:<3}", TASK_NAMES[t.id as usize]);
    }
    for r in &s.robots {
        let (c, row) = ((r.x / CELL) as usize, (r.y / CELL) as usize);
        grid[row][c] = format!("{:<3}", ROBOT_NAMES[r.id as usize]);
    }
    let mut out = String::new();
    for row in grid.iter().rev() {
        out.push_str("  ");
        for cell in row {
            out.push_str(cell);
        }
        out.push('\n');
    }
    out
}

fn secs(tick: u32) -> f64 {
    f64::from(tick) / f64::from(TICKS_PER_SECOND)
}

/// The paper's FireBird V experiment (three robots, twelve tasks), static and dynamic.
#[derive(clap::Parser, Debug)]
#[command(name = "firebird", version)]
struct Args {
    /// Seed of the run shown in detail.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() -> ExitCode {
    let seed = common::parse_args::<Args>("firebird").seed;
    match report(seed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("firebird: {e}");
            ExitCode::from(1)
        }
    }
}

fn report(seed: u64) -> Result<(), frta::sim::SimError> {
    let frta = frta::alloc::Frta::new();
    let scenario = firebird::scenario()?;
    // How often do the first picks match the paper's over many seeds?
    let mut matching = 0;
    let mut complete = 0;
    for k in 0..100u64 {
        let mut log = Log::default();
        if let Ok(r) = simulate(&scenario, &frta, &SimConfig::default(), k, 0, &mut log) {
            let first = |id: u32| log.picks.get(&id).and_then(|v| v.first()).map(|(t, _)| t.0);
            // R1 is task 0, B3 task 5, R3 task 2.
            matching +=
                usize::from(first(0) == Some(0) && first(1) == Some(5) && first(2) == Some(2));
            complete += usize::from(r.completed == r.tasks);
        }
    }
    println!(
        "Over seeds 0-99: first picks as in the paper (MR1 R1, MR2 B3, MR3 R3) in {matching} runs; all 12 tasks done in {complete}.\n"
    );
    for (title, s) in [
        ("Static", firebird::scenario()?),
        ("Dynamic (MR3 fails at 15 s)", firebird::dynamic_scenario()?),
    ] {
        println!("== {title}: FireBird V experiment, FRTA, seed {seed}\n");
        println!("{}", picture(&s));
        let mut log = Log::default();
        let r = simulate(&s, &frta, &SimConfig::default(), seed, 0, &mut log)?;
        println!("  robot tasks in allocation order (allocated at / completed at, seconds)");
        for (id, name) in ROBOT_NAMES.iter().enumerate() {
            let tasks: Vec<String> = log
                .picks
                .get(&(id as u32))
                .map(|v| {
                    v.iter()
                        .map(|(t, at)| {
                            let done = if log.released.contains(&(id as u32, *t)) {
                                "released".to_owned()
                            } else {
                                log.done
                                    .get(&t.0)
                                    .map_or("-".to_owned(), |d| format!("{:.1}", secs(*d)))
                            };
                            format!("{} ({:.1}/{done})", TASK_NAMES[t.0 as usize], secs(*at))
                        })
                        .collect()
                })
                .unwrap_or_default();
            let fail = log
                .failed
                .iter()
                .find(|(r, _)| *r == id as u32)
                .map(|(_, t)| format!("  [failed at {:.1} s]", secs(*t)))
                .unwrap_or_default();
            println!("  {name:<5} {}{fail}", tasks.join(", "));
        }
        let first: Vec<String> = (0..3u32)
            .map(|id| {
                log.picks
                    .get(&id)
                    .and_then(|v| v.first())
                    .map_or("-".into(), |(t, _)| TASK_NAMES[t.0 as usize].to_owned())
            })
            .collect();
        println!(
            "\n  completed {}/{} tasks in {:.1} s; {} messages; first picks MR1 {}, MR2 {}, MR3 {} (paper: R1, B3, R3)\n",
            r.completed,
            r.tasks,
            secs(r.ticks),
            r.messages,
            first[0],
            first[1],
            first[2]
        );
    }
    Ok(())
}
