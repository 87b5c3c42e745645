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

    /// `frta/<mission>/<what>/*`: every robot's key of one kind.
    #[must_use]
    pub fn all(&self, what: &str) -> String {
        format!("{}/{what}/*", self.prefix)
    }

    /// The robot a key of kind `what` is about: `frta/<mission>/<what>/<robot>`.
    #[must_use]
    pub fn robot_of(&self, what: &str, key: &str) -> Option<RobotId> {
        let rest = key.strip_prefix(&self.prefix)?.strip_prefix('/')?;
        let id = rest.strip_prefix(what)?.strip_prefix('/')?;
        id.parse().ok().map(RobotId)
    }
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
        assert_eq!(k.robot_of("token", &k.token(RobotId(3))), Some(RobotId(3)));
        assert_eq!(k.robot_of("ack", &k.token(RobotId(3))), None);
        assert_eq!(k.robot_of("token", "frta/other/token/3"), None);
        assert_eq!(mission_of_hex(&hex(&m.0)), Some(m));
        assert_eq!(mission_of_hex("zz"), None);
        assert_eq!(mission_of_hex(&"é".repeat(16)), None);
    }
}
