//! What every process of a team knows: the mission ([`Mission`]: the scenario, the clock,
//! the faults to inject) and where each part of the team runs (the endpoints, the topology,
//! the processes, the stations, the key file, the partitions). The launcher writes it once
//! (`plan.json`, the mission's fields at its top level); each process reads it.

use std::path::{Path, PathBuf};

use frta_sim::{Scenario, SimConfig};
use frta_token::RobotId;
use frta_token::wire::{Key, MissionId};
use serde::{Deserialize, Serialize};

use crate::NetError;
use crate::transport::{Endpoints, Mode};
use frta_proto::mission::{CheckedMission, parse_tick};
pub use frta_proto::mission::{Clock, Fault, MAX_PAUSE_MS, MAX_TEAM, Member, Mission, Target};

/// The most robot processes a full mesh of peers may have (each pair one link).
pub const MAX_MESH_PROCESSES: usize = 64;

/// `auto`'s rule: a full mesh up to this many robots (the scenario's count, whatever the
/// robots a process), a router above.
pub const AUTO_MESH_MAX: usize = 24;

/// The most robots one process may run (`--robots-per-process`).
pub const MAX_ROBOTS_PER_PROCESS: u32 = 500;

/// How the team's sessions reach each other.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Topology {
    /// A full mesh of peers: every robot connects to the base station and to every robot
    /// before it (what small teams use: one hop, no hub).
    #[default]
    Mesh,
    /// A star: a zenoh router listens on `endpoint` (the launcher starts it, `--role
    /// router`) and every session is its client.
    Router {
        /// The router's listening endpoint.
        endpoint: String,
    },
}

/// The longest key file read, bytes.
pub const MAX_KEY_FILE_BYTES: u64 = 4096;

/// The largest plan file read, bytes.
pub const MAX_PLAN_BYTES: u64 = 64 << 20;

/// A partition not written as `team --partition` takes it.
fn fault_syntax(reason: String) -> NetError {
    NetError::InvalidParameter {
        name: "fault",
        reason,
    }
}

/// The longest partition a plan may ask for, ms.
pub const MAX_PARTITION_MS: u64 = 600_000;

/// A real network partition: the group's links down at the tick, back `ms` later.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Partition {
    /// Who is cut off from the rest (each other included: every link of the group goes
    /// down).
    pub group: Vec<Member>,
    /// When, in mission ticks.
    pub tick: u32,
    /// For how long, ms.
    pub ms: u64,
}

impl Partition {
    /// A partition written `GROUP@TICK:MS`, `GROUP` a comma-separated list of robot ids,
    /// `station:K` and `base`, as `team --partition` takes it.
    ///
    /// ```
    /// use frta_net::plan::{Member, Partition};
    /// use frta_token::RobotId;
    /// let p = Partition::parse("0,1,base@40:2000")?;
    /// assert_eq!(p.group, vec![Member::Robot(RobotId(0)), Member::Robot(RobotId(1)), Member::Base]);
    /// assert_eq!((p.tick, p.ms), (40, 2000));
    /// assert!(Partition::parse("@40:2000").is_err());
    /// assert!(Partition::parse("0,0@40:2000").is_err());
    /// # Ok::<(), frta_net::NetError>(())
    /// ```
    ///
    /// # Errors
    /// [`NetError::InvalidParameter`] naming what is not of that form (an empty group, a
    /// member twice, a tick below 1, a duration outside 1..=[`MAX_PARTITION_MS`]).
    pub fn parse(s: &str) -> Result<Partition, NetError> {
        let form = || fault_syntax(format!("{s:?} is not GROUP@TICK:MS"));
        let (g, rest) = s.split_once('@').ok_or_else(form)?;
        let (t, ms) = rest.split_once(':').ok_or_else(form)?;
        let group = g
            .split(',')
            .map(str::parse)
            .collect::<Result<Vec<Member>, _>>()?;
        let mut sorted = group.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.len() != group.len() {
            return Err(fault_syntax(format!("{g:?} names a member twice")));
        }
        let ms = ms
            .parse::<u64>()
            .ok()
            .filter(|m| (1..=MAX_PARTITION_MS).contains(m))
            .ok_or_else(|| fault_syntax(format!("{ms:?} is not 1..={MAX_PARTITION_MS} ms")))?;
        Ok(Partition {
            group,
            tick: parse_tick(t)?,
            ms,
        })
    }
}

