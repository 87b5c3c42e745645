//! The token on the wire (feature `wire`): a versioned binary envelope for passing the token
//! between processes, authenticated when the mission has a key.
//!
//! A frame is
//!
//! | bytes | field |
//! |---|---|
//! | 2 | magic `FT` |
//! | 2 | [`WIRE_VERSION`], little-endian |
//! | 1 | flags: bit 0 set when a tag follows the body |
//! | 4 | body length, little-endian |
//! | n | body: the [`Envelope`] in postcard (mission id, epoch, hop sequence, sender, token) |
//! | 32 | HMAC-SHA256 of everything before it, with the mission's [`Key`] (when flagged) |
//!
//! [`decode`] checks every part and never panics on any input; [`Acceptor`] adds what one
//! frame cannot tell: the mission, the epoch (a token of an older epoch is refused, so a robot
//! back from a pause cannot fork the mission) and replays (an `(epoch, sequence)` already seen).
//!
//! ```
//! use frta_token::{MissionToken, RobotId, TaskId};
//! use frta_token::wire::{Acceptor, Envelope, Key, MissionId, Refusal, Sender, decode, encode};
//!
//! let mission = MissionId([7; 16]);
//! let key = Key::for_mission(b"a secret of at least 16 bytes", mission)?;
//! let token = MissionToken::new((0..3).map(RobotId), (0..5).map(TaskId))?;
//! let env = Envelope { mission, epoch: 0, seq: 1, sender: Sender::BaseStation, token, draws: Default::default() };
//! let frame = encode(&env, Some(&key))?;
//! assert_eq!(decode(&frame, Some(&key))?, env);
//!
//! let mut robot = Acceptor::new(mission, Some(key));
//! assert!(robot.accept(&frame).is_ok());
//! assert_eq!(robot.accept(&frame), Err(Refusal::Replay)); // the same hop again
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use hmac::{Hmac, Mac};
use rand_core::Rng;
use serde::{Deserialize, Serialize};
use sha2::Sha256;
use thiserror::Error;

pub use crate::Draws;
use crate::{MissionToken, RobotId};

/// The envelope format's version, the frame's bytes 2 and 3.
pub const WIRE_VERSION: u16 = 1;

/// The largest frame [`decode`] reads.
pub const MAX_FRAME_BYTES: usize = 64 << 20;

/// Bytes of the authentication tag.
pub const TAG_BYTES: usize = 32;

/// Bytes of the frame header (magic, version, flags, body length).
pub const HEADER_BYTES: usize = 9;

/// The shortest master secret [`Key::for_mission`] accepts.
pub const MIN_SECRET_BYTES: usize = 16;

const MAGIC: [u8; 2] = *b"FT";
/// The magic of a sealed control message ([`seal`]), so that one is never read as the other.
const CONTROL_MAGIC: [u8; 2] = *b"FC";
const TAGGED: u8 = 1;

type HmacSha256 = Hmac<Sha256>;

/// A mission's id, random per mission (the base station draws it when the mission starts).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct MissionId(pub [u8; 16]);

impl MissionId {
    /// A random id.
    pub fn random(rng: &mut dyn Rng) -> Self {
        let mut id = [0u8; 16];
        rng.fill_bytes(&mut id);
        MissionId(id)
    }
}

/// Who sent a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sender {
    /// The base station (issues and re-issues).
    BaseStation,
    /// A robot (hand-overs).
    Robot(RobotId),
}

/// What travels in a frame.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Envelope {
    /// The mission.
    pub mission: MissionId,
    /// The token's epoch: raised by every re-issue of the base station.
    pub epoch: u32,
    /// The hop's sequence number within the epoch (increasing).
    pub seq: u64,
    /// Who sends it.
    pub sender: Sender,
    /// The token.
    pub token: MissionToken,
    /// The positions of the seeded streams the holder draws from (the token stream for the
    /// next holder, the allocation stream for its allocator), so that a team in lockstep draws
    /// what one simulator would; zero when unused.
    pub draws: Draws,
}

/// A mission's key: HMAC-SHA256 of the mission id under a master secret, so that a frame of
/// one mission never authenticates in another.
#[derive(Clone)]
pub struct Key(HmacSha256);

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Key(..)")
    }
}

