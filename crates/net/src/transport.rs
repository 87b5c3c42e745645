//! zenoh for the team: sessions in peer mode with scouting off and explicit endpoints,
//! subscriptions and liveliness delivered as [`Event`]s on one channel.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

use frta_token::RobotId;
use serde::{Deserialize, Serialize};
use zenoh::Wait;
use zenoh::qos::CongestionControl;
use zenoh::sample::SampleKind;

use crate::NetError;
use crate::keys::{Keys, Kind};

/// The shortest zenoh lease the team accepts, ms (keep-alives go out four times a lease).
pub const MIN_LEASE_MS: u64 = 100;

/// The longest, ms.
pub const MAX_LEASE_MS: u64 = 600_000;

/// How many sessions one zenoh session (a router above all) accepts: the largest team
/// ([`crate::plan::MAX_TEAM`]) with room for the base station, the stations and observers.
/// zenoh's default, 1 000, refused the thousandth robot of a team through one router.
pub const MAX_SESSIONS: usize = 4_096;

/// How many incoming links may be in their handshake at once (zenoh's default: 100); a
/// router of a large team is connected to by every robot at the start.
pub const ACCEPT_PENDING: usize = 2_048;

/// How long opening a session waits for its `connect` endpoints, ms.
pub const CONNECT_TIMEOUT_MS: u64 = 20_000;

/// Whether this build closes a zenoh TCP link at once: `TCP_LINGER_TIMEOUT=0` in the build's
/// environment (the workspace's `.cargo/config.toml` sets it), which zenoh-link-tcp reads at
/// build time. Without it a link to a peer cut off by a partition blocks one of zenoh's two
/// receive workers in `close(2)` for up to 10 s, and two such links silence the whole process
/// (docs/net.md, "What is and is not guaranteed"). [`Link::open`] warns when it is `false`.
pub const LINGER_OFF: bool = is_zero(option_env!("TCP_LINGER_TIMEOUT"));

const fn is_zero(v: Option<&str>) -> bool {
    match v {
        Some(s) => matches!(s.as_bytes(), [b'0']),
        None => false,
    }
}

/// A session's zenoh mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// A peer: it listens and connects to the peers it is given (the team's full mesh).
    #[default]
    Peer,
    /// A client of a router: everything it sends and hears goes through the router.
    Client,
    /// A router (the hub of a large team).
    Router,
}

impl Mode {
    /// zenoh's name of the mode.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Peer => "peer",
            Mode::Client => "client",
            Mode::Router => "router",
        }
    }
}

/// Where a node listens and whom it connects to, and zenoh settings passed through.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Endpoints {
    /// The session's mode.
    #[serde(default)]
    pub mode: Mode,
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447` (or `tls/...` with the `tls`
    /// feature).
    pub listen: Vec<String>,
    /// Endpoints to connect to.
    pub connect: Vec<String>,
    /// The link lease, ms: a peer silent that long is gone (its liveliness tokens with it).
    pub lease_ms: u64,
    /// A zenoh configuration in JSON5 to start from (TLS certificates, a router to connect
    /// to, ...); the team's settings (mode, scouting, endpoints, lease) are applied over it.
    pub zenoh_json5: Option<String>,
}

/// The zenoh configuration of `e`: its mode (peer unless it says otherwise), multicast and gossip scouting off, the
/// endpoints (with any the given JSON5 names after them), the lease.
///
/// ```
/// use frta_net::transport::{Endpoints, zenoh_config};
/// let e = Endpoints {
///     mode: Default::default(),
///     listen: vec!["tcp/127.0.0.1:7447".into()],
///     connect: vec![],
///     lease_ms: 1_000,
///     zenoh_json5: Some(r#"{ connect: { endpoints: ["tcp/10.0.0.1:7447"] } }"#.into()),
/// };
/// let c = zenoh_config(&e)?;
/// assert_eq!(c.get_json("scouting/multicast/enabled")?, "false");
/// assert_eq!(c.get_json("connect/endpoints")?, r#"["tcp/10.0.0.1:7447"]"#);
/// assert_eq!(c.get_json("transport/link/tx/lease")?, "1000");
/// assert!(zenoh_config(&Endpoints { lease_ms: 5, ..e }).is_err());
/// # Ok::<(), Box<dyn std::error::Error + Send + Sync>>(())
/// ```
///
/// # Errors
/// [`NetError::InvalidParameter`] for a lease out of range; [`NetError::Zenoh`] for a
/// configuration zenoh refuses.
pub fn zenoh_config(e: &Endpoints) -> Result<zenoh::Config, NetError> {
    if !(MIN_LEASE_MS..=MAX_LEASE_MS).contains(&e.lease_ms) {
        return Err(NetError::InvalidParameter {
            name: "lease_ms",
            reason: format!(
                "{} ms is outside {MIN_LEASE_MS}..={MAX_LEASE_MS}",
                e.lease_ms
            ),
        });
    }
    let mut c = match &e.zenoh_json5 {
        Some(text) => zenoh::Config::from_json5(text).map_err(NetError::zenoh)?,
        None => zenoh::Config::default(),
    };
    let json = |v: serde_json::Value| v.to_string();
    // Endpoints the given configuration names (a zenoh router, say) are kept, after ours.
    let merged = |key: &str, ours: &[String]| -> Vec<String> {
        let mut all = ours.to_vec();
        let theirs: Vec<String> = c
            .get_json(key)
            .ok()
            .and_then(|text| serde_json::from_str::<Vec<String>>(&text).ok())
            .unwrap_or_default();
        for t in theirs {
            if !all.contains(&t) {
                all.push(t);
            }
        }
        all
    };
    let listen = merged("listen/endpoints", &e.listen);
    let connect = merged("connect/endpoints", &e.connect);
    let settings = [
        ("mode", json(e.mode.as_str().into())),
        ("scouting/multicast/enabled", json(false.into())),
        ("scouting/gossip/enabled", json(false.into())),
        ("listen/endpoints", json(listen.into())),
        ("connect/endpoints", json(connect.into())),
        ("connect/timeout_ms", json(CONNECT_TIMEOUT_MS.into())),
        ("connect/exit_on_failure", json(true.into())),
        ("transport/link/tx/lease", json(e.lease_ms.into())),
        ("transport/link/tx/keep_alive", json(4.into())),
        ("transport/unicast/max_sessions", json(MAX_SESSIONS.into())),
        (
            "transport/unicast/accept_pending",
            json(ACCEPT_PENDING.into()),
        ),
    ];
    for (key, value) in settings {
        c.insert_json5(key, &value).map_err(NetError::zenoh)?;
    }
    Ok(c)
}

