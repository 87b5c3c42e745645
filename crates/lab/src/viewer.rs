//! The replay page: one self-contained HTML file (inline script and style, no network) that
//! plays one or two run traces on a canvas.
//!
//! The page shows robots coloured by their AS combinations (capability), tasks by target
//! type, completed tasks faded, failed robots grey, the token's holder ringed with its recent
//! trail, claim lines from robot to task and task labels on hover; play / pause, step, a scrub
//! bar and speed, with keyboard shortcuts (space, arrows, Home, End, + and -); a side panel
//! whose figures follow the cursor with small charts over time. Two traces play side by side
//! with one cursor.
//!
//! For tests and embedding: an element `#summary` whose `data-completed-pct`,
//! `data-messages` and `data-reward-sum` attributes are the first run's figures at the cursor
//! (rebuilt by the page from the trace's events), `data-tick` the cursor and `data-errors` the
//! script errors seen; `window.frtaViewer` with `seek(t)`, `state()`, `play()`, `pause()` and
//! `ticks`; a URL fragment `#t=end` or `#t=120` seeks on load.

use serde::Serialize;

use crate::trace::Record;
use frta_sim::{RunReport, Scenario, SimError};

/// The most robots a page shows: beyond, the trace's motion alone passes tens of megabytes
/// and a browser tab slows to a crawl, so [`page`] refuses (docs/viewer.md).
pub const MAX_VIEW_ROBOTS: usize = 2_000;

/// The most tasks a page shows (likewise).
pub const MAX_VIEW_TASKS: usize = 50_000;

/// What the page needs of one run, flattened for the script.
#[derive(Serialize)]
struct Run<'a> {
    algorithm: &'a str,
    scenario: &'a str,
    /// The run seed, as a decimal string (a JavaScript number would lose its last digits).
    seed: String,
    /// The experiment's master seed, when the trace names it, as a decimal string.
    master_seed: Option<String>,
    /// The run's index.
    run: u64,
    world: [f64; 2],
    mission: u32,
    robots: Vec<RobotOut>,
    tasks: Vec<TaskOut>,
    /// Per robot (as `robots`): `[t0, t1, x0, y0, x1, y1]` flattened, by `t0`.
    moves: Vec<Vec<f64>>,
    /// `[tick, kind, id, value]` in the order they happened: `arrive` (task), `fail`
    /// (robot), `release` (task), `reissue` (robot), `pass` (holder; value 1 if it received
    /// the token), `claim` (task; value the robot), `start` and `finish` (task; value the
    /// reward), `expire` (task).
    events: Vec<Event>,
    /// `[tick, completed, messages, reward, resource]`.
    ticks: Vec<TickFigures>,
    report: &'a RunReport,
}

#[derive(Serialize)]
struct RobotOut {
    id: u32,
    x: f64,
    y: f64,
    /// Index of the robot's AS combinations among the scenario's distinct ones (its colour).
    kind: usize,
    label: String,
}

#[derive(Serialize)]
struct TaskOut {
    id: u32,
    x: f64,
    y: f64,
    #[serde(rename = "type")]
    target_type: usize,
    pending: bool,
}

fn flatten<'a>(records: &'a [Record]) -> Result<Run<'a>, SimError> {
    let bad = |reason: &str| SimError::InvalidParameter {
        name: "trace",
        reason: reason.into(),
    };
    let Some(Record::Header(h)) = records.first() else {
        return Err(bad("the first record is not a header"));
    };
    let Some(Record::End(report)) = records.last() else {
        return Err(bad("the last record is not the report"));
    };
    let s = &h.scenario;
    if s.robots.len() > MAX_VIEW_ROBOTS || s.tasks.len() > MAX_VIEW_TASKS {
        return Err(SimError::InvalidParameter {
            name: "view",
            reason: format!(
                "{} robots and {} tasks: a page shows at most {MAX_VIEW_ROBOTS} robots and {MAX_VIEW_TASKS} tasks (frta_lab::viewer::MAX_VIEW_ROBOTS, MAX_VIEW_TASKS); write the trace (run_scenario --trace) or MCAP instead",
                s.robots.len(),
                s.tasks.len()
            ),
        });
    }
    let robots = robots_out(s);
    let moves: Vec<Vec<f64>> = crate::trace::motions(records, s)
        .into_iter()
        .map(|segs| {
            segs.into_iter()
                .flat_map(|(t0, t1, a, b)| [f64::from(t0), f64::from(t1), a[0], a[1], b[0], b[1]])
                .collect()
        })
        .collect();
    let (events, ticks) = events_and_ticks(records);
    Ok(Run {
        algorithm: &h.algorithm,
        scenario: &s.name,
        seed: h.seed.to_string(),
        master_seed: h.master_seed.map(|m| m.to_string()),
        run: h.run,
        world: [s.world.width, s.world.height],
        mission: s.mission_ticks,
        robots,
        tasks: s
            .tasks
            .iter()
            .map(|t| TaskOut {
                id: t.id,
                x: t.x,
                y: t.y,
                target_type: t.target_type,
                pending: t.arrival_tick.is_some_and(|a| a > 0),
            })
            .collect(),
        moves,
        events,
        ticks,
        report,
    })
}

