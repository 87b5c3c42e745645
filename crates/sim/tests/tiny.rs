//! Hand-checked tiny scenarios: motion, arrival, execution, termination, failures.

use frta_alloc::{Fia, Frta};
use frta_sim::{
    Arrival, NoObserver, Observer, RunReport, Scenario, SimConfig, SimError, WorldView, simulate,
};

fn scenario(robots: &str, tasks: &str, mission: u32) -> Scenario {
    let json = format!(
        r#"{{"name": "tiny", "world": {{"width": 100, "height": 100}}, "mission_ticks": {mission},
            "affinity_table": {{"values": [[1.0, 0.0], [0.0, 1.0]]}},
            "robots": [{robots}], "tasks": [{tasks}]}}"#
    );
    Scenario::from_json(&json, "tiny").expect("valid scenario")
}

fn run(s: &Scenario, cfg: &SimConfig) -> RunReport {
    simulate(s, &Fia::new(), cfg, 1, 0, &mut NoObserver).expect("runs")
}

#[test]
fn one_task_turn_move_execute() {
    // Cost D = 5 + 1 (turn) = 6, r = 6 + 3 = 9: turn at tick 1, move ticks 2-6 (landing at
    // tick 6), execute ticks 7-9, completed at the end of tick 9.
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 5, "y": 0, "execution_ticks": 3, "stimulus": 0.6}"#,
        100,
    );
    let r = run(&s, &SimConfig::default());
    assert_eq!(r.completed, 1);
    assert_eq!(r.last_completion_tick, Some(9));
    assert_eq!(r.ticks, 9, "all tasks completed: the run stops");
    assert_eq!(r.messages, 1);
    assert!((r.distance_travelled - 5.0).abs() < 1e-12);
    assert!((r.resource_utilization - 0.09).abs() < 1e-12);
    assert_eq!(r.normalized_affinity, 1.0);
    assert!(r.reward_sum > 0.0 && r.reward_sum <= 1.0);
    assert_eq!(r.idle_ticks, 0);
}

#[test]
fn diagonal_motion_lands_on_the_task() {
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 3, "y": 4, "execution_ticks": 0, "stimulus": 0.6}"#,
        100,
    );
    let r = run(&s, &SimConfig::default());
    // Turn at tick 1, steps of 1 px at ticks 2-5, the last (1 px left) lands at tick 6.
    assert_eq!(r.last_completion_tick, Some(6));
    assert!((r.distance_travelled - 5.0).abs() < 1e-9);
}

#[test]
fn unaffordable_tasks_end_the_run_at_once() {
    // r = 50 + 1 + 10 = 61 > 20 ticks of resource: the robot takes nothing, is marked
    // unavailable, U is empty and nothing is claimed: termination after tick 1.
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 50, "y": 0, "execution_ticks": 10, "stimulus": 0.6}"#,
        20,
    );
    let r = run(&s, &SimConfig::default());
    assert_eq!((r.completed, r.ticks, r.messages), (0, 1, 1));
}

#[test]
fn zero_affinity_tasks_are_never_done() {
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#,
        r#"{"id": 0, "target_type": 1, "x": 5, "y": 0, "execution_ticks": 1, "stimulus": 0.6}"#,
        50,
    );
    let r = run(&s, &SimConfig::default());
    assert_eq!(r.completed, 0);
    assert_eq!(r.per_type[1].total, 1);
}

#[test]
fn resource_runs_out() {
    // Two far tasks for one robot with 30 ticks: it does the first (r = 10 + 1 + 5 = 16) and
    // cannot afford the second from there; idle afterwards until its resource is spent.
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 10, "y": 0, "execution_ticks": 5, "stimulus": 0.6},
           {"id": 1, "target_type": 0, "x": 10, "y": 90, "execution_ticks": 5, "stimulus": 0.6}"#,
        30,
    );
    let r = run(&s, &SimConfig::default());
    assert_eq!(r.completed, 1);
    assert_eq!(r.last_completion_tick, Some(16));
    assert_eq!(r.ticks, 16, "U empty and nothing left in progress: stop");
}

#[test]
fn netlogo_arrival_reproduces_the_overshoot_defect() {
    // A robot half a pixel from its task steps past it: with NetLogo's rule it never arrives.
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0.5, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 1, "y": 0, "execution_ticks": 2, "stimulus": 0.6}"#,
        40,
    );
    let land = run(&s, &SimConfig::default());
    assert_eq!(land.completed, 1);
    let netlogo = run(
        &s,
        &SimConfig {
            arrival: Arrival::NetLogo,
            ..SimConfig::default()
        },
    );
    assert_eq!(netlogo.completed, 0);
    assert_eq!(
        netlogo.ticks, 40,
        "it keeps trying until its resource is spent"
    );
}

struct Failed {
    moved_after_failure: bool,
    positions: Vec<Option<(f64, f64)>>,
}