/// What arrives at a node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// A publication on a subscribed key.
    Data {
        /// Its key.
        key: String,
        /// Its bytes.
        payload: Vec<u8>,
        /// When it arrived.
        at: Instant,
    },
    /// A robot's liveliness token appeared (`present`) or was lost.
    Alive {
        /// The robot.
        robot: RobotId,
        /// Whether it is there.
        present: bool,
        /// When it was seen.
        at: Instant,
    },
}

/// A node's zenoh session and its inbox.
pub struct Link {
    session: zenoh::Session,
    keys: Keys,
    tx: Sender<Event>,
    rx: Receiver<Event>,
    alive: Option<zenoh::liveliness::LivelinessToken>,
}

impl std::fmt::Debug for Link {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Link")
            .field("prefix", &self.keys.prefix())
            .finish_non_exhaustive()
    }
}

impl Link {
    /// Opens a session with `endpoints` for the mission of `keys`.
    ///
    /// # Errors
    /// As [`zenoh_config`]; [`NetError::Zenoh`] when the session cannot open (an endpoint
    /// taken, a peer not reachable within [`CONNECT_TIMEOUT_MS`]).
    pub fn open(endpoints: &Endpoints, keys: Keys) -> Result<Self, NetError> {
        if !LINGER_OFF {
            // Once per session, in the process's log: the build, not the run, decides it.
            eprintln!(
                "frta-net: built without TCP_LINGER_TIMEOUT=0: a partition can silence this \
                 process (see frta_net::transport::LINGER_OFF)"
            );
        }
        let session = zenoh::open(zenoh_config(endpoints)?)
            .wait()
            .map_err(NetError::zenoh)?;
        let (tx, rx) = channel();
        Ok(Link {
            session,
            keys,
            tx,
            rx,
            alive: None,
        })
    }

    /// The zenoh session (the stations' consensus declares its own queries on it).
    #[must_use]
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// The mission's keys.
    #[must_use]
    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    /// Delivers every publication on `key_expr` to the inbox.
    ///
    /// # Errors
    /// [`NetError::Zenoh`] if zenoh refuses the subscription.
    pub fn subscribe(&self, key_expr: &str) -> Result<(), NetError> {
        let tx = self.tx.clone();
        self.session
            .declare_subscriber(key_expr)
            .callback(move |sample| {
                let _ = tx.send(Event::Data {
                    key: sample.key_expr().as_str().to_owned(),
                    payload: sample.payload().to_bytes().into_owned(),
                    at: Instant::now(),
                });
            })
            .background()
            .wait()
            .map_err(NetError::zenoh)
    }

