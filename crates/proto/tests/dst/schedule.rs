//! A schedule: the world, the network's fault rates and the fault events of one simulated
//! mission, all drawn from one seed (or read back from a file to replay).

use serde::{Deserialize, Serialize};

/// A node of the simulated team.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub(crate) enum Node {
    /// The base station.
    Base,
    /// The robot at this index of the scenario.
    Robot(usize),
}

/// A fault, at a time of the simulated clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) enum Fault {
    /// The robot's process dies.
    Crash { robot: usize },
    /// The robot's process stops for `ms`.
    Pause { robot: usize, ms: u64 },
    /// These robots (and the base station, `with_base`) are cut from the others for `ms`.
    Cut {
        side: Vec<usize>,
        with_base: bool,
        ms: u64,
    },
    /// A frame the node has already been given, again.
    Replay { node: Node, pick: u32 },
    /// A frame the node has already been given, one bit flipped.
    Flip { node: Node, pick: u32, bit: u32 },
    /// A control frame of another mission.
    Foreign { node: Node },
    /// A control frame of the mission without its key (keyed missions only).
    Unsigned { node: Node },
    /// The leading station's process dies (replicated base stations only); another takes
    /// the lead `elect_ms` later (Raft's election), and nobody hears anything meanwhile.
    CrashLeader { elect_ms: u64 },
}

/// A fault and when it strikes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FaultAt {
    pub(crate) at_ms: u64,
    pub(crate) fault: Fault,
}

/// One simulated mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Schedule {
    /// The seed: the world and every network fate are drawn from it.
    pub(crate) seed: u64,
    pub(crate) lockstep: bool,
    pub(crate) robots: usize,
    pub(crate) tasks: usize,
    pub(crate) mission_ticks: u32,
    pub(crate) dynamic: bool,
    pub(crate) keyed: bool,
    pub(crate) tick_ms: u64,
    pub(crate) lease_ms: u64,
    pub(crate) ack_timeout_ms: u64,
    /// Per delivery: the chance it is lost, the chance it comes twice, its longest delay.
    pub(crate) drop: f64,
    pub(crate) duplicate: f64,
    pub(crate) max_delay_ms: u64,
    pub(crate) faults: Vec<FaultAt>,
    /// The plan's own kills (the base station signals them): `(robot, tick)`, `None` for the
    /// holder at that tick.
    #[serde(default)]
    pub(crate) plan_kills: Vec<(Option<usize>, u32)>,
    /// Stations replicating the base station (1: the base station alone).
    #[serde(default = "one")]
    pub(crate) stations: u32,
}

fn one() -> u32 {
    1
}

/// The purpose of the stream the stations' faults are drawn from (a stream of its own:
/// adding them shifted no earlier schedule's draws).
const STATIONS_PURPOSE: u64 = 0x57A7_10E5_0000_0003;

/// A small seeded generator (splitmix64): schedules need nothing stronger, and its draws
/// are the same everywhere.
pub(crate) struct Draw(u64);

impl Draw {
    pub(crate) fn new(seed: u64) -> Self {
        Draw(seed)
    }

    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        frta_rng::splitmix64(self.0)
    }

    /// Uniform in `lo..=hi`.
    pub(crate) fn range(&mut self, lo: u64, hi: u64) -> u64 {
        lo + self.next() % (hi - lo + 1)
    }

    pub(crate) fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// The network's fate of delivery `frame` to `receiver`, from the schedule's seed alone: a
/// fault event added or removed shifts no other frame's fate.
pub(crate) fn fate_draw(seed: u64, frame: u64, receiver: usize, what: u64) -> f64 {
    let mix = frta_rng::splitmix64(seed ^ frta_rng::splitmix64(frame << 8 | receiver as u64));
    let x = frta_rng::splitmix64(mix ^ what);
    (x >> 11) as f64 / (1u64 << 53) as f64
}

