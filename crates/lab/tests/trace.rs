//! Run traces: replaying a trace's events rebuilds the run's final allocation and report
//! figures; motion segments interpolate to every robot's position at every tick; JSON Lines
//! round-trip; instance 4's dynamic trace stays under its size budget.

use frta_alloc::paper_algorithms;
use frta_lab::trace::{Ended, Record, Tracer, read_jsonl, replay, write_jsonl};
use frta_sim::{
    Observer, PassEvent, Scenario, SimConfig, TaskStatus, Tokens, World, WorldView, simulate,
};
use frta_token::{RobotId, TaskId};

/// The tracer, plus every robot's position at every tick, to check the segments against.
struct Both {
    tracer: Tracer,
    positions: Vec<(u32, u32, [f64; 2])>,
}

impl Observer for Both {
    fn on_tick(&mut self, tick: u32, world: &WorldView<'_>) {
        self.tracer.on_tick(tick, world);
        for r in world.robots {
            self.positions
                .push((tick, r.id.0, [r.position.x, r.position.y]));
        }
    }
    fn on_pass(&mut self, tick: u32, pass: &PassEvent<'_>) {
        self.tracer.on_pass(tick, pass);
    }
    fn on_failure(&mut self, tick: u32, robot: RobotId, released: &[TaskId], to: Option<RobotId>) {
        self.tracer.on_failure(tick, robot, released, to);
    }
}

fn ended(st: &TaskStatus, world: &World<'_>) -> Ended {
    let id = |i: usize| world.robots()[i].id.0;
    match *st {
        TaskStatus::Pending => Ended::Pending,
        TaskStatus::Open => Ended::Open,
        TaskStatus::Claimed { robot, .. } => Ended::Claimed { robot: id(robot) },
        TaskStatus::Completed { robot, .. } => Ended::Completed { robot: id(robot) },
        TaskStatus::Missed { .. } => Ended::Missed,
    }
}

/// Where robot `id` is at `tick` according to the trace's segments.
fn position(records: &[Record], id: u32, tick: u32, start: [f64; 2]) -> [f64; 2] {
    let mut at = start;
    for r in records {
        if let Record::Move {
            robot,
            from,
            to,
            t0,
            t1,
        } = r
            && *robot == id
        {
            if (*t0..=*t1).contains(&tick) {
                let f = f64::from(tick - t0) / f64::from(t1 - t0);
                return [
                    from[0] + (to[0] - from[0]) * f,
                    from[1] + (to[1] - from[1]) * f,
                ];
            }
            if *t1 < tick {
                at = *to;
            }
        }
    }
    at
}

fn check(scenario: &Scenario, config: &SimConfig, seed: u64) {
    for a in paper_algorithms() {
        let mut both = Both {
            tracer: Tracer::new(scenario, config, a.name(), seed, 0),
            positions: Vec::new(),
        };
        let mut world = World::new(scenario, a.as_ref(), config, seed, 0).expect("valid");
        while !world.is_done() {
            world.step_observed(&mut both).expect("steps");
        }
        let report = world.report();
        let records = both.tracer.finish(&report);
        let again = replay(&records).expect("replays");
        let mut expected: Vec<(u32, Ended)> = scenario
            .tasks
            .iter()
            .zip(world.task_status())
            .map(|(t, st)| (t.id, ended(st, &world)))
            .collect();
        expected.sort_unstable_by_key(|e| e.0);
        assert_eq!(again.tasks, expected, "{}: final allocation", a.name());
        assert_eq!(again.completed, report.completed, "{}", a.name());
        assert_eq!(again.reward_sum, report.reward_sum, "{}", a.name());
        assert_eq!(again.messages, report.messages, "{}", a.name());
        assert_eq!(again.failures, report.failures, "{}", a.name());
        let Some(Record::Tick {
            completed,
            messages,
            ..
        }) = records
            .iter()
            .rev()
            .find(|r| matches!(r, Record::Tick { .. }))
        else {
            panic!("no tick record")
        };
        assert_eq!((*completed, *messages), (report.completed, report.messages));
        // Segments give every robot's position at every tick (checked on a sample).
        for (n, &(tick, id, p)) in both.positions.iter().enumerate() {
            if n % 97 != 0 {
                continue;
            }
            let spec = scenario.robots.iter().find(|r| r.id == id).expect("robot");
            let q = position(&records, id, tick, [spec.x, spec.y]);
            assert!(
                (q[0] - p[0]).abs() < 1e-6 && (q[1] - p[1]).abs() < 1e-6,
                "{}: robot {id} at tick {tick}: trace {q:?}, run {p:?}",
                a.name()
            );
        }
        // JSON Lines round trip.
        let mut bytes = Vec::new();
        write_jsonl(&records, &mut bytes).expect("writes");
        let read = read_jsonl(&mut bytes.as_slice(), "trace").expect("reads");
        assert_eq!(read, records, "{}: JSON Lines round trip", a.name());
    }
}

