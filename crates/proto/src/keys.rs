//! The mission's zenoh key expressions: one mission per prefix `frta/<mission>/`.

use frta_token::RobotId;
use frta_token::wire::MissionId;

/// The key expressions of one mission.
///
/// | key | who publishes | what |
/// |---|---|---|
/// | `frta/<mission>/token/<robot>` | the sender of a hand-over, or the base station | the token's envelope for `<robot>` |
/// | `frta/<mission>/ack/<robot>` | the receiver | the `(epoch, seq)` it now holds |
/// | `frta/<mission>/alive/<robot>` | each robot, as a liveliness token | presence; its loss means the robot is lost |
/// | `frta/<mission>/epoch` | the base station | the current epoch and the failed set |
/// | `frta/<mission>/tick` | the base station | the lockstep clock, the end of the mission |
/// | `frta/<mission>/tick-done/<robot>` | robots | a lockstep phase done (the visit, the motion) |
/// | `frta/<mission>/report/<robot>` | robots | free-running: completions, position, resource |
///
/// `<mission>` is the mission id in lowercase hexadecimal, `<robot>` the robot's id.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    /// The keys of `mission`.
    #[must_use]
    pub fn new(mission: MissionId) -> Self {
        Keys {
            prefix: format!("frta/{}", hex(&mission.0)),
        }
    }

    /// `frta/<mission>`.
    #[must_use]
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// `frta/<mission>/token/<robot>`.
    #[must_use]
    pub fn token(&self, r: RobotId) -> String {
        format!("{}/token/{}", self.prefix, r.0)
    }

    /// `frta/<mission>/ack/<robot>`.
    #[must_use]
    pub fn ack(&self, r: RobotId) -> String {
        format!("{}/ack/{}", self.prefix, r.0)
    }

    /// `frta/<mission>/alive/<robot>`.
    #[must_use]
    pub fn alive(&self, r: RobotId) -> String {
        format!("{}/alive/{}", self.prefix, r.0)
    }

    /// `frta/<mission>/epoch`.
    #[must_use]
    pub fn epoch(&self) -> String {
        format!("{}/epoch", self.prefix)
    }

    /// `frta/<mission>/tick`.
    #[must_use]
    pub fn tick(&self) -> String {
        format!("{}/tick", self.prefix)
    }

    /// `frta/<mission>/tick-done/<robot>`.
    #[must_use]
    pub fn tick_done(&self, r: RobotId) -> String {
        format!("{}/tick-done/{}", self.prefix, r.0)
    }

    /// `frta/<mission>/report/<robot>`.
    #[must_use]
    pub fn report(&self, r: RobotId) -> String {
        format!("{}/report/{}", self.prefix, r.0)
    }

    /// `frta/<mission>/<kind>/*`: every robot's key of one kind.
    #[must_use]
    pub fn all(&self, kind: Kind) -> String {
        format!("{}/{}/*", self.prefix, kind.as_str())
    }

    /// What a key of this mission is: `None` for another mission's key or one this
    /// protocol does not use.
    ///
    /// ```
    /// use frta_proto::keys::{Keys, Kind, Topic};
    /// use frta_token::{RobotId, wire::MissionId};
    ///
    /// let keys = Keys::new(MissionId([1; 16]));
    /// assert_eq!(keys.parse(&keys.ack(RobotId(3))), Some(Topic::Robot(Kind::Ack, RobotId(3))));
    /// assert_eq!(keys.parse(&keys.tick()), Some(Topic::Tick));
    /// assert_eq!(keys.parse("frta/other/ack/3"), None);
    /// ```
    #[must_use]
    pub fn parse(&self, key: &str) -> Option<Topic> {
        let rest = key.strip_prefix(&self.prefix)?.strip_prefix('/')?;
        match rest {
            "epoch" => return Some(Topic::Epoch),
            "tick" => return Some(Topic::Tick),
            _ => {}
        }
        let (kind, id) = rest.split_once('/')?;
        let kind = Kind::ALL.into_iter().find(|k| k.as_str() == kind)?;
        // Only the canonical spelling: "03" or "+3" would be a second key for robot 3.
        let robot: u32 = id.parse().ok()?;
        (robot.to_string() == id).then_some(Topic::Robot(kind, RobotId(robot)))
    }

    /// The robot a key of `kind` is about (`frta/<mission>/<kind>/<robot>`).
    #[must_use]
    pub fn robot_of(&self, kind: Kind, key: &str) -> Option<RobotId> {
        match self.parse(key)? {
            Topic::Robot(k, r) if k == kind => Some(r),
            _ => None,
        }
    }
}

