//! One node's control channel: what it seals (its own count of control messages, the
//! mission's key) and what it accepts (a well-formed, authentic frame of its mission, taken
//! once: its sequence number above the highest taken on the same key, or within the
//! [`REPLAY_WINDOW`] below it and not taken before, as IPsec's anti-replay window does, so
//! that frames the network reorders are still taken; anything else is refused, with its
//! reason).
//!
//! ```
//! use frta_proto::msg::Message;
//! use frta_proto::channel::{ControlChannel, Refused};
//! use frta_token::wire::MissionId;
//!
//! let mission = MissionId([7; 16]);
//! let mut base = ControlChannel::new(mission, None);
//! let mut robot = ControlChannel::new(mission, None);
//! let frame = base.seal(0, Message::End)?;
//! assert_eq!(robot.open("m/tick", &frame)?.message, Message::End);
//! // The same frame again is a replay.
//! assert_eq!(robot.open("m/tick", &frame), Err(Refused::Replay));
//! // A frame of another mission is refused, and changes nothing.
//! let other = ControlChannel::new(MissionId([8; 16]), None).seal(0, Message::End)?;
//! assert_eq!(robot.open("m/tick", &other), Err(Refused::Mission));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::BTreeMap;

use frta_token::wire::{Key, MissionId, Refusal, WireError};

use crate::msg::{Control, Message};

/// How far below the highest sequence number taken on a key a frame may come and still be
/// taken (once): frames reordered by the network within this many.
pub const REPLAY_WINDOW: u64 = 64;

/// The sequence numbers taken on one key: the highest, and which of the
/// [`REPLAY_WINDOW`] below it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Window {
    top: u64,
    /// Bit `i`: `top - 1 - i` taken.
    below: u64,
}

impl Window {
    fn has(&self, seq: u64) -> bool {
        seq == self.top
            || (seq < self.top
                && (self.top - seq > REPLAY_WINDOW || self.below >> (self.top - seq - 1) & 1 == 1))
    }

    fn take(&mut self, seq: u64) {
        if seq > self.top {
            let shift = seq - self.top;
            self.below = if shift > REPLAY_WINDOW {
                0
            } else {
                // The old top is taken too: it becomes bit `shift - 1`.
                (self.below << shift.min(63) << (shift / 64)) | 1 << (shift - 1)
            };
            self.top = seq;
        } else if seq < self.top {
            self.below |= 1 << (self.top - seq - 1);
        }
    }
}

/// Why a control frame was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// Not a well-formed, authentic control frame.
    Frame(&'static str),
    /// A frame of another mission.
    Mission,
    /// Taken before on its key, or too far below the highest taken there.
    Replay,
}

impl Refused {
    /// The reason as the nodes count it (`mission`, `replay`, or the frame's).
    #[must_use]
    pub fn reason(self) -> &'static str {
        match self {
            Refused::Frame(r) => r,
            Refused::Mission => "mission",
            Refused::Replay => "replay",
        }
    }
}

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "control frame refused: {}", self.reason())
    }
}

impl std::error::Error for Refused {}

/// A node's control channel.
#[derive(Debug, Clone)]
pub struct ControlChannel {
    mission: MissionId,
    key: Option<Key>,
    /// This node's count of control messages sent.
    sent: u64,
    /// The sequence numbers taken per key.
    taken: BTreeMap<String, Window>,
}

impl ControlChannel {
    /// The channel of a node of `mission`, authenticating under `key` when there is one.
    #[must_use]
    pub fn new(mission: MissionId, key: Option<Key>) -> Self {
        ControlChannel {
            mission,
            key,
            sent: 0,
            taken: BTreeMap::new(),
        }
    }

    /// `message` sealed in a frame of this node's `epoch`, with the next sequence number.
    ///
    /// # Errors
    /// [`WireError`] when it cannot be written.
    pub fn seal(&mut self, epoch: u32, message: Message) -> Result<Vec<u8>, WireError> {
        self.sent += 1;
        Control {
            mission: self.mission,
            epoch,
            seq: self.sent,
            message,
        }
        .to_frame(self.key.as_ref())
    }

    /// The control message of `frame`, received on `key`, if it is one to take: its sequence
    /// number is then taken on `key`. A refused frame changes nothing.
    ///
    /// # Errors
    /// [`Refused`] with the reason.
    pub fn open(&mut self, key: &str, frame: &[u8]) -> Result<Control, Refused> {
        let control = Control::from_frame(frame, self.key.as_ref())
            .map_err(|e| Refused::Frame(Refusal::Frame(e).reason()))?;
        if control.mission != self.mission {
            return Err(Refused::Mission);
        }
        match self.taken.get_mut(key) {
            Some(w) if w.has(control.seq) => return Err(Refused::Replay),
            Some(w) => w.take(control.seq),
            None => {
                self.taken.insert(
                    key.to_owned(),
                    Window {
                        top: control.seq,
                        below: 0,
                    },
                );
            }
        }
        Ok(control)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_takes_each_number_once_and_nothing_too_old() {
        let mut w = Window { top: 10, below: 0 };
        for seq in [12, 11, 80, 20, 79] {
            assert!(!w.has(seq), "{seq}");
            w.take(seq);
            assert!(w.has(seq), "{seq}");
        }
        // 12 and 11 were taken, 10 was the first top: all below 80 - 64 = 16 are too old.
        assert!(w.has(15) && w.has(10) && !w.has(17) && w.has(20));
        assert!(w.has(12) && !w.has(78));
        let mut far = Window { top: 1, below: 0 };
        far.take(1_000);
        assert!(far.has(1) && !far.has(999) && far.has(1_000));
        far.take(1_001);
        assert!(far.has(1_000) && !far.has(999));
    }

    #[test]
    fn frames_are_taken_in_order_per_key_and_forgeries_are_refused() {
        let key = Key::for_mission(b"a secret of sixteen bytes", MissionId([1; 16])).expect("key");
        let mut tx = ControlChannel::new(MissionId([1; 16]), Some(key.clone()));
        let mut rx = ControlChannel::new(MissionId([1; 16]), Some(key));
        let (a, b) = (
            tx.seal(0, Message::End).expect("a"),
            tx.seal(3, Message::End).expect("b"),
        );
        // The later one first: the earlier one, reordered, is still taken, once.
        assert_eq!(rx.open("k1", &b).expect("b").epoch, 3);
        assert_eq!(rx.open("k1", &a).expect("a").epoch, 0);
        assert_eq!(rx.open("k1", &a), Err(Refused::Replay));
        assert_eq!(rx.open("k1", &b), Err(Refused::Replay));
        assert!(rx.open("k2", &a).is_ok());
        // Without the key, or with a bit flipped: not authentic.
        let mut plain = ControlChannel::new(MissionId([1; 16]), None);
        let unsigned = plain.seal(0, Message::End).expect("unsigned");
        assert!(matches!(rx.open("k3", &unsigned), Err(Refused::Frame(_))));
        let mut flipped = tx.seal(0, Message::End).expect("c");
        let last = flipped.len() - 1;
        flipped[last] ^= 1;
        assert!(matches!(rx.open("k1", &flipped), Err(Refused::Frame(_))));
        // A refused frame moved nothing: the genuine one is still taken.
        let genuine = tx.seal(0, Message::End).expect("d");
        assert!(rx.open("k1", &genuine).is_ok());
    }
}