impl Observer for Failed {
    fn on_tick(&mut self, _tick: u32, w: &WorldView<'_>) {
        for (k, r) in w.robots.iter().enumerate() {
            if !r.alive {
                let p = (r.position.x, r.position.y);
                match self.positions[k] {
                    Some(q) => self.moved_after_failure |= q != p,
                    None => self.positions[k] = Some(p),
                }
            }
        }
    }
}

#[test]
fn a_scheduled_failure_releases_and_reallocates() {
    // Robot 0 takes both tasks (near it) and fails at tick 3; robot 1 picks them up.
    let s = scenario(
        r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0, "fail_at": 3},
           {"id": 1, "as_combinations": [0], "x": 60, "y": 0}"#,
        r#"{"id": 0, "target_type": 0, "x": 5, "y": 0, "execution_ticks": 5, "stimulus": 0.6},
           {"id": 1, "target_type": 0, "x": 8, "y": 0, "execution_ticks": 5, "stimulus": 0.6}"#,
        300,
    );
    let mut obs = Failed {
        moved_after_failure: false,
        positions: vec![None; 2],
    };
    let r = simulate(&s, &Frta::new(), &SimConfig::default(), 11, 0, &mut obs).expect("runs");
    assert_eq!(r.failures, 1);
    assert!(!obs.moved_after_failure);
    assert_eq!(
        r.completed, 2,
        "robot 1 completes what robot 0 released: {r:?}"
    );
    assert_eq!(r.released_tasks, r.reallocated_tasks);
}

#[test]
fn bad_scenarios_are_refused_with_the_reason() {
    let base = |robots: &str, tasks: &str| {
        format!(
            r#"{{"world": {{"width": 100, "height": 100}}, "mission_ticks": 50,
                "affinity_table": {{"values": [[1.0, 0.0]]}}, "robots": [{robots}], "tasks": [{tasks}]}}"#
        )
    };
    let robot = r#"{"id": 0, "as_combinations": [0], "x": 0, "y": 0}"#;
    let task = |extra: &str| {
        format!(r#"{{"id": 4, "target_type": 0, "x": 5, "y": 5, "execution_ticks": 3 {extra}}}"#)
    };
    let cases = [
        (
            base(robot, &task("").replace("\"x\": 5", "\"x\": 500")),
            "task 4",
            "outside the world",
        ),
        (
            base(
                r#"{"id": 2, "as_combinations": [3], "x": 0, "y": 0}"#,
                &task(""),
            ),
            "robot 2",
            "missing from the affinity table",
        ),
        (
            base(
                robot,
                &task("").replace("\"execution_ticks\": 3", "\"execution_ticks\": -3"),
            ),
            "task 4",
            "negative",
        ),
        (
            base(&format!("{robot}, {robot}"), &task("")),
            "robot 0",
            "duplicate id",
        ),
        (
            base(robot, &format!("{}, {}", task(""), task(""))),
            "task 4",
            "duplicate id",
        ),
        (
            base(
                robot,
                &task("").replace("\"target_type\": 0", "\"target_type\": 2"),
            ),
            "task 4",
            "target type 2",
        ),
        (
            base(robot, &task(", \"stimulus\": -1")),
            "task 4",
            "stimulus",
        ),
        (
            base(
                r#"{"id": -1, "as_combinations": [0], "x": 0, "y": 0}"#,
                &task(""),
            ),
            "robot #0",
            "id -1 is negative",
        ),
        (
            base(robot, &task("").replace("\"id\": 4", "\"id\": 1.5")),
            "task #0",
            "id 1.5 is not a whole number",
        ),
        (
            base(
                r#"{"id": 3, "as_combinations": [0.5], "x": 0, "y": 0}"#,
                &task(""),
            ),
            "robot 3",
            "AS combination 0.5",
        ),
        (
            base(
                r#"{"id": 3, "as_combinations": [0], "x": 0, "y": 0, "fail_at": 2.5}"#,
                &task(""),
            ),
            "robot 3",
            "fail_at 2.5",
        ),
        (
            base(robot, &task(", \"deadline_tick\": -2")),
            "task 4",
            "deadline_tick -2 is negative",
        ),
        (
            base(robot, &task(", \"arrival_tick\": 7.5")),
            "task 4",
            "arrival_tick 7.5",
        ),
    ];
    for (json, what, why) in cases {
        match Scenario::from_json(&json, "bad") {
            Err(e @ SimError::Invalid { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains(what) && msg.contains(why), "{msg}");
            }
            other => panic!("expected an invalid-scenario error for {what}, got {other:?}"),
        }
    }
    match Scenario::from_json("{\n \"world\": [1, 2,\n", "broken") {
        Err(SimError::Json { line, .. }) => assert!(line >= 2),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        Scenario::from_path("/nonexistent/x.json"),
        Err(SimError::Io { .. })
    ));
}

