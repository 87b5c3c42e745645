//! The reward on one yardstick (spec §7, Q6): by default every algorithm's completed tasks are
//! rewarded with the FRTA system's capability at the time of the claim, computed here by hand
//! from what each visit saw; the algorithms' own capability stays a reading that gives the
//! values it gave before the default changed.

use std::collections::BTreeMap;

use frta_alloc::{Allocator, CostModel, Fcfs, Frta, Point, Sal, TaskView};
use frta_sim::{
    Observer, PassEvent, Reward, RunReport, Scenario, SimConfig, TaskSpec, World, WorldView,
};
use frta_token::TaskId;

/// Three robots of two kinds, eight tasks of two types, room to finish: a world small enough
/// to follow by hand.
fn small_world() -> Scenario {
    let json = r#"{"name": "small", "world": {"width": 120, "height": 120}, "mission_ticks": 400,
        "affinity_table": {"values": [[1.0, 0.2], [0.4, 0.9]]},
        "robots": [
            {"id": 0, "as_combinations": [0], "x": 10, "y": 10},
            {"id": 1, "as_combinations": [1], "x": 100, "y": 20},
            {"id": 2, "as_combinations": [0, 1], "x": 60, "y": 100}],
        "tasks": [
            {"id": 0, "target_type": 0, "x": 20, "y": 30, "execution_ticks": 12},
            {"id": 1, "target_type": 1, "x": 90, "y": 40, "execution_ticks": 8},
            {"id": 2, "target_type": 0, "x": 50, "y": 60, "execution_ticks": 20},
            {"id": 3, "target_type": 1, "x": 30, "y": 90, "execution_ticks": 15},
            {"id": 4, "target_type": 0, "x": 110, "y": 110, "execution_ticks": 10},
            {"id": 5, "target_type": 1, "x": 70, "y": 15, "execution_ticks": 9},
            {"id": 6, "target_type": 0, "x": 5, "y": 70, "execution_ticks": 14},
            {"id": 7, "target_type": 1, "x": 80, "y": 80, "execution_ticks": 11}]}"#;
    Scenario::from_json(json, "small").expect("valid")
}

/// What a robot looked like before a visit: where its plan ends, whether it is busy, its
/// affinity per target type.
#[derive(Clone)]
struct Before {
    planned: Point,
    busy: bool,
    affinity: Vec<f64>,
}

/// Watches every visit and prices its picks by hand: the state before the tick's visit is
/// the state after the previous tick (no failures, no arrivals in this world).
struct ByHand {
    tasks: Vec<TaskView>,
    robots: BTreeMap<u32, Before>,
    unallocated: Vec<TaskId>,
    yardstick: frta_fuzzy::Engine,
    /// Each claimed task's reward computed by hand, and the allocator's own capability.
    priced: BTreeMap<u32, (f64, f64)>,
}

impl ByHand {
    fn new(world: &World<'_>) -> Self {
        let mut me = ByHand {
            tasks: Vec::new(),
            robots: BTreeMap::new(),
            unallocated: Vec::new(),
            yardstick: frta_fuzzy::presets::frta(),
            priced: BTreeMap::new(),
        };
        me.remember(&world.view());
        me
    }

    fn remember(&mut self, w: &WorldView<'_>) {
        self.tasks = w.tasks.iter().map(TaskSpec::view).collect();
        for r in w.robots {
            let before = Before {
                planned: r.planned_position(&self.tasks),
                busy: r.busy(),
                affinity: r.affinity.clone(),
            };
            self.robots.insert(r.id.0, before);
        }
        self.unallocated = w.token.unallocated().collect();
    }

    /// The FRTA system's C of `task` from `(at, busy)`, normalised (Eq. 9) over the
    /// candidates with non-zero affinity not taken earlier in the visit.
    fn c(&self, r: &Before, task: TaskId, (at, busy): (Point, bool), earlier: &[TaskId]) -> f64 {
        let cost = CostModel::default();
        let view = |id: TaskId| self.tasks.iter().find(|t| t.id == id).expect("a task");
        let (mut dmax, mut qmax) = (0.0_f64, 0.0_f64);
        for &id in self.unallocated.iter().filter(|id| !earlier.contains(id)) {
            let t = view(id);
            let q = r.affinity[t.target_type];
            if q > 0.0 {
                dmax = dmax.max(cost.distance(at, t.position, busy));
                qmax = qmax.max(q);
            }
        }
        let t = view(task);
        let d_hat = cost.distance(at, t.position, busy) / dmax;
        let q_hat = r.affinity[t.target_type] / qmax;
        self.yardstick
            .eval_one(&[d_hat.clamp(0.0, 1.0), q_hat.clamp(0.0, 1.0)])
            .expect("the FRTA system evaluates")
            .clamp(0.0, 1.0)
    }
}

impl Observer for ByHand {
    fn on_tick(&mut self, _tick: u32, world: &WorldView<'_>) {
        self.remember(world);
    }

    fn on_pass(&mut self, _tick: u32, pass: &PassEvent<'_>) {
        let r = self.robots[&pass.holder.0].clone();
        let mut start = (r.planned, r.busy);
        let mut earlier = Vec::new();
        for pick in &pass.selection.picks {
            let c = self.c(&r, pick.task, start, &earlier);
            self.priced.insert(pick.task.0, (c, pick.capability));
            earlier.push(pick.task);
            start = (
                self.tasks
                    .iter()
                    .find(|t| t.id == pick.task)
                    .expect("a task")
                    .position,
                true,
            );
        }
    }
}