#[test]
fn replay_rebuilds_instance_1_static_and_dynamic() {
    let s = Scenario::paper_instance(1).expect("shipped");
    check(&s, &SimConfig::static_scenario(), 3);
    check(&s, &SimConfig::dynamic_scenario(), 4);
}

#[test]
fn replay_rebuilds_instance_4_dynamic_within_the_size_budget() {
    let s = Scenario::paper_instance(4).expect("shipped");
    check(&s, &SimConfig::dynamic_scenario(), 5);
    let frta = frta_alloc::Frta::new();
    let cfg = SimConfig::dynamic_scenario();
    let mut tracer = Tracer::new(&s, &cfg, "FRTA", 5, 0);
    let report = simulate(&s, &frta, &cfg, 5, 0, &mut tracer).expect("runs");
    let mut bytes = Vec::new();
    write_jsonl(&tracer.finish(&report), &mut bytes).expect("writes");
    assert!(
        bytes.len() < 2 << 20,
        "instance 4 dynamic trace: {} bytes",
        bytes.len()
    );
}

/// The scale-out mode's regions report into one trace; it replays to the merged report.
#[test]
fn a_scale_out_run_replays() {
    let s = Scenario::paper_instance(4).expect("shipped");
    let cfg = SimConfig {
        tokens: Tokens::Count(4),
        ..SimConfig::dynamic_scenario()
    };
    let frta = frta_alloc::Frta::new();
    let mut tracer = Tracer::new(&s, &cfg, "FRTA", 2, 0);
    let report = simulate(&s, &frta, &cfg, 2, 0, &mut tracer).expect("runs");
    let records = tracer.finish(&report);
    let again = replay(&records).expect("replays");
    assert_eq!(again.completed, report.completed);
    assert_eq!(again.messages, report.messages);
    let ticks: Vec<u32> = records
        .iter()
        .filter_map(|r| match r {
            Record::Tick { tick, .. } => Some(*tick),
            _ => None,
        })
        .collect();
    assert!(
        ticks.windows(2).all(|w| w[0] < w[1]),
        "one tick record per tick"
    );
}

#[test]
fn bad_traces_are_refused() {
    let e = read_jsonl(&mut "{\"type\":\"nope\"}\n".as_bytes(), "t.jsonl").expect_err("bad");
    assert!(e.to_string().contains("t.jsonl"), "{e}");
    assert!(replay(&[]).is_err());
}

/// Seeds travel as decimal strings, the master seed with them, and the page names the run
/// by the master seed and run index as given (a JavaScript number would round a 64-bit seed:
/// 12354772003812195925 once showed as 12354772003812196000).
#[test]
fn seeds_are_written_whole() {
    let s = Scenario::paper_instance(1).expect("shipped");
    let cfg = SimConfig::static_scenario();
    let frta = frta_alloc::Frta::new();
    let (master, run) = (3_u64, 0_u64);
    let seed = frta_sim::rng::run_seed(master, run);
    assert!(seed > 1 << 53, "a seed JavaScript cannot hold exactly");
    let mut tracer = Tracer::new(&s, &cfg, "FRTA", seed, run).with_master_seed(master);
    let report = simulate(&s, &frta, &cfg, seed, run, &mut tracer).expect("runs");
    let records = tracer.finish(&report);
    let mut bytes = Vec::new();
    write_jsonl(&records, &mut bytes).expect("writes");
    let text = String::from_utf8(bytes).expect("utf-8");
    let first = text.lines().next().expect("a header");
    assert!(
        first.contains(&format!(r#""seed":"{seed}""#)),
        "{}",
        &first[..200.min(first.len())]
    );
    assert!(first.contains(r#""master_seed":"3""#));
    let back = frta_lab::trace::read_jsonl(&mut text.as_bytes(), "t").expect("reads");
    let Some(Record::Header(h)) = back.first() else {
        panic!("no header")
    };
    assert_eq!((h.seed, h.master_seed, h.run), (seed, Some(master), run));
    // A format-1 header (the seed a number, no master seed) still reads.
    let old = first
        .replace(&format!(r#""seed":"{seed}""#), r#""seed":42"#)
        .replace(r#","master_seed":"3""#, "");
    let rest: String = text.lines().skip(1).map(|l| format!("{l}\n")).collect();
    let old_trace = format!("{old}\n{rest}");
    let back = frta_lab::trace::read_jsonl(&mut old_trace.as_bytes(), "old").expect("reads");
    let Some(Record::Header(h)) = back.first() else {
        panic!("no header")
    };
    assert_eq!((h.seed, h.master_seed), (42, None));
    let page = frta_lab::viewer::page(&[&records]).expect("a page");
    assert!(page.contains(&format!(r#""seed":"{seed}""#)));
    assert!(page.contains(r#""master_seed":"3""#));
}