/// A plan checked once ([`Plan::check`]): the plan and its checked mission (its scenario
/// parsed, its allocator made, its key read once from the key file).
#[derive(Debug)]
pub struct CheckedPlan<'p> {
    plan: &'p Plan,
    mission: CheckedMission<'p>,
}

impl<'p> CheckedPlan<'p> {
    /// The plan.
    #[must_use]
    pub fn plan(&self) -> &'p Plan {
        self.plan
    }

    /// The checked mission: what the machines start from.
    #[must_use]
    pub fn mission(&self) -> &CheckedMission<'p> {
        &self.mission
    }

    /// The checked mission, taken.
    #[must_use]
    pub fn into_mission(self) -> CheckedMission<'p> {
        self.mission
    }

    /// The scenario.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        self.mission.scenario()
    }

    /// The allocator.
    #[must_use]
    pub fn allocator(&self) -> &dyn frta_alloc::Allocator {
        self.mission.allocator()
    }

    /// The mission's key.
    #[must_use]
    pub fn key(&self) -> Option<&Key> {
        self.mission.key()
    }
}

/// A team's plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// What the machines compute from (its fields at the top level of `plan.json`).
    #[serde(flatten)]
    pub mission: Mission,
    /// A file holding the mission's secret (every envelope and message authenticated). The
    /// launcher makes one (`DIR/mission.key`) when there is none, unless `insecure`.
    pub key_file: Option<PathBuf>,
    /// The base station's listening endpoint.
    pub base_endpoint: String,
    /// Each robot's listening endpoint, in scenario order.
    pub robot_endpoints: Vec<String>,
    /// A zenoh configuration (JSON5) every session starts from (TLS and the like).
    pub zenoh_json5: Option<String>,
    /// Where the base station writes `report.json`.
    pub out: PathBuf,
    /// An intruder process publishing forged and replayed frames every this many ms, for
    /// the tests ([`crate::intruder`]).
    #[serde(default)]
    pub intruder_every_ms: Option<u64>,
    /// Run without a key when `key_file` is `None` (`--insecure`): the launcher otherwise
    /// makes one ([`crate::team::launch`]).
    #[serde(default)]
    pub insecure: bool,
    /// How the sessions reach each other.
    #[serde(default)]
    pub topology: Topology,
    /// How many robots one process runs (1: a process per robot). Faults by signal and the
    /// dynamic scenario's failures need 1: a signal strikes a whole process.
    #[serde(default = "one")]
    pub robots_per_process: u32,
    /// How many stations replicate the base station (1: the base station alone; 3 or 5 to
    /// survive the loss of one or two). Station 0 listens on `base_endpoint`, station k > 0
    /// on `station_endpoints[k - 1]`.
    #[serde(default = "one")]
    pub stations: u32,
    /// The listening endpoints of stations 1 to N - 1.
    #[serde(default)]
    pub station_endpoints: Vec<String>,
    /// Real partitions (the launcher runs every process in a network namespace of its own
    /// when there is one; [`crate::netns`]).
    #[serde(default)]
    pub partitions: Vec<Partition>,
}

impl Plan {
    /// A plan for a team on loopback: a fresh mission id, free ports on 127.0.0.1 for the
    /// base station and each robot, lockstep, a 2 s lease, 200 ms acknowledgement timeout,
    /// no key (the launcher makes one), no faults, a process per robot, and `auto`'s
    /// topology: a full mesh up to [`AUTO_MESH_MAX`] robots, a router (on a free port of its
    /// own) above.
    ///
    /// # Errors
    /// [`NetError::Io`] if no port can be had.
    pub fn local(
        scenario: &Scenario,
        config: SimConfig,
        algorithm: &str,
        seed: u64,
        run: u64,
        out: PathBuf,
    ) -> Result<Self, NetError> {
        let ports = crate::transport::free_ports(scenario.robots.len() + 2)?;
        let endpoint = |p: &u16| format!("tcp/127.0.0.1:{p}");
        let topology = if scenario.robots.len() > AUTO_MESH_MAX {
            Topology::Router {
                endpoint: endpoint(&ports[scenario.robots.len() + 1]),
            }
        } else {
            Topology::Mesh
        };
        Ok(Plan {
            mission: Mission::new(scenario, config, algorithm, seed, run, fresh_mission()),
            key_file: None,
            base_endpoint: endpoint(&ports[0]),
            robot_endpoints: ports[1..=scenario.robots.len()]
                .iter()
                .map(endpoint)
                .collect(),
            zenoh_json5: None,
            out,
            intruder_every_ms: None,
            partitions: Vec::new(),
            insecure: false,
            topology,
            robots_per_process: 1,
            stations: 1,
            station_endpoints: Vec::new(),
        })
    }

