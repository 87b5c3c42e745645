//! Scenarios as data: the JSON format, validation, and the paper's built-in instances.

use std::path::Path;

use frta_alloc::{AffinityTable, Point, TaskView};
use frta_token::TaskId;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// The longest mission a scenario may have, in ticks (a run's ticks are bounded by it).
pub const MAX_MISSION_TICKS: u32 = 10_000_000;

/// The world: the closed box `[0, width] x [0, height]` in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldSize {
    /// Width in pixels.
    pub width: f64,
    /// Height in pixels.
    pub height: f64,
}

impl WorldSize {
    /// Whether `p` is inside the closed box.
    #[must_use]
    pub fn contains(&self, p: Point) -> bool {
        p.x >= 0.0 && p.y >= 0.0 && p.x <= self.width && p.y <= self.height
    }
}

/// A robot of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotSpec {
    /// Unique id.
    pub id: u32,
    /// Its AS combinations (rows of the affinity table).
    pub as_combinations: Vec<usize>,
    /// Start x.
    pub x: f64,
    /// Start y.
    pub y: f64,
    /// Speed in pixels per tick (1 if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// A tick at which the robot fails (scheduled failure), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fail_at: Option<u32>,
}

/// A task of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskSpec {
    /// Unique id.
    pub id: u32,
    /// Target type (column of the affinity table).
    pub target_type: usize,
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// Execution time in ticks.
    pub execution_ticks: u32,
    /// Stimulus (0.6 in the paper).
    pub stimulus: f64,
    /// The tick at which the task becomes known (the base station adds it to the token);
    /// absent: known at the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrival_tick: Option<u32>,
    /// The last tick by which it must be completed; a task not completed by then expires, is
    /// removed from the token and counts as missed. Absent: no deadline.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadline_tick: Option<u32>,
}

impl TaskSpec {
    /// The task as allocators see it.
    #[must_use]
    pub fn view(&self) -> TaskView {
        TaskView {
            id: TaskId(self.id),
            position: Point::new(self.x, self.y),
            target_type: self.target_type,
            execution_ticks: self.execution_ticks,
            stimulus: self.stimulus,
        }
    }
}

/// A validated scenario. See `docs/scenario-format.md` for the JSON layout.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    /// Name used in reports.
    pub name: String,
    /// Free text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Where the data comes from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The world.
    pub world: WorldSize,
    /// Mission length in ticks: every robot's resource.
    pub mission_ticks: u32,
    /// The affinity table.
    #[serde(rename = "affinity_table", serialize_with = "ser_table")]
    pub affinity: AffinityTable,
    /// The robots, in file order.
    pub robots: Vec<RobotSpec>,
    /// The tasks, in file order (the token's order).
    pub tasks: Vec<TaskSpec>,
    /// Where the base station stands (`None`: the world's centre): it issues the token, and
    /// the market protocols' auctioneer and planner talk to the robots from there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_station: Option<BaseStation>,
}

/// The base station's place in the world, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseStation {
    /// Its x.
    pub x: f64,
    /// Its y.
    pub y: f64,
}

impl Scenario {
    /// Where the base station stands: the scenario's place, or the world's centre.
    #[must_use]
    pub fn base_position(&self) -> frta_alloc::Point {
        self.base_station.map_or_else(
            || frta_alloc::Point::new(self.world.width / 2.0, self.world.height / 2.0),
            |b| frta_alloc::Point::new(b.x, b.y),
        )
    }
}

fn ser_table<S: serde::Serializer>(t: &AffinityTable, s: S) -> Result<S::Ok, S::Error> {
    RawTable {
        rows: Some(serde_json::Value::String("AS combination".into())),
        columns: Some(serde_json::Value::String("target type".into())),
        values: t.rows().to_vec(),
    }
    .serialize(s)
}

#[derive(Serialize, Deserialize)]
struct RawTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rows: Option<serde_json::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    columns: Option<serde_json::Value>,
    values: Vec<Vec<f64>>,
}