impl Schedule {
    /// The schedule of `seed`.
    pub(crate) fn generate(seed: u64) -> Self {
        let mut d = Draw::new(seed);
        let lockstep = d.chance(0.15);
        let robots = d.range(2, 6) as usize;
        let tasks = d.range(3, 16) as usize;
        let mission_ticks = d.range(150, 400) as u32;
        let tick_ms = 20;
        let lease_ms = d.range(200, 1000);
        let mission_ms = u64::from(mission_ticks) * tick_ms;
        let faulty = !lockstep || d.chance(0.5);
        let (drop, duplicate, max_delay_ms) = if lockstep {
            (0.0, 0.0, 0)
        } else {
            (d.unit() * 0.3, d.unit() * 0.2, d.range(0, 60))
        };
        let mut s = Schedule {
            seed,
            lockstep,
            robots,
            tasks,
            mission_ticks,
            dynamic: d.chance(0.3),
            keyed: d.chance(0.5),
            tick_ms,
            lease_ms,
            ack_timeout_ms: d.range(40, 200),
            drop,
            duplicate,
            max_delay_ms,
            faults: Vec::new(),
            plan_kills: Vec::new(),
            stations: 1,
        };
        for _ in 0..d.range(0, 2) {
            let target = (!d.chance(0.4)).then(|| d.range(0, robots as u64 - 1) as usize);
            s.plan_kills
                .push((target, d.range(2, mission_ticks as u64 / 2) as u32));
        }
        if faulty {
            s.draw_faults(&mut d, mission_ms);
        }
        s.draw_stations(seed, mission_ms);
        s
    }

    /// Free-running, three stations in a third of the schedules, their leader crashing once
    /// in most of those (with a robot crashing at the same moment in half: a loss nobody who
    /// leads hears).
    fn draw_stations(&mut self, seed: u64, mission_ms: u64) {
        let mut d = Draw::new(frta_rng::splitmix64(seed ^ STATIONS_PURPOSE));
        if self.lockstep || !d.chance(0.33) {
            return;
        }
        self.stations = 3;
        if d.chance(0.8) {
            let at_ms = d.range(300, mission_ms * 6 / 10 + 300);
            let elect_ms = d.range(150, 300);
            self.faults.push(FaultAt {
                at_ms,
                fault: Fault::CrashLeader { elect_ms },
            });
            if d.chance(0.5) {
                let robot = d.range(0, self.robots as u64 - 1) as usize;
                self.faults.push(FaultAt {
                    at_ms: at_ms + d.range(0, elect_ms),
                    fault: Fault::Crash { robot },
                });
            }
            self.faults.sort_by_key(|f| f.at_ms);
        }
    }

    fn draw_faults(&mut self, d: &mut Draw, mission_ms: u64) {
        let window = (mission_ms * 6 / 10).max(1);
        let node = |d: &mut Draw, robots: usize| {
            if d.chance(0.3) {
                Node::Base
            } else {
                Node::Robot(d.range(0, robots as u64 - 1) as usize)
            }
        };
        let robots = self.robots;
        let mut add = |at_ms, fault| self.faults.push(FaultAt { at_ms, fault });
        if !self.lockstep {
            // Lockstep is the simulator's computation: its robots fail as the plan says
            // (the plan's kills), never in the middle of a tick.
            for _ in 0..d.range(0, 2) {
                let robot = d.range(0, robots as u64 - 1) as usize;
                add(d.range(300, window + 300), Fault::Crash { robot });
            }
            for _ in 0..d.range(0, 2) {
                let robot = d.range(0, robots as u64 - 1) as usize;
                let ms = d.range(50, 2 * self.lease_ms);
                add(d.range(300, window + 300), Fault::Pause { robot, ms });
            }
            for _ in 0..d.range(0, 2) {
                let side: Vec<usize> = (0..robots).filter(|_| d.chance(0.4)).collect();
                // Around the lease, often: declared failed by the base station, not yet
                // fenced by its own silence, when the cut heals.
                let ms = if d.chance(0.5) {
                    self.lease_ms + d.range(0, 2 * frta_proto::EPOCH_EVERY_MS)
                } else {
                    d.range(50, 3 * self.lease_ms)
                };
                let with_base = d.chance(0.3);
                add(
                    d.range(300, window + 300),
                    Fault::Cut {
                        side,
                        with_base,
                        ms,
                    },
                );
            }
        }
        for _ in 0..d.range(0, 12) {
            let at = d.range(100, window + 300);
            let n = node(d, robots);
            let fault = match d.range(0, 3) {
                0 => Fault::Replay {
                    node: n,
                    pick: d.next() as u32,
                },
                1 => Fault::Flip {
                    node: n,
                    pick: d.next() as u32,
                    bit: d.next() as u32,
                },
                2 => Fault::Foreign { node: n },
                _ => Fault::Unsigned { node: n },
            };
            add(at, fault);
        }
        self.faults.sort_by_key(|f| f.at_ms);
    }
}