    /// The topology by its name, as `team --topology` takes it: `mesh` (a full mesh),
    /// `router` (a zenoh router on a free loopback port, unless the plan already has one) or
    /// `auto` (what [`Plan::local`] chose: a mesh up to [`AUTO_MESH_MAX`] robots).
    ///
    /// # Errors
    /// [`NetError::InvalidParameter`] for another name; [`NetError::Io`] if no port can be
    /// had.
    pub fn set_topology(&mut self, name: &str) -> Result<(), NetError> {
        self.topology = match (name, &self.topology) {
            ("mesh", _) => Topology::Mesh,
            ("router", Topology::Mesh) => {
                let port = crate::transport::free_ports(1)?[0];
                Topology::Router {
                    endpoint: format!("tcp/127.0.0.1:{port}"),
                }
            }
            ("router" | "auto", chosen) => chosen.clone(),
            (other, _) => {
                return Err(NetError::InvalidParameter {
                    name: "topology",
                    reason: format!("{other:?} is none of auto, mesh, router"),
                });
            }
        };
        Ok(())
    }

    /// `n` stations replicating the base station, stations 1 to `n - 1` on free loopback
    /// ports (station 0 keeps the base station's endpoint).
    ///
    /// # Errors
    /// [`NetError::Io`] if no port can be had (the count is checked by [`Plan::validate`]).
    pub fn set_local_stations(&mut self, n: u32) -> Result<(), NetError> {
        let ports = crate::transport::free_ports((n as usize).saturating_sub(1))?;
        self.stations = n;
        self.station_endpoints = ports.iter().map(|p| format!("tcp/127.0.0.1:{p}")).collect();
        Ok(())
    }

    /// The scenario ([`Mission::scenario`]).
    ///
    /// # Errors
    /// [`NetError::Proto`] for a scenario the simulator refuses.
    pub fn scenario(&self) -> Result<Scenario, NetError> {
        Ok(self.mission.scenario()?)
    }

    /// The mission's key, when the plan names a key file.
    ///
    /// # Errors
    /// [`NetError::Io`] for a file that cannot be read; [`NetError::InvalidParameter`] for
    /// one larger than [`MAX_KEY_FILE_BYTES`]; [`NetError::Wire`] for a secret too short.
    pub fn key(&self) -> Result<Option<Key>, NetError> {
        let Some(path) = &self.key_file else {
            return Ok(None);
        };
        let secret = read_bounded(path, MAX_KEY_FILE_BYTES, "key file")?;
        Ok(Some(Key::for_mission(&secret, self.mission.id)?))
    }

    /// The endpoints of robot `index`: in a mesh it listens on its own and connects to the
    /// base station's and to every robot's before it (each link made once); through a router
    /// it is the router's client.
    ///
    /// # Errors
    /// [`NetError::InvalidParameter`] for an index outside the team.
    pub fn robot_endpoints(&self, index: usize) -> Result<Endpoints, NetError> {
        let listen = self
            .robot_endpoints
            .get(index)
            .ok_or_else(|| NetError::InvalidParameter {
                name: "robot",
                reason: format!(
                    "index {index} is outside the team of {}",
                    self.robot_endpoints.len()
                ),
            })?;
        if let Topology::Router { endpoint } = &self.topology {
            return Ok(self.client_of(endpoint));
        }
        let mut connect = self.all_station_endpoints();
        connect.extend(self.robot_endpoints[..index].iter().cloned());
        Ok(Endpoints {
            mode: Mode::Peer,
            listen: vec![listen.clone()],
            connect,
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        })
    }