/// The file layout, with loose number types so that bad values get our own messages.
#[derive(Deserialize)]
struct RawScenario {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    source: Option<String>,
    world: RawWorld,
    mission_ticks: f64,
    affinity_table: RawTable,
    robots: Vec<RawRobot>,
    tasks: Vec<RawTask>,
    #[serde(default)]
    base_station: Option<BaseStation>,
}

#[derive(Deserialize)]
struct RawWorld {
    width: f64,
    height: f64,
}

#[derive(Deserialize)]
struct RawRobot {
    id: f64,
    as_combinations: Vec<f64>,
    x: f64,
    y: f64,
    #[serde(default)]
    speed: Option<f64>,
    #[serde(default)]
    fail_at: Option<f64>,
}

#[derive(Deserialize)]
struct RawTask {
    id: f64,
    target_type: f64,
    x: f64,
    y: f64,
    execution_ticks: f64,
    #[serde(default = "default_stimulus")]
    stimulus: f64,
    #[serde(default)]
    arrival_tick: Option<f64>,
    #[serde(default)]
    deadline_tick: Option<f64>,
}

/// A file's number as a whole `u32` id, tick or count, or why not (`field` names it).
fn whole_u32(v: f64, field: &str) -> Result<u32, String> {
    whole(v, f64::from(u32::MAX))
        .map(|v| v as u32)
        .map_err(|e| format!("{field} {e}"))
}

impl RawRobot {
    /// The robot as the model holds it (the `k`-th of the file), or what is wrong and why;
    /// only the file's loose number types are checked here, the model's rules by `validate`.
    fn spec(&self, k: usize) -> Result<RobotSpec, (String, String)> {
        let id = whole_u32(self.id, "id").map_err(|e| (format!("robot #{k}"), e))?;
        let at = |e: String| (format!("robot {id}"), e);
        let as_combinations = (self.as_combinations.iter())
            .map(|&a| {
                whole(a, 1e9)
                    .map(|a| a as usize)
                    .map_err(|e| at(format!("AS combination {e}")))
            })
            .collect::<Result<_, _>>()?;
        let fail_at = (self.fail_at)
            .map(|t| whole_u32(t, "fail_at").map_err(at))
            .transpose()?;
        Ok(RobotSpec {
            id,
            as_combinations,
            x: self.x,
            y: self.y,
            speed: self.speed,
            fail_at,
        })
    }
}

impl RawTask {
    /// The task as the model holds it (the `k`-th of the file), or what is wrong and why.
    fn spec(&self, k: usize) -> Result<TaskSpec, (String, String)> {
        let id = whole_u32(self.id, "id").map_err(|e| (format!("task #{k}"), e))?;
        let at = |e: String| (format!("task {id}"), e);
        let target_type =
            whole(self.target_type, 1e9).map_err(|e| at(format!("target_type {e}")))? as usize;
        let execution_ticks = whole_u32(self.execution_ticks, "execution_ticks").map_err(at)?;
        let tick =
            |v: Option<f64>, field: &str| v.map(|t| whole_u32(t, field).map_err(at)).transpose();
        Ok(TaskSpec {
            id,
            target_type,
            x: self.x,
            y: self.y,
            execution_ticks,
            stimulus: self.stimulus,
            arrival_tick: tick(self.arrival_tick, "arrival_tick")?,
            deadline_tick: tick(self.deadline_tick, "deadline_tick")?,
        })
    }
}