impl Key {
    /// The key of `mission` under `secret` (at least [`MIN_SECRET_BYTES`] bytes).
    ///
    /// # Errors
    /// [`WireError::SecretTooShort`].
    pub fn for_mission(secret: &[u8], mission: MissionId) -> Result<Self, WireError> {
        if secret.len() < MIN_SECRET_BYTES {
            return Err(WireError::SecretTooShort {
                got: secret.len(),
                min: MIN_SECRET_BYTES,
            });
        }
        let mut mac =
            HmacSha256::new_from_slice(secret).map_err(|_| WireError::SecretTooShort {
                got: secret.len(),
                min: MIN_SECRET_BYTES,
            })?;
        mac.update(b"frta-mission-key/1");
        mac.update(&mission.0);
        let key = mac.finalize().into_bytes();
        HmacSha256::new_from_slice(&key)
            .map(Key)
            .map_err(|_| WireError::SecretTooShort {
                got: secret.len(),
                min: MIN_SECRET_BYTES,
            })
    }

    /// A fresh MAC under this key.
    fn mac(&self) -> HmacSha256 {
        self.0.clone()
    }
}

/// Why a frame could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum WireError {
    /// Longer than [`MAX_FRAME_BYTES`].
    #[error("frame of {len} bytes: more than {max} (frta_token::wire::MAX_FRAME_BYTES)")]
    TooLarge {
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// Shorter than its header says.
    #[error("frame truncated: {len} bytes, {need} needed")]
    Truncated {
        /// Its length.
        len: usize,
        /// What the header asks for.
        need: usize,
    },
    /// Longer than its header says.
    #[error("frame has {extra} bytes after its end")]
    Trailing {
        /// The extra bytes.
        extra: usize,
    },
    /// Not a frame of this format.
    #[error("not an frta frame (bad magic)")]
    Magic,
    /// Another version of the format.
    #[error("frame version {got}, expected {expected}")]
    Version {
        /// The frame's.
        got: u16,
        /// This crate's.
        expected: u16,
    },
    /// Unknown flag bits.
    #[error("unknown frame flags {0:#04x}")]
    Flags(u8),
    /// A key was given and the frame carries no tag.
    #[error("the frame is not authenticated and the mission has a key")]
    MissingTag,
    /// The frame carries a tag and no key was given.
    #[error("the frame is authenticated and no key was given")]
    UnexpectedTag,
    /// The tag does not match: another key, another mission, or altered bytes.
    #[error("authentication failed")]
    Tag,
    /// The body is not a valid envelope (or its token breaks the token's invariants).
    #[error("bad envelope: {0}")]
    Body(String),
    /// A master secret too short for a key.
    #[error("the secret has {got} bytes, at least {min} are needed")]
    SecretTooShort {
        /// Its length.
        got: usize,
        /// The least.
        min: usize,
    },
}

/// The frame of `env`, tagged with `key` if given.
///
/// # Errors
/// [`WireError::Body`] if serialising fails, [`WireError::TooLarge`] past the limit.
pub fn encode(env: &Envelope, key: Option<&Key>) -> Result<Vec<u8>, WireError> {
    frame_of(MAGIC, env, key)
}

/// A control message (anything serde can write: a tick, an acknowledgement, a report) in a
/// frame of its own kind (magic `FC`), authenticated as [`encode`]'s when `key` is given.
///
/// # Errors
/// As [`encode`].
pub fn seal<T: Serialize>(value: &T, key: Option<&Key>) -> Result<Vec<u8>, WireError> {
    frame_of(CONTROL_MAGIC, value, key)
}

/// Reads a frame [`seal`] wrote, checking it as [`decode`] does.
///
/// # Errors
/// As [`decode`].
pub fn open<T: serde::de::DeserializeOwned>(
    frame: &[u8],
    key: Option<&Key>,
) -> Result<T, WireError> {
    body_of(CONTROL_MAGIC, frame, key)
}

/// The size in bytes of the frame [`seal`] would write for `value` (`tagged`: with the
/// authentication tag a mission's key adds), without writing it: the measure of a message's
/// size on the wire (the simulator counts its messages' bytes with it).
///
/// ```
/// use frta_token::wire::{Key, MissionId, frame_len, seal};
/// let key = Key::for_mission(b"a secret of at least 16 bytes", MissionId([1; 16]))?;
/// let bid = (3u32, 17u32, 0.75f64);
/// assert_eq!(frame_len(&bid, true)?, seal(&bid, Some(&key))?.len());
/// assert_eq!(frame_len(&bid, false)?, seal(&bid, None)?.len());
/// # Ok::<(), frta_token::wire::WireError>(())
/// ```
///
/// # Errors
/// [`WireError::Body`] if serialising fails, [`WireError::TooLarge`] past the limit.
pub fn frame_len<T: Serialize + ?Sized>(value: &T, tagged: bool) -> Result<usize, WireError> {
    let body = postcard::to_extend(value, Counter(0))
        .map_err(|e| WireError::Body(e.to_string()))?
        .0;
    let total = HEADER_BYTES + body + if tagged { TAG_BYTES } else { 0 };
    if total > MAX_FRAME_BYTES {
        return Err(WireError::TooLarge {
            len: total,
            max: MAX_FRAME_BYTES,
        });
    }
    Ok(total)
}