    /// The base station's endpoints: in a mesh it listens and the robots connect; through a
    /// router it is the router's client.
    #[must_use]
    pub fn base_endpoints(&self) -> Endpoints {
        if let Topology::Router { endpoint } = &self.topology {
            return self.client_of(endpoint);
        }
        Endpoints {
            mode: Mode::Peer,
            listen: vec![self.base_endpoint.clone()],
            connect: Vec::new(),
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        }
    }

    /// The endpoints of a process that only listens in (the tests' intruder): every member's
    /// in a mesh, the router's otherwise.
    #[must_use]
    pub fn observer_endpoints(&self) -> Endpoints {
        if let Topology::Router { endpoint } = &self.topology {
            return self.client_of(endpoint);
        }
        let mut connect = self.all_station_endpoints();
        connect.extend(self.robot_endpoints.iter().cloned());
        Endpoints {
            mode: Mode::Peer,
            listen: Vec::new(),
            connect,
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        }
    }

    /// The router's endpoints (`None` in a mesh): it listens, everyone connects.
    #[must_use]
    pub fn router_endpoints(&self) -> Option<Endpoints> {
        let Topology::Router { endpoint } = &self.topology else {
            return None;
        };
        Some(Endpoints {
            mode: Mode::Router,
            listen: vec![endpoint.clone()],
            connect: Vec::new(),
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        })
    }

    fn client_of(&self, router: &str) -> Endpoints {
        Endpoints {
            mode: Mode::Client,
            listen: Vec::new(),
            connect: vec![router.to_owned()],
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        }
    }

    /// How many robot processes the team has.
    #[must_use]
    pub fn processes(&self) -> usize {
        let k = self.robots_per_process.max(1) as usize;
        self.robot_endpoints.len().div_ceil(k)
    }

    /// The robot process that runs the robot at `index` of the scenario.
    #[must_use]
    pub fn process_of(&self, index: usize) -> usize {
        index / self.robots_per_process.max(1) as usize
    }