/// The kinds of key that name a robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// `token/<robot>`: the token's envelope for the robot.
    Token,
    /// `ack/<robot>`: the robot's acknowledgement.
    Ack,
    /// `alive/<robot>`: the robot's liveliness.
    Alive,
    /// `tick-done/<robot>`: a lockstep phase done.
    TickDone,
    /// `report/<robot>`: a free-running report.
    Report,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 5] = [
        Kind::Token,
        Kind::Ack,
        Kind::Alive,
        Kind::TickDone,
        Kind::Report,
    ];

    /// Its word in the key.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Token => "token",
            Kind::Ack => "ack",
            Kind::Alive => "alive",
            Kind::TickDone => "tick-done",
            Kind::Report => "report",
        }
    }
}

/// What a key of the mission is ([`Keys::parse`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    /// A key about one robot.
    Robot(Kind, RobotId),
    /// `epoch`.
    Epoch,
    /// `tick`.
    Tick,
}

/// Lowercase hexadecimal.
#[must_use]
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The mission id of its hexadecimal form (32 digits).
#[must_use]
pub fn mission_of_hex(text: &str) -> Option<MissionId> {
    if text.len() != 32 || !text.is_ascii() {
        return None;
    }
    let mut id = [0u8; 16];
    for (i, b) in id.iter_mut().enumerate() {
        *b = u8::from_str_radix(text.get(2 * i..2 * i + 2)?, 16).ok()?;
    }
    Some(MissionId(id))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_name_the_mission_and_the_robot() {
        let m = MissionId([0xab; 16]);
        let k = Keys::new(m);
        assert_eq!(
            k.token(RobotId(3)),
            format!("frta/{}/token/3", "ab".repeat(16))
        );
        assert_eq!(
            k.robot_of(Kind::Token, &k.token(RobotId(3))),
            Some(RobotId(3))
        );
        assert_eq!(k.robot_of(Kind::Ack, &k.token(RobotId(3))), None);
        assert_eq!(k.robot_of(Kind::Token, "frta/other/token/3"), None);
        for r in [0, 7, u32::MAX] {
            let r = RobotId(r);
            for (key, topic) in [
                (k.token(r), Topic::Robot(Kind::Token, r)),
                (k.ack(r), Topic::Robot(Kind::Ack, r)),
                (k.alive(r), Topic::Robot(Kind::Alive, r)),
                (k.tick_done(r), Topic::Robot(Kind::TickDone, r)),
                (k.report(r), Topic::Robot(Kind::Report, r)),
            ] {
                assert_eq!(k.parse(&key), Some(topic), "{key}");
            }
        }
        assert_eq!(k.parse(&k.epoch()), Some(Topic::Epoch));
        for bad in [
            "token/03",
            "token/+3",
            "token/",
            "token/3/4",
            "tok/3",
            "epoch/1",
            "",
        ] {
            assert_eq!(k.parse(&format!("{}/{bad}", k.prefix())), None, "{bad}");
        }
        assert_eq!(mission_of_hex(&hex(&m.0)), Some(m));
        assert_eq!(mission_of_hex("zz"), None);
        assert_eq!(mission_of_hex(&"é".repeat(16)), None);
    }
}