/// The size of the frame of a hop of `token` ([`encode`] of an [`Envelope`] with these
/// fields), without copying the token or writing the frame.
///
/// # Errors
/// As [`frame_len`].
pub fn token_frame_len(
    mission: MissionId,
    (epoch, seq): (u32, u64),
    sender: Sender,
    token: &MissionToken,
    draws: Draws,
    tagged: bool,
) -> Result<usize, WireError> {
    /// [`Envelope`]'s fields in its order, the token borrowed: the same postcard bytes.
    #[derive(Serialize)]
    struct Borrowed<'a> {
        mission: MissionId,
        epoch: u32,
        seq: u64,
        sender: Sender,
        token: &'a MissionToken,
        draws: Draws,
    }
    frame_len(
        &Borrowed {
            mission,
            epoch,
            seq,
            sender,
            token,
            draws,
        },
        tagged,
    )
}

/// Counts the bytes postcard writes.
struct Counter(usize);

impl Extend<u8> for Counter {
    fn extend<I: IntoIterator<Item = u8>>(&mut self, iter: I) {
        self.0 += iter.into_iter().count();
    }
}

fn frame_of<T: Serialize>(
    magic: [u8; 2],
    value: &T,
    key: Option<&Key>,
) -> Result<Vec<u8>, WireError> {
    let body = postcard::to_allocvec(value).map_err(|e| WireError::Body(e.to_string()))?;
    let total = HEADER_BYTES + body.len() + if key.is_some() { TAG_BYTES } else { 0 };
    if total > MAX_FRAME_BYTES {
        return Err(WireError::TooLarge {
            len: total,
            max: MAX_FRAME_BYTES,
        });
    }
    let mut frame = Vec::with_capacity(total);
    frame.extend_from_slice(&magic);
    frame.extend_from_slice(&WIRE_VERSION.to_le_bytes());
    frame.push(if key.is_some() { TAGGED } else { 0 });
    frame.extend_from_slice(&(body.len() as u32).to_le_bytes());
    frame.extend_from_slice(&body);
    if let Some(k) = key {
        let mut mac = k.mac();
        mac.update(&frame);
        frame.extend_from_slice(&mac.finalize().into_bytes());
    }
    Ok(frame)
}

/// The envelope in `frame`, its tag checked with `key` (a frame is tagged exactly when the
/// mission has a key).
///
/// # Errors
/// A [`WireError`] naming what is wrong; never panics, whatever the bytes.
pub fn decode(frame: &[u8], key: Option<&Key>) -> Result<Envelope, WireError> {
    body_of(MAGIC, frame, key)
}

fn body_of<T: serde::de::DeserializeOwned>(
    magic: [u8; 2],
    frame: &[u8],
    key: Option<&Key>,
) -> Result<T, WireError> {
    if frame.len() > MAX_FRAME_BYTES {
        return Err(WireError::TooLarge {
            len: frame.len(),
            max: MAX_FRAME_BYTES,
        });
    }
    let Some(header) = frame.get(..HEADER_BYTES) else {
        return Err(WireError::Truncated {
            len: frame.len(),
            need: HEADER_BYTES,
        });
    };
    if header[..2] != magic {
        return Err(WireError::Magic);
    }
    let version = u16::from_le_bytes([header[2], header[3]]);
    if version != WIRE_VERSION {
        return Err(WireError::Version {
            got: version,
            expected: WIRE_VERSION,
        });
    }
    let flags = header[4];
    if flags & !TAGGED != 0 {
        return Err(WireError::Flags(flags));
    }
    let tagged = flags & TAGGED != 0;
    match (tagged, key) {
        (false, Some(_)) => return Err(WireError::MissingTag),
        (true, None) => return Err(WireError::UnexpectedTag),
        _ => {}
    }
    let body_len = u32::from_le_bytes([header[5], header[6], header[7], header[8]]) as usize;
    let need = HEADER_BYTES
        .saturating_add(body_len)
        .saturating_add(if tagged { TAG_BYTES } else { 0 });
    if frame.len() < need {
        return Err(WireError::Truncated {
            len: frame.len(),
            need,
        });
    }
    if frame.len() > need {
        return Err(WireError::Trailing {
            extra: frame.len() - need,
        });
    }
    let signed = HEADER_BYTES + body_len;
    if let Some(k) = key {
        let mut mac = k.mac();
        mac.update(&frame[..signed]);
        mac.verify_slice(&frame[signed..])
            .map_err(|_| WireError::Tag)?;
    }
    let (env, rest) = postcard::take_from_bytes::<T>(&frame[HEADER_BYTES..signed])
        .map_err(|e| WireError::Body(e.to_string()))?;
    if !rest.is_empty() {
        return Err(WireError::Body(format!(
            "{} bytes after the envelope",
            rest.len()
        )));
    }
    Ok(env)
}