    /// The plan checked against its scenario ([`validate`](Self::validate)), with the
    /// scenario parsed and the allocator made once: what a base station or a robot starts
    /// from.
    ///
    /// # Errors
    /// As [`validate`](Self::validate).
    pub fn check(&self) -> Result<CheckedPlan<'_>, NetError> {
        let mission = self.mission.check(self.key()?)?;
        self.validate_deployment(mission.scenario())?;
        Ok(CheckedPlan {
            plan: self,
            mission,
        })
    }

    /// Checks the plan: its mission ([`Mission::validate`]), then the deployment against
    /// the mission's scenario.
    ///
    /// # Errors
    /// [`NetError::Proto`] for the mission; [`NetError::InvalidParameter`] naming the first
    /// deployment setting out of range.
    pub fn validate(&self) -> Result<Scenario, NetError> {
        let s = self.mission.validate()?;
        self.validate_deployment(&s)?;
        Ok(s)
    }

    /// The processes, the stations, the endpoints and the partitions, against the
    /// mission's scenario `s`.
    fn validate_deployment(&self, s: &Scenario) -> Result<(), NetError> {
        self.validate_processes()?;
        self.validate_stations()?;
        if self.robot_endpoints.len() != s.robots.len() {
            let (n, r) = (self.robot_endpoints.len(), s.robots.len());
            return Err(NetError::InvalidParameter {
                name: "robot_endpoints",
                reason: format!("{n} for {r} robots"),
            });
        }
        self.validate_partitions(s)
    }

    /// A process runs 1 to [`MAX_ROBOTS_PER_PROCESS`] robots; a mesh has at most
    /// [`MAX_MESH_PROCESSES`] processes; signals and the dynamic failures strike whole
    /// processes, so they need one robot each.
    fn validate_processes(&self) -> Result<(), NetError> {
        let bad = |name, reason: String| Err(NetError::InvalidParameter { name, reason });
        let k = self.robots_per_process;
        if !(1..=MAX_ROBOTS_PER_PROCESS).contains(&k) {
            return bad(
                "robots_per_process",
                format!("{k} is outside 1..={MAX_ROBOTS_PER_PROCESS}"),
            );
        }
        if self.topology == Topology::Mesh && self.processes() > MAX_MESH_PROCESSES {
            return bad(
                "topology",
                format!(
                    "{} robot processes: a full mesh takes at most {MAX_MESH_PROCESSES}; use a router",
                    self.processes()
                ),
            );
        }
        if k > 1 && !self.mission.faults.is_empty() {
            return bad(
                "fault",
                "faults by signal strike a whole process: they need --robots-per-process 1".into(),
            );
        }
        if k > 1 && self.mission.config.failures != frta_sim::FailureModel::None {
            return bad(
                "robots_per_process",
                "the dynamic scenario's failures are kills of a robot's process: they need --robots-per-process 1".into(),
            );
        }
        Ok(())
    }

    /// 1 to [`MAX_STATIONS`](crate::consensus::MAX_STATIONS) stations, an endpoint for each
    /// beyond the first, faults naming stations there are.
    fn validate_stations(&self) -> Result<(), NetError> {
        let bad = |name, reason: String| Err(NetError::InvalidParameter { name, reason });
        let n = self.stations;
        if !(1..=crate::consensus::MAX_STATIONS).contains(&n) {
            return bad(
                "stations",
                format!("{n} is outside 1..={}", crate::consensus::MAX_STATIONS),
            );
        }
        if self.station_endpoints.len() + 1 != n as usize {
            return bad(
                "station_endpoints",
                format!("{} for {n} stations", self.station_endpoints.len()),
            );
        }
        for f in &self.mission.faults {
            if let Target::Station(k) = f.target()
                && k >= n
            {
                return bad("fault", format!("station:{k}: the team has {n} stations"));
            }
        }
        Ok(())
    }

    /// Station `k`'s listening endpoint.
    #[must_use]
    pub fn station_endpoint(&self, k: u32) -> Option<&str> {
        match k {
            0 => Some(&self.base_endpoint),
            k => self
                .station_endpoints
                .get(k as usize - 1)
                .map(String::as_str),
        }
    }

    /// Every station's listening endpoint, station 0 first.
    #[must_use]
    pub fn all_station_endpoints(&self) -> Vec<String> {
        std::iter::once(self.base_endpoint.clone())
            .chain(self.station_endpoints.iter().cloned())
            .collect()
    }

    /// Station `k`'s endpoints: in a mesh it listens on its own and connects to the stations
    /// before it (the robots connect to it); through a router it is the router's client.
    ///
    /// # Errors
    /// [`NetError::InvalidParameter`] for a station the plan does not have.
    pub fn station_endpoints_of(&self, k: u32) -> Result<Endpoints, NetError> {
        let listen = self
            .station_endpoint(k)
            .ok_or_else(|| NetError::InvalidParameter {
                name: "station",
                reason: format!("{k} of {} stations", self.stations),
            })?;
        if let Topology::Router { endpoint } = &self.topology {
            return Ok(self.client_of(endpoint));
        }
        Ok(Endpoints {
            mode: Mode::Peer,
            listen: vec![listen.to_owned()],
            connect: self.all_station_endpoints()[..k as usize].to_vec(),
            lease_ms: self.mission.lease_ms,
            zenoh_json5: self.zenoh_json5.clone(),
        })
    }

    /// Partitions need a free-running clock (a lockstep phase waits for every robot) and
    /// name only robots of the scenario and stations there are.
    fn validate_partitions(&self, s: &Scenario) -> Result<(), NetError> {
        let bad = |reason: String| {
            Err(NetError::InvalidParameter {
                name: "partition",
                reason,
            })
        };
        if !self.partitions.is_empty() && self.mission.clock == Clock::Lockstep {
            return bad("a partition needs a free-running clock (--tick-ms)".into());
        }
        for p in &self.partitions {
            if p.group.is_empty() {
                return bad("an empty group".into());
            }
            if let Some(split) = self.split_process(s, &p.group) {
                return bad(format!(
                    "the group splits robot process {split}: with {} robots a process, a group holds whole processes",
                    self.robots_per_process
                ));
            }
            for m in &p.group {
                match *m {
                    Member::Robot(r) if !s.robots.iter().any(|x| x.id == r.0) => {
                        return bad(format!("{r} is not in the scenario"));
                    }
                    Member::Station(k) if k >= self.stations => {
                        return bad(format!(
                            "station:{k}: the team has {} stations",
                            self.stations
                        ));
                    }
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// A robot process of which `group` holds some robots but not all.
    fn split_process(&self, s: &Scenario, group: &[Member]) -> Option<usize> {
        let held = |i: usize| {
            let id = RobotId(s.robots[i].id);
            group.contains(&Member::Robot(id))
        };
        (0..s.robots.len())
            .filter(|&i| held(i))
            .map(|i| self.process_of(i))
            .find(|&p| (0..s.robots.len()).any(|j| self.process_of(j) == p && !held(j)))
    }

    /// Writes the plan to `path`.
    ///
    /// # Errors
    /// [`NetError::Io`] when it cannot be written.
    pub fn save(&self, path: &Path) -> Result<(), NetError> {
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| NetError::Protocol(format!("plan: {e}")))?;
        std::fs::write(path, text)
            .map_err(|e| NetError::io(format!("writing {}", path.display()), e))
    }

    /// Reads a plan from `path`.
    ///
    /// # Errors
    /// [`NetError::Io`] when it cannot be read; [`NetError::InvalidParameter`] when it is
    /// not a plan.
    pub fn load(path: &Path) -> Result<Self, NetError> {
        let bytes = read_bounded(path, MAX_PLAN_BYTES, "plan")?;
        serde_json::from_slice(&bytes).map_err(|e| NetError::InvalidParameter {
            name: "plan",
            reason: format!("{}: {e}", path.display()),
        })
    }
}

fn one() -> u32 {
    1
}

/// A mission id nobody else has: the clock and the process id, mixed (random per mission;
/// what keeps missions apart on a shared network is this id, what keeps intruders out is
/// the key).
#[must_use]
pub fn fresh_mission() -> MissionId {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    let a = frta_rng::splitmix64(nanos ^ (u64::from(std::process::id()) << 32));
    let b = frta_rng::splitmix64(a ^ nanos.rotate_left(17));
    let mut id = [0u8; 16];
    id[..8].copy_from_slice(&a.to_le_bytes());
    id[8..].copy_from_slice(&b.to_le_bytes());
    MissionId(id)
}

/// Reads at most `max` bytes of `path`, refusing a longer file.
pub(crate) fn read_bounded(path: &Path, max: u64, what: &str) -> Result<Vec<u8>, NetError> {
    use std::io::Read;
    let file = std::fs::File::open(path)
        .map_err(|e| NetError::io(format!("opening the {what} {}", path.display()), e))?;
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| NetError::io(format!("reading the {what} {}", path.display()), e))?;
    if bytes.len() as u64 > max {
        return Err(NetError::InvalidParameter {
            name: "file",
            reason: format!("the {what} {} is longer than {max} bytes", path.display()),
        });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let s = Scenario::paper_instance(1).expect("instance 1");
        Plan::local(
            &s,
            SimConfig::static_scenario(),
            "FRTA",
            1,
            0,
            "target/plan-test".into(),
        )
        .expect("ports")
    }

    fn refused(p: Plan) -> String {
        use frta_proto::ProtoError;
        match p.validate() {
            Err(
                NetError::InvalidParameter { name, .. }
                | NetError::Sim(frta_sim::SimError::InvalidParameter { name, .. }),
            ) => name.to_owned(),
            Err(NetError::Proto(e)) => match *e {
                ProtoError::InvalidParameter { name, .. }
                | ProtoError::Sim(frta_sim::SimError::InvalidParameter { name, .. }) => {
                    name.to_owned()
                }
                e => format!("{e}"),
            },
            Err(e) => format!("{e}"),
            Ok(_) => "accepted".into(),
        }
    }

    #[test]
    fn a_plan_out_of_range_is_refused_by_name() {
        assert!(plan().validate().is_ok());
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        drop: 1.0,
                        ..base.mission
                    },
                    ..base
                }
            }),
            "drop"
        );
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        drop: f64::NAN,
                        ..base.mission
                    },
                    ..base
                }
            }),
            "drop"
        );
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        algorithm: "nope".into(),
                        ..base.mission
                    },
                    ..base
                }
            }),
            "algorithm"
        );
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        ack_timeout_ms: 0,
                        ..base.mission
                    },
                    ..base
                }
            }),
            "ack_timeout_ms"
        );
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        clock: Clock::FreeRunning { tick_ms: 0 },
                        ..base.mission
                    },
                    ..base
                }
            }),
            "tick_ms"
        );
        let mut p = plan();
        p.robot_endpoints.pop();
        assert_eq!(refused(p), "robot_endpoints");
        let ghost = Fault::Kill {
            target: Target::Robot(RobotId(99)),
            tick: 3,
        };
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        faults: vec![ghost],
                        ..base.mission
                    },
                    ..base
                }
            }),
            "fault"
        );
        let radio = SimConfig {
            comm: frta_sim::Comm {
                loss: 0.5,
                ..frta_sim::Comm::default()
            },
            ..SimConfig::default()
        };
        assert_eq!(
            refused({
                let base = plan();
                Plan {
                    mission: Mission {
                        config: radio,
                        ..base.mission
                    },
                    ..base
                }
            }),
            "comm"
        );
        assert_eq!(
            refused(Plan {
                robots_per_process: 0,
                ..plan()
            }),
            "robots_per_process"
        );
        let three = || Plan {
            robots_per_process: 3,
            ..plan()
        };
        assert!(three().validate().is_ok());
        assert_eq!(three().processes(), 2);
        assert_eq!(
            refused({
                let base = three();
                Plan {
                    mission: Mission {
                        faults: vec![Fault::Kill {
                            target: Target::Holder,
                            tick: 4,
                        }],
                        ..base.mission
                    },
                    ..base
                }
            }),
            "fault"
        );
        assert_eq!(
            refused({
                let base = three();
                Plan {
                    mission: Mission {
                        config: SimConfig::dynamic_scenario(),
                        ..base.mission
                    },
                    ..base
                }
            }),
            "robots_per_process"
        );
        let free = |p: Plan| Plan {
            mission: Mission {
                clock: Clock::FreeRunning { tick_ms: 10 },
                ..p.mission
            },
            ..p
        };
        let split = Partition::parse("0,1@5:100").expect("a partition");
        let whole = Partition::parse("0,1,2@5:100").expect("a partition");
        assert_eq!(
            refused(Plan {
                partitions: vec![split.clone()],
                ..free(three())
            }),
            "partition"
        );
        assert!(
            Plan {
                partitions: vec![whole],
                ..free(three())
            }
            .validate()
            .is_ok()
        );
        assert_eq!(
            refused(Plan {
                partitions: vec![split],
                ..plan()
            }),
            "partition"
        );
        let big = Scenario::paper_instance(4).expect("instance 4");
        let local = Plan::local(
            &big,
            SimConfig::static_scenario(),
            "FRTA",
            1,
            0,
            "target/plan-test".into(),
        )
        .expect("ports");
        assert!(matches!(local.topology, Topology::Router { .. }));
        assert!(local.validate().is_ok());
        assert_eq!(
            refused(Plan {
                topology: Topology::Mesh,
                ..local
            }),
            "topology"
        );
        assert!(plan().robot_endpoints(6).is_err());
        assert_eq!(plan().robot_endpoints(2).expect("robot 2").connect.len(), 3);
    }

    #[test]
    fn keys_and_plans_round_trip_through_files() {
        let dir = std::env::temp_dir().join(format!("frta-plan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a directory");
        let short = dir.join("short.key");
        std::fs::write(&short, b"too short").expect("written");
        assert!(matches!(
            Plan {
                key_file: Some(short),
                ..plan()
            }
            .key(),
            Err(NetError::Wire(_))
        ));
        let long = dir.join("long.key");
        std::fs::write(&long, vec![7u8; (MAX_KEY_FILE_BYTES + 1) as usize]).expect("written");
        assert!(matches!(
            Plan {
                key_file: Some(long),
                ..plan()
            }
            .key(),
            Err(NetError::InvalidParameter { .. })
        ));
        assert!(matches!(
            Plan {
                key_file: Some(dir.join("absent")),
                ..plan()
            }
            .key(),
            Err(NetError::Io { .. })
        ));
        let p = plan();
        let path = dir.join("plan.json");
        p.save(&path).expect("saved");
        assert_eq!(Plan::load(&path).expect("loaded"), p);
        std::fs::write(&path, b"{ not a plan").expect("written");
        assert!(Plan::load(&path).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