    /// Delivers the robots' liveliness (the present ones first) to the inbox.
    ///
    /// # Errors
    /// [`NetError::Zenoh`] if zenoh refuses the subscription.
    pub fn watch_alive(&self) -> Result<(), NetError> {
        let tx = self.tx.clone();
        let keys = self.keys.clone();
        self.session
            .liveliness()
            .declare_subscriber(keys.all(Kind::Alive))
            .history(true)
            .callback(move |sample| {
                if let Some(robot) = keys.robot_of(Kind::Alive, sample.key_expr().as_str()) {
                    let _ = tx.send(Event::Alive {
                        robot,
                        present: sample.kind() == SampleKind::Put,
                        at: Instant::now(),
                    });
                }
            })
            .background()
            .wait()
            .map_err(NetError::zenoh)
    }

    /// The robots whose liveliness tokens are there now (a query, answered within
    /// `timeout`): what a station that takes the lead reconciles its machine with.
    ///
    /// # Errors
    /// [`NetError::Zenoh`] if zenoh refuses the query.
    pub fn alive_now(
        &self,
        timeout: Duration,
    ) -> Result<std::collections::BTreeSet<RobotId>, NetError> {
        let replies = self
            .session
            .liveliness()
            .get(self.keys.all(Kind::Alive))
            .timeout(timeout)
            .wait()
            .map_err(NetError::zenoh)?;
        let mut present = std::collections::BTreeSet::new();
        while let Ok(reply) = replies.recv() {
            if let Ok(sample) = reply.result()
                && let Some(r) = self.keys.robot_of(Kind::Alive, sample.key_expr().as_str())
            {
                present.insert(r);
            }
        }
        Ok(present)
    }

    /// Announces robot `r` with a liveliness token, held as long as this link.
    ///
    /// # Errors
    /// [`NetError::Zenoh`] if zenoh refuses the token.
    pub fn announce(&mut self, r: RobotId) -> Result<(), NetError> {
        let token = self
            .session
            .liveliness()
            .declare_token(self.keys.alive(r))
            .wait()
            .map_err(NetError::zenoh)?;
        self.alive = Some(token);
        Ok(())
    }

    /// Publishes `payload` on `key`, reliably (blocking on congestion rather than dropping)
    /// and without batching.
    ///
    /// # Errors
    /// [`NetError::Zenoh`] if zenoh cannot send.
    pub fn put(&self, key: &str, payload: Vec<u8>) -> Result<(), NetError> {
        self.session
            .put(key, payload)
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(NetError::zenoh)
    }

    /// The next event, waiting at most `timeout`.
    #[must_use]
    pub fn recv_timeout(&self, timeout: Duration) -> Option<Event> {
        // A timeout and a closed channel (the session gone) both mean: nothing came.
        self.rx.recv_timeout(timeout).ok()
    }

    /// Closes the session (its liveliness token goes with it).
    pub fn close(self) {
        drop(self.alive);
        let _ = self.session.close().wait();
    }
}

/// Runs a zenoh router on `endpoints` (the hub of a large team) for at most `bound`, or
/// until the process is killed (the launcher reaps it when the mission is over).
///
/// # Errors
/// As [`zenoh_config`]; [`NetError::Zenoh`] when it cannot open.
pub fn run_router(endpoints: &Endpoints, bound: Duration) -> Result<(), NetError> {
    let session = zenoh::open(zenoh_config(endpoints)?)
        .wait()
        .map_err(NetError::zenoh)?;
    std::thread::sleep(bound);
    session.close().wait().map_err(NetError::zenoh)
}

/// `count` distinct free TCP ports on 127.0.0.1 (held open together while chosen).
///
/// # Errors
/// [`NetError::Io`] if no port can be bound.
pub fn free_ports(count: usize) -> Result<Vec<u16>, NetError> {
    let listeners: Vec<std::net::TcpListener> = (0..count)
        .map(|_| {
            std::net::TcpListener::bind("127.0.0.1:0")
                .map_err(|e| NetError::io("binding a port", e))
        })
        .collect::<Result<_, _>>()?;
    listeners
        .iter()
        .map(|l| {
            l.local_addr()
                .map(|a| a.port())
                .map_err(|e| NetError::io("reading a port", e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    /// The workspace's `.cargo/config.toml` must keep zenoh's TCP links from lingering on
    /// close: without it a real partition silences the base station's side as well.
    #[test]
    fn the_workspace_builds_zenoh_links_without_linger() {
        let linger_off = std::hint::black_box(super::LINGER_OFF);
        assert!(linger_off, "TCP_LINGER_TIMEOUT=0 missing from the build");
        assert!(!super::is_zero(Some("10")) && !super::is_zero(None) && super::is_zero(Some("0")));
    }
}
