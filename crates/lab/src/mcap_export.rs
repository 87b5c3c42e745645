//! MCAP export of a run trace, for Foxglove and Rerun (feature `mcap`).
//!
//! One tick is one second of log time (tick `t` at `t` x 10^9 ns). Every channel carries
//! JSON messages (`message_encoding` `json`) with a JSON Schema (`jsonschema`):
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/robots` | `frta.RobotPoses` | one per tick from 0 to the last: every robot's `id`, `x`, `y`, `alive` |
//! | `/tasks` | `frta.TaskState` | one per task at tick 0, then one per change of a task's state |
//! | `/token` | `frta.TokenHolder` | one per token visit and per re-issue: `holder`, `epoch`, `received` |
//! | `/events` | `frta.Event` | one per event record of the trace (the record itself; not the motion segments or the tick figures) |
//! | `/figures` | `frta.Figures` | one per tick record: `completed`, `messages`, `reward`, `resource_used` |
//!
//! ```
//! use frta_lab::{mcap_export, trace::Tracer};
//! use frta_sim::{Scenario, SimConfig, simulate};
//! let scenario = Scenario::paper_instance(1)?;
//! let config = SimConfig::default();
//! let mut tracer = Tracer::new(&scenario, &config, "FRTA", 1, 0);
//! let report = simulate(&scenario, &frta_alloc::Frta::new(), &config, 1, 0, &mut tracer)?;
//! let mut file = std::io::Cursor::new(Vec::new());
//! let counts = mcap_export::write(&tracer.finish(&report), &mut file)?;
//! assert_eq!(counts.robots, u64::from(report.ticks) + 1);
//! # Ok::<(), frta_sim::SimError>(())
//! ```

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use serde_json::json;

use crate::trace::Record;
use frta_sim::SimError;

/// Nanoseconds of log time per tick.
pub const NS_PER_TICK: u64 = 1_000_000_000;

/// Messages written per channel.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// `/robots`.
    pub robots: u64,
    /// `/tasks`.
    pub tasks: u64,
    /// `/token`.
    pub token: u64,
    /// `/events`.
    pub events: u64,
    /// `/figures`.
    pub figures: u64,
}

/// The channels: topic, schema name and JSON Schema.
pub const CHANNELS: [(&str, &str, &str); 5] = [
    (
        "/robots",
        "frta.RobotPoses",
        r#"{"type":"object","properties":{"tick":{"type":"integer"},"robots":{"type":"array","items":{"type":"object","properties":{"id":{"type":"integer"},"x":{"type":"number"},"y":{"type":"number"},"alive":{"type":"boolean"}}}}}}"#,
    ),
    (
        "/tasks",
        "frta.TaskState",
        r#"{"type":"object","properties":{"tick":{"type":"integer"},"task":{"type":"integer"},"x":{"type":"number"},"y":{"type":"number"},"target_type":{"type":"integer"},"state":{"type":"string","enum":["pending","open","claimed","completed","missed"]},"robot":{"type":["integer","null"]}}}"#,
    ),
    (
        "/token",
        "frta.TokenHolder",
        r#"{"type":"object","properties":{"tick":{"type":"integer"},"holder":{"type":"integer"},"epoch":{"type":"integer"},"received":{"type":"boolean"}}}"#,
    ),
    (
        "/events",
        "frta.Event",
        r#"{"type":"object","properties":{"type":{"type":"string"},"tick":{"type":"integer"}},"additionalProperties":true}"#,
    ),
    (
        "/figures",
        "frta.Figures",
        r#"{"type":"object","properties":{"tick":{"type":"integer"},"completed":{"type":"integer"},"messages":{"type":"integer"},"reward":{"type":"number"},"resource_used":{"type":"integer"}}}"#,
    ),
];

struct Out<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: [u16; 5],
    sequence: u32,
    counts: Counts,
}

fn err(e: impl std::fmt::Display) -> SimError {
    SimError::Io {
        path: "mcap".into(),
        reason: e.to_string(),
    }
}

impl<W: Write + Seek> Out<W> {
    fn send(
        &mut self,
        channel: usize,
        tick: u32,
        value: &serde_json::Value,
    ) -> Result<(), SimError> {
        let data = serde_json::to_vec(value).map_err(err)?;
        self.sequence += 1;
        let time = u64::from(tick) * NS_PER_TICK;
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: self.channels[channel],
                    sequence: self.sequence,
                    log_time: time,
                    publish_time: time,
                },
                &data,
            )
            .map_err(err)?;
        let c = &mut self.counts;
        *[
            &mut c.robots,
            &mut c.tasks,
            &mut c.token,
            &mut c.events,
            &mut c.figures,
        ][channel] += 1;
        Ok(())
    }
}

/// Writes `records` (a whole trace: header first, report last) as MCAP to `out`; returns the
/// messages per channel.
///
/// # Errors
/// [`SimError::InvalidParameter`] for a trace without a header; [`SimError::Io`] if writing
/// fails.
pub fn write<W: Write + Seek>(records: &[Record], out: W) -> Result<Counts, SimError> {
    let Some(Record::Header(h)) = records.first() else {
        return Err(SimError::InvalidParameter {
            name: "trace",
            reason: "the first record is not a header".into(),
        });
    };
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .create(out)
        .map_err(err)?;
    let mut channels = [0u16; 5];
    for (k, (topic, name, schema)) in CHANNELS.iter().enumerate() {
        let schema = writer
            .add_schema(name, "jsonschema", schema.as_bytes())
            .map_err(err)?;
        channels[k] = writer
            .add_channel(schema, topic, "json", &BTreeMap::new())
            .map_err(err)?;
    }
    let mut o = Out {
        writer,
        channels,
        sequence: 0,
        counts: Counts::default(),
    };
    tasks_and_events(&mut o, records, &h.scenario)?;
    o.writer.finish().map_err(err)?;
    Ok(o.counts)
}

