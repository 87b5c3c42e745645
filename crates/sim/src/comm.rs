//! The radio between robots and the base station: range, loss with acknowledgements and
//! retries, latency, and how many hand-overs fit in a tick. The default is the paper's world:
//! every hand-over arrives, at any distance, at once, one per tick.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::SimError;

/// The most hand-overs a tick may allow.
pub const MAX_HOPS_PER_TICK: u32 = 1_000_000;

/// The longest acknowledgement timeout or hop latency, in ticks.
pub const MAX_COMM_TICKS: u32 = 1_000_000;

/// The most robots a relayed hand-over of the token may pass through
/// ([`Comm::relay_hops`]).
pub const MAX_RELAY_HOPS: u32 = 16;

/// The communication model of a run (spec §1 assumes a perfect one: this default).
///
/// * A hand-over reaches only unvisited robots within `range` of the holder, and an issue by
///   the base station (at the world's centre) only robots within `base_range` of it. When no
///   unvisited robot is in range, the holder keeps the token and waits: the tick counts as
///   stalled, and it tries again next tick (robots move). A re-issue after the holder failed
///   goes to an unvisited robot within `base_range` if there is one, else to any (the base
///   station's emergency channel: the mission must not be lost).
/// * Each transmission is lost with probability `loss` (the run's own communication stream).
///   A sender that gets no acknowledgement within `ack_timeout` ticks sends again; a receiver
///   that gets a copy it already has (its acknowledgement was lost) acknowledges again and
///   keeps one token. After `max_attempts` sends without delivery the receiver is skipped for
///   the round (not marked failed) and the holder chooses another.
/// * A hop takes `latency` ticks, during which nobody can use the token (in flight).
/// * Up to `hops_per_tick` hand-overs (with their visits) fit in one tick.
/// * With `relay_hops` above 0, a holder that reaches no unvisited robot hands the token on
///   through robots in range, hop by hop (at most `relay_hops` transmissions a hand-over),
///   to an unvisited robot it reaches that way; each hop is one send with its own
///   acknowledgements and retries.
///
/// **One rule of time for every protocol**: a message sent to one receiver that needs `k`
/// sends to arrive reaches it `(k - 1) * ack_timeout + latency` ticks after the first send
/// (the delay of every send this `Comm` makes), and its receiver acts on it only then, whether it carries the
/// token or a market protocol's bid, award or report ([`crate::market`]).
///
/// Every transmission counts as a message, retransmissions included; retransmissions are also
/// reported apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comm {
    /// Hand-over range in pixels (`None`: unlimited).
    #[serde(default)]
    pub range: Option<f64>,
    /// The base station's range in pixels, from the world's centre (`None`: unlimited).
    #[serde(default)]
    pub base_range: Option<f64>,
    /// Probability that a transmission is lost, in `[0, 1)`.
    #[serde(default)]
    pub loss: f64,
    /// Ticks a sender waits for an acknowledgement before sending again (at least 1 with loss).
    #[serde(default = "default_ack_timeout")]
    pub ack_timeout: u32,
    /// Sends to one receiver before it is skipped for the round (at least 1).
    #[serde(default = "default_max_attempts")]
    pub max_attempts: u32,
    /// Ticks a hop takes.
    #[serde(default)]
    pub latency: u32,
    /// Hand-overs allowed in one tick (the paper: 1).
    #[serde(default = "default_hops")]
    pub hops_per_tick: u32,
    /// Robots a hand-over of the token may be relayed through when no unvisited robot is in
    /// range (0, the default: none; at most [`MAX_RELAY_HOPS`]).
    #[serde(default)]
    pub relay_hops: u32,
}

fn default_ack_timeout() -> u32 {
    2
}

fn default_max_attempts() -> u32 {
    3
}

fn default_hops() -> u32 {
    1
}

impl Default for Comm {
    fn default() -> Self {
        Comm {
            range: None,
            base_range: None,
            loss: 0.0,
            ack_timeout: default_ack_timeout(),
            max_attempts: default_max_attempts(),
            latency: 0,
            hops_per_tick: default_hops(),
            relay_hops: 0,
        }
    }
}

/// What sending the token once came to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Sent {
    /// Ticks after the first send at which the receiver holds the token; `None`: never
    /// delivered within `max_attempts` (the receiver is skipped).
    pub(crate) delay: Option<u32>,
    /// Ticks the sender spent before giving up (when never delivered).
    pub(crate) gave_up_after: u32,
    /// Transmissions beyond the one a perfect radio would need.
    pub(crate) extra: u64,
    /// Retransmissions (sends after the first).
    pub(crate) retransmissions: u64,
}

