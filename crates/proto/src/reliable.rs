//! Send until acknowledged: one frame outstanding to one receiver, resent each time the
//! acknowledgement timeout passes, done when the receiver acknowledges its sequence number.
//! Time is an input (`now`), never read here: the machines pass their `Duration`s, a test
//! any clock of its own.
//!
//! ```
//! use std::time::Duration;
//! use frta_proto::reliable::Outstanding;
//! use frta_token::RobotId;
//!
//! let ms = Duration::from_millis;
//! let mut out = Outstanding::new(RobotId(3), 7, vec![1, 2, 3], ms(0));
//! assert!(out.due(ms(150), ms(200)).is_none());
//! let (to, frame) = out.due(ms(200), ms(200)).expect("due");
//! assert_eq!((to, frame), (RobotId(3), &[1, 2, 3][..]));
//! out.resent(ms(200));
//! assert!(out.due(ms(300), ms(200)).is_none()); // the timeout counts from the resend
//! assert!(!out.acknowledged_by(RobotId(3), 6) && out.acknowledged_by(RobotId(3), 7));
//! assert_eq!(out.waited(ms(250)), ms(250));
//! // A newer envelope on the wire: the resends stop.
//! assert!(!out.superseded_by(7) && out.superseded_by(8));
//! ```

use std::ops::{Add, Sub};
use std::time::Duration;

use frta_token::RobotId;

/// A frame outstanding to one receiver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outstanding<T> {
    to: RobotId,
    seq: u64,
    frame: Vec<u8>,
    first: T,
    last: T,
}

impl<T> Outstanding<T>
where
    T: Copy + PartialOrd + Add<Duration, Output = T> + Sub<T, Output = Duration>,
{
    /// `frame`, of sequence number `seq`, sent to `to` at `now`.
    #[must_use]
    pub fn new(to: RobotId, seq: u64, frame: Vec<u8>, now: T) -> Self {
        Outstanding {
            to,
            seq,
            frame,
            first: now,
            last: now,
        }
    }

    /// The receiver and the frame, when a resend is due at `now` (`timeout` since the last
    /// send).
    #[must_use]
    pub fn due(&self, now: T, timeout: Duration) -> Option<(RobotId, &[u8])> {
        (now >= self.last + timeout).then_some((self.to, self.frame.as_slice()))
    }

    /// The frame was sent again at `now`.
    pub fn resent(&mut self, now: T) {
        self.last = now;
    }

    /// Whether `robot`'s acknowledgement of `seq` is this frame's.
    #[must_use]
    pub fn acknowledged_by(&self, robot: RobotId, seq: u64) -> bool {
        self.to == robot && self.seq == seq
    }

    /// Whether an envelope of sequence number `seq`, seen on the wire, is newer than this
    /// frame: the token has moved on past it (its receiver holds something newer, or another
    /// robot does), so resending it could only be refused as a replay.
    #[must_use]
    pub fn superseded_by(&self, seq: u64) -> bool {
        seq > self.seq
    }

    /// How long since the first send, at `now` (the hop's latency when `now` is the
    /// acknowledgement's arrival).
    #[must_use]
    pub fn waited(&self, now: T) -> Duration {
        if now > self.first {
            now - self.first
        } else {
            Duration::ZERO
        }
    }

    /// The receiver.
    #[must_use]
    pub fn to(&self) -> RobotId {
        self.to
    }

    /// The sequence number.
    #[must_use]
    pub fn seq(&self) -> u64 {
        self.seq
    }

    /// The frame.
    #[must_use]
    pub fn frame(&self) -> &[u8] {
        &self.frame
    }
}