/// Why an [`Acceptor`] refused a frame.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum Refusal {
    /// The frame could not be read (or did not authenticate).
    #[error("{0}")]
    Frame(WireError),
    /// A frame of another mission.
    #[error("a frame of another mission")]
    Mission,
    /// A token of an epoch older than the current one.
    #[error("epoch {got} is older than the current {current}")]
    StaleEpoch {
        /// The frame's.
        got: u32,
        /// The receiver's.
        current: u32,
    },
    /// An `(epoch, sequence)` already accepted, or older in the same epoch.
    #[error("a replayed frame")]
    Replay,
}

impl Refusal {
    /// A short name for counts: `frame`, `tag`, `version`, `mission`, `epoch`, `replay`.
    #[must_use]
    pub fn reason(&self) -> &'static str {
        match self {
            Refusal::Frame(WireError::Tag | WireError::MissingTag | WireError::UnexpectedTag) => {
                "tag"
            }
            Refusal::Frame(WireError::Version { .. }) => "version",
            Refusal::Frame(_) => "frame",
            Refusal::Mission => "mission",
            Refusal::StaleEpoch { .. } => "epoch",
            Refusal::Replay => "replay",
        }
    }
}

/// A receiver's gate: accepts only frames of its mission, with its key, of the current epoch
/// or a newer one, each `(epoch, sequence)` once and in increasing order.
#[derive(Debug, Clone)]
pub struct Acceptor {
    mission: MissionId,
    key: Option<Key>,
    epoch: u32,
    last_seq: Option<u64>,
}

impl Acceptor {
    /// A gate for `mission`, checking tags with `key` if given.
    #[must_use]
    pub fn new(mission: MissionId, key: Option<Key>) -> Self {
        Acceptor {
            mission,
            key,
            epoch: 0,
            last_seq: None,
        }
    }

    /// The current epoch.
    #[must_use]
    pub fn epoch(&self) -> u32 {
        self.epoch
    }

    /// Moves to `epoch` (a re-issue heard of by other means); never back.
    pub fn raise_epoch(&mut self, epoch: u32) {
        if epoch > self.epoch {
            self.epoch = epoch;
            self.last_seq = None;
        }
    }

    /// The envelope of `frame` if it passes ([`decode`] with the gate's key, then
    /// [`check`](Self::check)), which then becomes the latest seen.
    ///
    /// # Errors
    /// The [`Refusal`]; nothing changes then.
    pub fn accept(&mut self, frame: &[u8]) -> Result<Envelope, Refusal> {
        let env = decode(frame, self.key.as_ref()).map_err(Refusal::Frame)?;
        self.check(&env)?;
        Ok(env)
    }

    /// Whether an envelope already decoded passes: of the gate's mission, of no older
    /// epoch, newer than the latest seen in its epoch; it then becomes the latest seen. For
    /// a receiver that has decoded the frame itself (with this gate's key: the tag is
    /// [`decode`]'s to check, not this method's), so that a frame is decoded and its tag
    /// checked once.
    ///
    /// # Errors
    /// The [`Refusal`]; nothing changes then.
    pub fn check(&mut self, env: &Envelope) -> Result<(), Refusal> {
        if env.mission != self.mission {
            return Err(Refusal::Mission);
        }
        if env.epoch < self.epoch {
            return Err(Refusal::StaleEpoch {
                got: env.epoch,
                current: self.epoch,
            });
        }
        if env.epoch == self.epoch && self.last_seq.is_some_and(|s| env.seq <= s) {
            return Err(Refusal::Replay);
        }
        self.epoch = env.epoch;
        self.last_seq = Some(env.seq);
        Ok(())
    }
}