/// The first of `items` (with their ids, in order) that repeats an earlier id or has a
/// `problem`: its id and why.
fn first_problem<'a, T: 'a>(
    items: impl Iterator<Item = (u32, &'a T)>,
    problem: impl Fn(&T) -> Option<String>,
) -> Option<(u32, String)> {
    let mut ids = std::collections::BTreeSet::new();
    for (id, item) in items {
        let reason = if ids.insert(id) {
            problem(item)
        } else {
            Some("duplicate id".into())
        };
        if let Some(reason) = reason {
            return Some((id, reason));
        }
    }
    None
}

fn default_stimulus() -> f64 {
    0.6
}

/// serde's message without its " at line L column C" (the error says where already), cut to
/// a readable length.
fn json_reason(e: &serde_json::Error) -> String {
    let full = e.to_string();
    let msg = match full.rfind(" at line ") {
        Some(at) if e.line() > 0 => &full[..at],
        _ => full.as_str(),
    };
    crate::error::short(msg)
}

/// A whole number in `[0, max]`, or why not.
fn whole(v: f64, max: f64) -> Result<u64, String> {
    if !v.is_finite() {
        Err(format!("{v} is not a finite number"))
    } else if v < 0.0 {
        Err(format!("{v} is negative"))
    } else if v.fract() != 0.0 {
        Err(format!("{v} is not a whole number"))
    } else if v > max {
        Err(format!("{v} is too large (at most {max})"))
    } else {
        Ok(v as u64)
    }
}

impl Scenario {
    /// Parses and validates a scenario; `fallback_name` names it when the file has no `name`
    /// (typically the file stem).
    ///
    /// # Errors
    /// [`SimError::Json`] with line and column for malformed JSON or a wrong layout;
    /// [`SimError::Invalid`] naming the robot or task and why (outside the world, an AS index
    /// missing from the affinity table, a negative execution time, duplicate ids, ...).
    pub fn from_json(text: &str, fallback_name: &str) -> Result<Self, SimError> {
        // A byte-order mark is no JSON, but editors write one.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let json_err = |e: serde_json::Error| SimError::Json {
            name: fallback_name.to_owned(),
            line: e.line(),
            column: e.column(),
            reason: json_reason(&e),
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(json_err)?;
        crate::fields::check(&value, fallback_name)?;
        let raw: RawScenario = serde_json::from_str(text).map_err(json_err)?;
        let name = raw.name.clone().unwrap_or_else(|| fallback_name.to_owned());
        let bad = |what: String, reason: String| SimError::Invalid {
            name: name.clone(),
            what,
            reason,
        };
        let world = WorldSize {
            width: raw.world.width,
            height: raw.world.height,
        };
        // Here only what the file's loose number types need (whole numbers, ids); the
        // model's rules are `validate`'s, shared with scenarios built in code.
        let mission_ticks = whole(raw.mission_ticks, f64::from(u32::MAX))
            .map_err(|r| bad("mission_ticks".into(), r))? as u32;
        let affinity = AffinityTable::new(raw.affinity_table.values)
            .map_err(|e| bad("affinity_table".into(), e.to_string()))?;
        let robots = (raw.robots.iter().enumerate())
            .map(|(k, r)| r.spec(k).map_err(|(what, reason)| bad(what, reason)))
            .collect::<Result<Vec<_>, _>>()?;
        let tasks = (raw.tasks.iter().enumerate())
            .map(|(k, t)| t.spec(k).map_err(|(what, reason)| bad(what, reason)))
            .collect::<Result<Vec<_>, _>>()?;
        let scenario = Scenario {
            name,
            description: raw.description,
            source: raw.source,
            world,
            mission_ticks,
            affinity,
            robots,
            tasks,
            base_station: raw.base_station,
        };
        scenario.validate()?;
        Ok(scenario)
    }

    /// Checks a scenario built in code (the fields are public): the same rules as
    /// [`from_json`](Self::from_json) applies to files. [`crate::simulate`] calls it first.
    ///
    /// # Errors
    /// [`SimError::Invalid`] naming the robot or task and why.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |what: String, reason: String| SimError::Invalid {
            name: self.name.clone(),
            what,
            reason,
        };
        if let Some((what, reason)) = self.world_problem() {
            return Err(bad(what.into(), reason));
        }
        if let Some(b) = self.base_station
            && !(b.x.is_finite()
                && b.y.is_finite()
                && self.world.contains(frta_alloc::Point::new(b.x, b.y)))
        {
            return Err(bad(
                "base_station".into(),
                format!("({}, {}) is not a point of the world", b.x, b.y),
            ));
        }
        let robots = self.robots.iter().map(|r| (r.id, r));
        if let Some((id, reason)) = first_problem(robots, |r| self.robot_problem(r)) {
            return Err(bad(format!("robot {id}"), reason));
        }
        let tasks = self.tasks.iter().map(|t| (t.id, t));
        if let Some((id, reason)) = first_problem(tasks, |t| self.task_problem(t)) {
            return Err(bad(format!("task {id}"), reason));
        }
        if self.robots.is_empty() {
            return Err(bad(
                "robots".into(),
                "a scenario needs at least one robot".into(),
            ));
        }
        Ok(())
    }

    /// What is wrong with the world's size or the mission's length, if anything: the field
    /// and why.
    fn world_problem(&self) -> Option<(&'static str, String)> {
        let w = self.world;
        for (k, v) in [("width", w.width), ("height", w.height)] {
            if !(v.is_finite() && v > 0.0) {
                return Some(("world", format!("{k} must be finite and > 0, got {v}")));
            }
        }
        if self.mission_ticks == 0 || self.mission_ticks > MAX_MISSION_TICKS {
            return Some((
                "mission_ticks",
                format!(
                    "must be from 1 to {MAX_MISSION_TICKS} (frta_sim::MAX_MISSION_TICKS), got {}",
                    self.mission_ticks
                ),
            ));
        }
        None
    }

    /// Why a position is not in the world, if it is not.
    fn outside(&self, x: f64, y: f64) -> Option<String> {
        let w = self.world;
        (!w.contains(Point::new(x, y))).then(|| {
            format!(
                "position ({x}, {y}) is outside the world {} x {}",
                w.width, w.height
            )
        })
    }

    /// What is wrong with robot `r` (its id aside), if anything.
    fn robot_problem(&self, r: &RobotSpec) -> Option<String> {
        if r.as_combinations.is_empty() {
            return Some("it has no AS combination".into());
        }
        let rows = self.affinity.combinations();
        if let Some(a) = r.as_combinations.iter().find(|a| **a >= rows) {
            return Some(format!(
                "AS combination {a} is missing from the affinity table ({rows} rows)"
            ));
        }
        if let Some(why) = self.outside(r.x, r.y) {
            return Some(why);
        }
        if let Some(v) = r.speed
            && !(v.is_finite() && v > 0.0)
        {
            return Some(format!("speed must be finite and > 0, got {v}"));
        }
        (r.fail_at == Some(0)).then(|| {
            "fail_at must be at least 1: ticks count from 1, and a robot failed from the start is better left out".into()
        })
    }

    /// What is wrong with task `t` (its id aside), if anything.
    fn task_problem(&self, t: &TaskSpec) -> Option<String> {
        let columns = self.affinity.target_types();
        if t.target_type >= columns {
            return Some(format!(
                "target type {} is missing from the affinity table ({columns} columns)",
                t.target_type
            ));
        }
        if let Some(why) = self.outside(t.x, t.y) {
            return Some(why);
        }
        if let Some(a) = t.arrival_tick
            && a > self.mission_ticks
        {
            return Some(format!(
                "arrival_tick {a} is after the mission's end (mission_ticks {})",
                self.mission_ticks
            ));
        }
        if let Some(d) = t.deadline_tick
            && d < t.arrival_tick.unwrap_or(0).max(1)
        {
            return Some(format!(
                "deadline_tick {d} is before the task can be done (arrival_tick {}; ticks count from 1)",
                t.arrival_tick.unwrap_or(0)
            ));
        }
        (!(t.stimulus.is_finite() && t.stimulus >= 0.0))
            .then(|| format!("stimulus must be finite and >= 0, got {}", t.stimulus))
    }

    /// Reads a scenario file; a file without `name` is named by its stem.
    ///
    /// # Errors
    /// [`SimError::Io`], or as [`from_json`](Self::from_json).
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, SimError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let stem = path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
        Self::from_json(&text, &stem)
    }

    /// The scenario as JSON in the file layout (round-trips through [`from_json`](Self::from_json)).
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}