impl Comm {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the field: a range negative or not finite, loss
    /// outside `[0, 1)`, a zero `ack_timeout` with loss, zero `max_attempts` or
    /// `hops_per_tick`, values past [`MAX_HOPS_PER_TICK`] or [`MAX_COMM_TICKS`].
    pub fn validate(&self) -> Result<(), SimError> {
        let bad =
            |name: &'static str, reason: String| Err(SimError::InvalidParameter { name, reason });
        for (name, r) in [
            ("comm.range", self.range),
            ("comm.base_range", self.base_range),
        ] {
            if let Some(r) = r
                && !(r.is_finite() && r >= 0.0)
            {
                return bad(name, format!("must be finite and >= 0, got {r}"));
            }
        }
        if !(self.loss.is_finite() && (0.0..1.0).contains(&self.loss)) {
            return bad("comm.loss", format!("must be in [0, 1), got {}", self.loss));
        }
        if self.loss > 0.0 && self.ack_timeout == 0 {
            return bad(
                "comm.ack_timeout",
                "must be at least 1 when transmissions can be lost".into(),
            );
        }
        if self.max_attempts == 0 {
            return bad("comm.max_attempts", "must be at least 1".into());
        }
        if !(1..=MAX_HOPS_PER_TICK).contains(&self.hops_per_tick) {
            return bad(
                "comm.hops_per_tick",
                format!(
                    "must be from 1 to {MAX_HOPS_PER_TICK}, got {}",
                    self.hops_per_tick
                ),
            );
        }
        if self.relay_hops > MAX_RELAY_HOPS {
            return bad(
                "comm.relay_hops",
                format!("must be at most {MAX_RELAY_HOPS}, got {}", self.relay_hops),
            );
        }
        for (name, v) in [
            ("comm.ack_timeout", self.ack_timeout),
            ("comm.latency", self.latency),
            ("comm.max_attempts", self.max_attempts),
        ] {
            if v > MAX_COMM_TICKS {
                return bad(name, format!("must be at most {MAX_COMM_TICKS}, got {v}"));
            }
        }
        Ok(())
    }

    /// Whether hand-overs go as in the paper (any unvisited robot, delivered at once).
    pub(crate) fn is_perfect(&self) -> bool {
        self.unlimited() && self.loss == 0.0 && self.latency == 0
    }

    /// Whether receivers are chosen as in the paper (any unvisited robot).
    pub(crate) fn unlimited(&self) -> bool {
        self.range.is_none() && self.base_range.is_none()
    }

    /// Sends a message (the token, or a market protocol's) once to a chosen receiver: attempts until delivered and acknowledged,
    /// or `max_attempts` without delivery. Draws from `rng` only when transmissions can be
    /// lost, so a perfect radio consumes nothing.
    pub(crate) fn send(&self, rng: &mut ChaCha8Rng) -> Sent {
        let mut s = Sent {
            delay: None,
            gave_up_after: 0,
            extra: 0,
            retransmissions: 0,
        };
        let lost = |rng: &mut ChaCha8Rng| self.loss > 0.0 && frta_rng::uniform01(rng) < self.loss;
        for attempt in 1..=self.max_attempts {
            if attempt > 1 {
                s.extra += 1;
                s.retransmissions += 1;
            }
            if lost(rng) {
                continue;
            }
            s.delay = Some((attempt - 1) * self.ack_timeout + self.latency);
            // The acknowledgement may be lost too: the sender sends again, the receiver
            // drops the copy and acknowledges again.
            for _ in attempt..self.max_attempts {
                if !lost(rng) {
                    break;
                }
                s.extra += 1;
                s.retransmissions += 1;
            }
            return s;
        }
        s.gave_up_after = self.max_attempts * self.ack_timeout.max(1);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::SeedableRng;

    #[test]
    fn a_perfect_radio_draws_nothing_and_delivers_at_once() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let before = rng.clone();
        let s = Comm::default().send(&mut rng);
        assert_eq!(s.delay, Some(0));
        assert_eq!((s.extra, s.retransmissions), (0, 0));
        assert_eq!(rng, before, "no draw");
    }

    #[test]
    fn lossy_sends_retry_and_give_up() {
        let c = Comm {
            loss: 0.5,
            latency: 3,
            ..Comm::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut delivered, mut skipped) = (0, 0);
        for _ in 0..2000 {
            let s = c.send(&mut rng);
            match s.delay {
                Some(d) => {
                    delivered += 1;
                    assert!(d >= 3 && (d - 3) % c.ack_timeout == 0);
                }
                None => {
                    skipped += 1;
                    assert_eq!(s.gave_up_after, 6);
                    assert_eq!(s.retransmissions, 2);
                }
            }
        }
        // P(never delivered in 3) = 1/8.
        assert!(
            (150..350).contains(&skipped),
            "{skipped} skipped, {delivered} delivered"
        );
    }

    #[test]
    fn bad_fields_are_named() {
        let e = |c: Comm| c.validate().expect_err("invalid").to_string();
        assert!(
            e(Comm {
                loss: 1.0,
                ..Comm::default()
            })
            .contains("comm.loss")
        );
        assert!(
            e(Comm {
                range: Some(f64::NAN),
                ..Comm::default()
            })
            .contains("comm.range")
        );
        assert!(
            e(Comm {
                range: Some(-1.0),
                ..Comm::default()
            })
            .contains("comm.range")
        );
        assert!(
            e(Comm {
                loss: 0.1,
                ack_timeout: 0,
                ..Comm::default()
            })
            .contains("comm.ack_timeout")
        );
        assert!(
            e(Comm {
                hops_per_tick: 0,
                ..Comm::default()
            })
            .contains("comm.hops_per_tick")
        );
        assert!(
            e(Comm {
                max_attempts: 0,
                ..Comm::default()
            })
            .contains("comm.max_attempts")
        );
        Comm::default().validate().expect("the paper's radio");
    }
}
