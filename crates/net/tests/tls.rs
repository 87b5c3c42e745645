//! zenoh's TLS transport under the team's configuration (`--features tls`): with mutual TLS,
//! a peer holding a certificate of the team's authority connects, and one holding a
//! certificate of another authority is refused. Loopback only; certificates made here.
#![cfg(feature = "tls")]

#[path = "common/tls.rs"]
mod tls;

use std::path::PathBuf;

use frta_net::transport::{Endpoints, free_ports, zenoh_config};
use zenoh::Wait;

/// How long a refused peer keeps trying before it gives up, ms.
const TRY_MS: u64 = 3_000;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("tls")
}

fn peer(json5: &str, listen: Vec<String>, connect: Vec<String>) -> zenoh::Config {
    let e = Endpoints {
        mode: frta_net::transport::Mode::Peer,
        listen,
        connect,
        lease_ms: 1_000,
        zenoh_json5: Some(json5.to_owned()),
    };
    let mut c = zenoh_config(&e).expect("the team's configuration");
    c.insert_json5("connect/timeout_ms", &TRY_MS.to_string())
        .expect("a timeout");
    c
}

#[test]
fn only_a_peer_of_the_same_authority_connects_over_mutual_tls() {
    let team_ca = tls::authority(&dir(), "team").expect("the team's certificates");
    let other_ca = tls::authority(&dir(), "other").expect("another authority's certificates");
    let team = team_ca.peer();
    // It trusts the team's authority (so it would accept the listener) but presents another
    // authority's certificate: only the listener's check of client certificates refuses it.
    let other = other_ca.json5(&team_ca.ca);
    let port = free_ports(1).expect("a port")[0];
    let at = format!("tls/127.0.0.1:{port}");
    let listener = zenoh::open(peer(&team, vec![at.clone()], vec![]))
        .wait()
        .expect("a TLS listener");
    let member = zenoh::open(peer(&team, vec![], vec![at.clone()])).wait();
    assert!(
        member.is_ok(),
        "a peer of the team's authority was refused: {:?}",
        member.err()
    );
    let stranger = zenoh::open(peer(&other, vec![], vec![at.clone()])).wait();
    assert!(
        stranger.is_err(),
        "a peer with another authority's certificate connected"
    );
    // Without a certificate at all (plain TCP to the TLS port) nothing connects either.
    let plain = zenoh::open(peer("{}", vec![], vec![format!("tcp/127.0.0.1:{port}")])).wait();
    assert!(plain.is_err(), "a plain TCP peer connected to the TLS port");
    drop(member);
    let _ = listener.close().wait();
}