/// The run's report and the rewards its completed tasks get by hand, common and own.
fn run_by_hand(
    s: &Scenario,
    a: &dyn Allocator,
    cfg: &SimConfig,
    seed: u64,
) -> (RunReport, f64, f64) {
    let mut world = World::new(s, a, cfg, seed, 0).expect("a world");
    let mut hand = ByHand::new(&world);
    while !world.is_done() {
        world.step_observed(&mut hand).expect("a tick");
    }
    let (mut common, mut own) = (0.0, 0.0);
    for (k, status) in world.task_status().iter().enumerate() {
        if matches!(status, frta_sim::TaskStatus::Completed { .. }) {
            let (c, o) = hand.priced[&s.tasks[k].id];
            common += c;
            own += o;
        }
    }
    (world.report(), common, own)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}

#[test]
fn the_default_reading_is_the_common_yardstick() {
    assert_eq!(SimConfig::default().reward, Reward::Common);
    assert_eq!(SimConfig::dynamic_scenario().reward, Reward::Common);
    // A saved configuration without the field reads as the common yardstick; both names of
    // the common reading and the own one read.
    let old = r#"{"failures": {"model": "none"}, "arrival": "land",
        "cost": {"turn_ticks": 1, "busy_ticks": 1}, "measure_runtime": true}"#;
    let read: SimConfig = serde_json::from_str(old).expect("reads");
    assert_eq!(read.reward, Reward::Common);
    for (text, reading) in [
        ("common", Reward::Common),
        ("frta_capability", Reward::Common),
        ("own", Reward::Own),
    ] {
        let json = old.replace("true}", &format!("true, \"reward\": \"{text}\"}}"));
        let read: SimConfig = serde_json::from_str(&json).expect("reads");
        assert_eq!(read.reward, reading, "{text}");
    }
    assert_eq!("Own".parse::<Reward>().expect("parses"), Reward::Own);
    assert!("mine".parse::<Reward>().is_err());
    let written = serde_json::to_string(&SimConfig::default()).expect("writes");
    assert!(written.contains(r#""reward":"common""#), "{written}");
}

/// FCFS, SAL and FRTA on the small world: every completed task's reward is the FRTA
/// system's C of the claim, computed by hand; under the own reading it is each pick's own
/// capability.
#[test]
fn rewards_are_the_frta_capability_computed_by_hand() {
    let s = small_world();
    let algorithms: [(&str, Box<dyn Allocator>); 3] = [
        ("FCFS", Box::new(Fcfs::new())),
        ("SAL", Box::new(Sal::new())),
        ("FRTA", Box::new(Frta::new())),
    ];
    let own_reading = SimConfig {
        reward: Reward::Own,
        ..SimConfig::default()
    };
    for (name, a) in &algorithms {
        let mut moved = false;
        for seed in 0..8 {
            let (report, common, own) = run_by_hand(&s, a.as_ref(), &SimConfig::default(), seed);
            assert!(
                report.completed > 0,
                "{name} seed {seed} completes something"
            );
            assert!(
                close(report.reward_sum, common),
                "{name} seed {seed}: {} against {common} by hand",
                report.reward_sum
            );
            let (own_report, _, own_by_hand) = run_by_hand(&s, a.as_ref(), &own_reading, seed);
            assert_eq!(own, own_by_hand, "the reading changes no decision");
            assert!(close(own_report.reward_sum, own), "{name} seed {seed} own");
            assert_eq!(
                own_report.completed, report.completed,
                "only the reward changes"
            );
            moved |= !close(common, own);
        }
        if *name == "FRTA" {
            assert!(!moved, "FRTA's own capability is the yardstick");
        } else {
            assert!(moved, "{name}'s linear k is not the yardstick");
        }
    }
}

/// The own reading gives the values it gave as the default (before 2026-12-16): instance 1,
/// static, master seed 20230196, three runs, the mean reward sums `run_scenario` wrote then.
#[test]
fn the_own_reading_gives_the_earlier_values() {
    let s = std::sync::Arc::new(Scenario::paper_instance(1).expect("shipped"));
    let config = SimConfig {
        reward: Reward::Own,
        measure_runtime: false,
        ..SimConfig::default()
    };
    let pinned = [
        ("FCFS", 12.249_531_522_264_494),
        ("SAL", 29.808_968_746_941_733),
        ("FRTA", 37.846_484_693_270_234),
    ];
    let cells = pinned
        .iter()
        .map(|(name, _)| frta_sim::Cell {
            scenario: s.clone(),
            condition: "static".into(),
            config: config.clone(),
            algorithm: frta_alloc::by_name(name).expect("named").into(),
        })
        .collect();
    let exp = frta_sim::Experiment {
        cells,
        runs: 3,
        seed: 20_230_196,
        threads: Some(1),
    };
    let report = exp.run(&|_, _| {}).expect("runs");
    for ((name, want), cell) in pinned.iter().zip(&report.results) {
        let got = cell.metrics.reward_sum.mean;
        assert!(close(got, *want), "{name}: {got} against {want}");
    }
}