#[test]
fn paper_instances_load() {
    for (n, robots, tasks, mission) in [
        (1, 6, 64, 300),
        (2, 9, 96, 300),
        (3, 50, 500, 500),
        (4, 100, 500, 500),
    ] {
        let s = Scenario::paper_instance(n).expect("shipped");
        assert_eq!(
            (s.robots.len(), s.tasks.len(), s.mission_ticks),
            (robots, tasks, mission)
        );
        let back = Scenario::from_json(&s.to_json(), "x").expect("round trip");
        assert_eq!(back, s);
    }
    assert!(Scenario::paper_instance(5).is_err());
}

#[test]
fn scenarios_built_in_code_are_validated_before_a_run() {
    let mut s = Scenario::paper_instance(1).expect("shipped");
    s.tasks[3].target_type = 9;
    match simulate(
        &s,
        &Fia::new(),
        &SimConfig::default(),
        1,
        0,
        &mut NoObserver,
    ) {
        Err(e @ SimError::Invalid { .. }) => assert!(e.to_string().contains("task 3"), "{e}"),
        other => panic!("{other:?}"),
    }
    let mut s = Scenario::paper_instance(1).expect("shipped");
    s.robots[0].x = -5.0;
    assert!(matches!(
        simulate(
            &s,
            &Fia::new(),
            &SimConfig::default(),
            1,
            0,
            &mut NoObserver
        ),
        Err(SimError::Invalid { .. })
    ));
    let mut s = Scenario::paper_instance(1).expect("shipped");
    s.tasks[1].id = s.tasks[0].id;
    assert!(matches!(
        simulate(
            &s,
            &Fia::new(),
            &SimConfig::default(),
            1,
            0,
            &mut NoObserver
        ),
        Err(SimError::Invalid { .. })
    ));
}

/// Typos in optional fields are errors naming the field, its place and the known field.
#[test]
fn unknown_fields_are_refused_with_a_suggestion() {
    let json = |robot: &str| {
        format!(
            r#"{{"world": {{"width": 10, "height": 10}}, "mission_ticks": 5,
                "affinity_table": {{"values": [[1.0]]}},
                "robots": [{{"id": 0, "as_combinations": [0], "x": 0, "y": 0}}, {robot}],
                "tasks": []}}"#
        )
    };
    let e = Scenario::from_json(
        &json(r#"{"id": 1, "as_combinations": [0], "x": 1, "y": 1, "sped": 2}"#),
        "t",
    )
    .expect_err("typo");
    assert_eq!(
        e.to_string(),
        "scenario t: unknown field `sped` in robots[1]; did you mean `speed`?"
    );
    let e = Scenario::from_json(
        &json(r#"{"id": 1, "as_combinations": [0], "x": 1, "y": 1, "failAt": 2}"#),
        "t",
    )
    .expect_err("typo");
    assert!(e.to_string().ends_with("did you mean `fail_at`?"), "{e}");
    // A byte-order mark is accepted; fail_at 0 is refused; a JSON error says where once.
    let ok = json(r#"{"id": 1, "as_combinations": [0], "x": 1, "y": 1}"#);
    Scenario::from_json(&format!("\u{feff}{ok}"), "t").expect("a BOM is fine");
    let e = Scenario::from_json(
        &json(r#"{"id": 1, "as_combinations": [0], "x": 1, "y": 1, "fail_at": 0}"#),
        "t",
    )
    .expect_err("fail_at 0");
    assert!(e.to_string().contains("fail_at must be at least 1"), "{e}");
    let e = Scenario::from_json(&json(r#"{"id": "one"}"#), "t").expect_err("type");
    let text = e.to_string();
    assert_eq!(text.matches("line").count(), 1, "{text}");
}

/// A robot's speed reaches allocation: a fast robot takes a task only it can reach in time;
/// a slow one does not commit its resource to a task it cannot reach.
#[test]
fn fast_and_slow_robots_allocate_by_their_speed() {
    // 30 ticks of resource. 60 px away: reachable at speed 10 (7 ticks of travel with the turn
    // offset), not at speed 1 (61). 10 px away: reachable at speed 1 (11), not at 0.1 (110).
    let run = |speed: f64, x: u32| {
        let s = scenario(
            &format!(r#"{{"id": 0, "as_combinations": [0], "x": 0, "y": 0, "speed": {speed}}}"#),
            &format!(
                r#"{{"id": 0, "target_type": 0, "x": {x}, "y": 0, "execution_ticks": 5, "stimulus": 0.6}}"#
            ),
            30,
        );
        (0..20)
            .map(|seed| {
                simulate(
                    &s,
                    &Frta::new(),
                    &SimConfig::default(),
                    seed,
                    0,
                    &mut NoObserver,
                )
                .expect("runs")
                .completed
            })
            .sum::<u32>()
    };
    assert!(run(10.0, 60) > 0, "the fast robot reaches the far task");
    assert_eq!(run(1.0, 60), 0, "at speed 1 it cannot");
    assert!(run(1.0, 10) > 0, "the near task is reachable at speed 1");
    assert_eq!(
        run(0.1, 10),
        0,
        "the slow robot never takes what it cannot reach"
    );
}