/// The scenario's robots for the page, each with its kind (the index of its AS combinations
/// among the scenario's distinct ones: its colour) and label.
fn robots_out(s: &Scenario) -> Vec<RobotOut> {
    let mut kinds: Vec<&Vec<usize>> = Vec::new();
    s.robots
        .iter()
        .map(|r| {
            let kind = kinds
                .iter()
                .position(|k| **k == r.as_combinations)
                .unwrap_or_else(|| {
                    kinds.push(&r.as_combinations);
                    kinds.len() - 1
                });
            let label = r
                .as_combinations
                .iter()
                .map(|c| format!("a{c}"))
                .collect::<Vec<_>>()
                .join("+");
            RobotOut {
                id: r.id,
                x: r.x,
                y: r.y,
                kind,
                label,
            }
        })
        .collect()
}

/// A page event: `[tick, kind, id, value]` (see [`Run::events`]).
type Event = (u32, &'static str, u32, f64);

/// A tick's figures: `[tick, completed, messages, reward, resource]`.
type TickFigures = (u32, u32, u64, f64, u64);

/// The page's events (in the order they happened) and per-tick figures, from the trace's
/// records.
fn events_and_ticks(records: &[Record]) -> (Vec<Event>, Vec<TickFigures>) {
    let (mut events, mut ticks) = (Vec::new(), Vec::new());
    for r in records {
        match r {
            Record::Arrived { tick, task } => events.push((*tick, "arrive", *task, 0.0)),
            Record::Pass {
                tick,
                holder,
                received,
                claimed,
                ..
            } => {
                events.push((*tick, "pass", *holder, f64::from(u8::from(*received))));
                events.extend(
                    claimed
                        .iter()
                        .map(|c| (*tick, "claim", c.task, f64::from(*holder))),
                );
            }
            Record::Finish {
                tick, task, reward, ..
            } => events.push((*tick, "finish", *task, *reward)),
            Record::Start { tick, task, .. } => events.push((*tick, "start", *task, 0.0)),
            Record::Failure {
                tick,
                robot,
                released,
            } => {
                events.push((*tick, "fail", *robot, 0.0));
                events.extend(released.iter().map(|t| (*tick, "release", *t, 0.0)));
            }
            Record::Reissue { tick, to, .. } => events.push((*tick, "reissue", *to, 0.0)),
            Record::Expire { tick, task } => events.push((*tick, "expire", *task, 0.0)),
            Record::Tick {
                tick,
                completed,
                messages,
                reward,
                resource_used,
            } => ticks.push((*tick, *completed, *messages, *reward, *resource_used)),
            _ => {}
        }
    }
    (events, ticks)
}

/// The page for one trace, or two side by side (`traces` of one or two runs, each a whole
/// trace: header first, report last).
///
/// # Errors
/// [`SimError::InvalidParameter`] for no trace or more than two, a trace without header or
/// report, or a scenario over [`MAX_VIEW_ROBOTS`] / [`MAX_VIEW_TASKS`].
pub fn page(traces: &[&[Record]]) -> Result<String, SimError> {
    if traces.is_empty() || traces.len() > 2 {
        return Err(SimError::InvalidParameter {
            name: "view",
            reason: format!("a page plays one or two traces, got {}", traces.len()),
        });
    }
    let runs = traces
        .iter()
        .map(|t| flatten(t))
        .collect::<Result<Vec<_>, _>>()?;
    let data = serde_json::to_string(&runs).map_err(|e| SimError::InvalidParameter {
        name: "view",
        reason: e.to_string(),
    })?;
    // Inside a script element only "</" could end it early; JSON allows "<\/" for it.
    let data = data.replace("</", "<\\/");
    let title = runs
        .iter()
        .map(|r| format!("{} {}", r.scenario, r.algorithm))
        .collect::<Vec<_>>()
        .join(" vs ");
    Ok(TEMPLATE
        .replace("__TITLE__", &html_escape(&title))
        .replace("__DATA__", &data))
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const TEMPLATE: &str = include_str!("viewer.html");