/// A change of a task's state: task id, new state, robot.
type Change = (u32, &'static str, Option<u32>);

/// `/tasks` (the start, then each change), `/token`, `/events` and `/figures`.
fn tasks_and_events<W: Write + Seek>(
    o: &mut Out<W>,
    records: &[Record],
    s: &frta_sim::Scenario,
) -> Result<(), SimError> {
    let task_json = |tick: u32, k: usize, state: &str, robot: Option<u32>| {
        let t = &s.tasks[k];
        json!({"tick": tick, "task": t.id, "x": t.x, "y": t.y, "target_type": t.target_type, "state": state, "robot": robot})
    };
    let index = frta_sim::ids::IdIndex::new(s.tasks.iter().map(|t| t.id));
    let at = |id: u32| index.get(id);
    for (k, t) in s.tasks.iter().enumerate() {
        let state = if t.arrival_tick.is_some_and(|a| a > 0) {
            "pending"
        } else {
            "open"
        };
        o.send(1, 0, &task_json(0, k, state, None))?;
    }
    poses(o, records)?;
    for r in &records[1..] {
        let Some((tick, changes)) = event(o, r)? else {
            continue;
        };
        o.send(3, tick, &serde_json::to_value(r).map_err(err)?)?;
        for (task, state, robot) in changes {
            if let Some(k) = at(task) {
                o.send(1, tick, &task_json(tick, k, state, robot))?;
            }
        }
    }
    Ok(())
}

/// Sends what record `r` puts on `/token` and `/figures`; for an event, its tick and the task
/// changes it makes (`None` for the records that are not events).
fn event<W: Write + Seek>(
    o: &mut Out<W>,
    r: &Record,
) -> Result<Option<(u32, Vec<Change>)>, SimError> {
    Ok(Some(match r {
        Record::Arrived { tick, task } => (*tick, vec![(*task, "open", None)]),
        Record::Pass {
            tick,
            holder,
            epoch,
            received,
            claimed,
            ..
        } => {
            o.send(
                2,
                *tick,
                &json!({"tick": tick, "holder": holder, "epoch": epoch, "received": received}),
            )?;
            (
                *tick,
                claimed
                    .iter()
                    .map(|c| (c.task, "claimed", Some(*holder)))
                    .collect(),
            )
        }
        Record::Reissue { tick, to, epoch } => {
            o.send(
                2,
                *tick,
                &json!({"tick": tick, "holder": to, "epoch": epoch, "received": true}),
            )?;
            (*tick, Vec::new())
        }
        Record::Finish {
            tick, robot, task, ..
        } => (*tick, vec![(*task, "completed", Some(*robot))]),
        Record::Failure { tick, released, .. } => {
            (*tick, released.iter().map(|t| (*t, "open", None)).collect())
        }
        Record::Expire { tick, task } => (*tick, vec![(*task, "missed", None)]),
        Record::Start { tick, .. } => (*tick, Vec::new()),
        Record::Tick {
            tick,
            completed,
            messages,
            reward,
            resource_used,
        } => {
            o.send(4, *tick, &json!({"tick": tick, "completed": completed, "messages": messages, "reward": reward, "resource_used": resource_used}))?;
            return Ok(None);
        }
        _ => return Ok(None),
    }))
}

/// `/robots`: every robot's position at every tick, from the trace's motion segments.
fn poses<W: Write + Seek>(o: &mut Out<W>, records: &[Record]) -> Result<(), SimError> {
    let Some(Record::Header(h)) = records.first() else {
        return Ok(());
    };
    let s = &h.scenario;
    let last = match records.last() {
        Some(Record::End(r)) => r.ticks,
        _ => 0,
    };
    let index = frta_sim::ids::IdIndex::new(s.robots.iter().map(|r| r.id));
    let segs = crate::trace::motions(records, s);
    let mut failed = vec![u32::MAX; s.robots.len()];
    for r in records {
        if let Record::Failure { tick, robot, .. } = r
            && let Some(i) = index.get(*robot)
        {
            failed[i] = *tick;
        }
    }
    let mut cursor = vec![0usize; s.robots.len()];
    let mut at: Vec<[f64; 2]> = s.robots.iter().map(|r| [r.x, r.y]).collect();
    for tick in 0..=last {
        let mut robots = Vec::with_capacity(s.robots.len());
        for i in 0..s.robots.len() {
            while cursor[i] < segs[i].len() && segs[i][cursor[i]].1 < tick {
                at[i] = segs[i][cursor[i]].3;
                cursor[i] += 1;
            }
            let p = match segs[i].get(cursor[i]) {
                Some(&(t0, t1, from, to)) if t0 <= tick => {
                    let f = f64::from(tick - t0) / f64::from((t1 - t0).max(1));
                    [
                        from[0] + (to[0] - from[0]) * f,
                        from[1] + (to[1] - from[1]) * f,
                    ]
                }
                _ => at[i],
            };
            robots.push(
                json!({"id": s.robots[i].id, "x": p[0], "y": p[1], "alive": failed[i] > tick}),
            );
        }
        o.send(0, tick, &json!({"tick": tick, "robots": robots}))?;
    }
    Ok(())
}
