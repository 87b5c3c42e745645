//! A hostile process for the tests: it joins the mission's network and publishes forged,
//! replayed, mutated and malformed frames on the mission's keys. Every one of them must be
//! refused and counted, none applied.

use std::time::{Duration, Instant};

use frta_token::wire::{Envelope, Key, MissionId, Sender, encode};
use frta_token::{MissionToken, RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use crate::NetError;
use crate::keys::Keys;
use crate::plan::Plan;
use crate::transport::{Event, Link};

/// The most frames an intruder publishes.
pub const INTRUDER_MAX_FRAMES: usize = 400;

/// How long an intruder waits without traffic from the mission before it leaves, ms.
pub const INTRUDER_SILENCE_MS: u64 = 3_000;

/// What an intruder published, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Attacks {
    /// Envelopes under a key of its own.
    pub forged: usize,
    /// Captured frames published again on their own key.
    pub replayed: usize,
    /// Captured frames published on another robot's key.
    pub redirected: usize,
    /// Captured frames with one byte changed.
    pub mutated: usize,
    /// Random bytes.
    pub garbage: usize,
    /// Envelopes of another mission id.
    pub foreign: usize,
}

/// Runs an intruder against `plan`'s mission, one frame every `every`, until
/// [`INTRUDER_MAX_FRAMES`] or [`INTRUDER_SILENCE_MS`] without traffic.
///
/// # Errors
/// [`NetError`] when its session cannot open.
pub fn run_intruder(plan: &Plan, every: Duration) -> Result<Attacks, NetError> {
    let scenario = plan.scenario()?;
    let keys = Keys::new(plan.mission.id);
    let link = Link::open(&plan.observer_endpoints(), keys.clone())?;
    link.subscribe(&format!("{}/**", keys.prefix()))?;
    let robots: Vec<RobotId> = scenario.robots.iter().map(|r| RobotId(r.id)).collect();
    let tasks: Vec<TaskId> = scenario.tasks.iter().map(|t| TaskId(t.id)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(plan.mission.run_seed() ^ 0x001A_7DE5);
    let own_key = Key::for_mission(b"not the mission's secret at all", plan.mission.id)?;
    let mut captured: Vec<(String, Vec<u8>)> = Vec::new();
    let mut attacks = Attacks::default();
    let mut heard = Instant::now();
    let mut next = Instant::now() + every;
    let mut sent = 0;
    while sent < INTRUDER_MAX_FRAMES && heard.elapsed() < Duration::from_millis(INTRUDER_SILENCE_MS)
    {
        if let Some(Event::Data { key, payload, .. }) = link.recv_timeout(Duration::from_millis(5))
        {
            heard = Instant::now();
            if captured.len() < 256 {
                captured.push((key, payload));
            } else {
                let i = pick(&mut rng, captured.len());
                captured[i] = (key, payload);
            }
        }
        if Instant::now() < next {
            continue;
        }
        next += every;
        sent += 1;
        let target = robots[pick(&mut rng, robots.len())];
        let (key, frame) = match rng.next_u32() % 6 {
            0 if !captured.is_empty() => {
                attacks.replayed += 1;
                captured[pick(&mut rng, captured.len())].clone()
            }
            1 if !captured.is_empty() => {
                attacks.redirected += 1;
                let (_, f) = captured[pick(&mut rng, captured.len())].clone();
                (keys.token(target), f)
            }
            2 if !captured.is_empty() => {
                attacks.mutated += 1;
                let (k, mut f) = captured[pick(&mut rng, captured.len())].clone();
                if !f.is_empty() {
                    let at = pick(&mut rng, f.len());
                    f[at] ^= 1 << (rng.next_u32() % 8);
                }
                (k, f)
            }
            3 => {
                attacks.garbage += 1;
                let mut f = vec![0u8; pick(&mut rng, 512) + 1];
                rng.fill_bytes(&mut f);
                let k = [
                    keys.token(target),
                    keys.tick(),
                    keys.epoch(),
                    keys.report(target),
                ];
                (k[pick(&mut rng, k.len())].clone(), f)
            }
            4 => {
                attacks.foreign += 1;
                let frame = forged(&robots, &tasks, target, MissionId([0x5A; 16]), None)?;
                (keys.token(target), frame)
            }
            _ => {
                attacks.forged += 1;
                let frame = forged(&robots, &tasks, target, plan.mission.id, Some(&own_key))?;
                (keys.token(target), frame)
            }
        };
        link.put(&key, frame)?;
    }
    link.close();
    Ok(attacks)
}

/// A token issued to `target` with every task unclaimed, in an envelope of a high epoch.
fn forged(
    robots: &[RobotId],
    tasks: &[TaskId],
    target: RobotId,
    mission: MissionId,
    key: Option<&Key>,
) -> Result<Vec<u8>, NetError> {
    let mut token = MissionToken::new(robots.iter().copied(), tasks.iter().copied())?;
    token.issue(target)?;
    let env = Envelope {
        mission,
        epoch: 1_000,
        seq: 1_000_000,
        sender: Sender::BaseStation,
        token,
        draws: frta_token::wire::Draws::default(),
    };
    Ok(encode(&env, key)?)
}

fn pick(rng: &mut ChaCha8Rng, n: usize) -> usize {
    frta_rng::index_from_bits(rng.next_u64(), n as u64) as usize
}
