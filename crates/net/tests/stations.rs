//! Three stations' Raft over zenoh on loopback, in one process: one leads, what it commits
//! every station applies; when the leader goes another takes over in a higher term with the
//! same state; a follower cannot commit, and neither can a station left alone (no majority).
//! Every wait is bounded.

use std::time::{Duration, Instant};

use frta_net::consensus::Replica;
use frta_net::transport::{Endpoints, Mode, free_ports, zenoh_config};
use frta_token::wire::{Key, MissionId};
use zenoh::Wait;

/// How long an election may take before the test gives up, ms.
const ELECTION_BOUND_MS: u64 = 10_000;

const COMMIT: Duration = Duration::from_secs(5);

fn sessions(n: usize) -> Vec<zenoh::Session> {
    let ports = free_ports(n).expect("ports");
    let at = |p: u16| format!("tcp/127.0.0.1:{p}");
    (0..n)
        .map(|i| {
            let e = Endpoints {
                mode: Mode::Peer,
                listen: vec![at(ports[i])],
                connect: ports[..i].iter().map(|&p| at(p)).collect(),
                lease_ms: 1_000,
                zenoh_json5: None,
            };
            zenoh::open(zenoh_config(&e).expect("a configuration"))
                .wait()
                .expect("a session")
        })
        .collect()
}

fn leader_of(replicas: &[Option<Replica>], above_term: u64) -> usize {
    let start = Instant::now();
    loop {
        for (i, r) in replicas.iter().enumerate() {
            if let Some(r) = r {
                let l = r.leadership();
                if l.leading && l.term > above_term {
                    return i;
                }
            }
        }
        assert!(
            start.elapsed() < Duration::from_millis(ELECTION_BOUND_MS),
            "no leader elected within {ELECTION_BOUND_MS} ms"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Commits `bytes` through whichever station leads in a term above `above_term`, trying again
/// while the first elections settle (a leader may be deposed at once by a later candidate).
fn commit(replicas: &[Option<Replica>], bytes: &[u8], above_term: u64) -> (usize, u64, u64) {
    let start = Instant::now();
    loop {
        let i = leader_of(replicas, above_term);
        let lead = replicas[i].as_ref().expect("the leader");
        let term = lead.leadership().term;
        match lead.propose(bytes.to_vec(), COMMIT) {
            Ok(at) => return (i, term, at),
            Err(e) => assert!(
                start.elapsed() < Duration::from_millis(ELECTION_BOUND_MS),
                "nothing committed within {ELECTION_BOUND_MS} ms: {e}"
            ),
        }
    }
}

#[test]
fn three_stations_commit_fail_over_and_refuse_without_a_majority() {
    let key = Key::for_mission(b"the stations' test secret", MissionId([7; 16])).expect("a key");
    let prefix = "frta/stations-test";
    let mut links: Vec<Option<zenoh::Session>> = sessions(3).into_iter().map(Some).collect();
    let mut replicas: Vec<Option<Replica>> = links
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let s = s.as_ref().expect("a session");
            Some(Replica::start(s, prefix, Some(key.clone()), k as u64, 3).expect("a replica"))
        })
        .collect();

    // The newest proposal each replica has applied, as its loop takes them.
    let mut newest: Vec<Option<Vec<u8>>> = vec![None; 3];
    let take = |r: &Replica, newest: &mut Option<Vec<u8>>| {
        if let Some((_, p)) = r.take_applied().pop() {
            *newest = Some(p.bytes);
        }
        newest.clone()
    };
    let (first, term, at) = commit(&replicas, b"one", 0);
    for (k, r) in replicas.iter().enumerate() {
        let r = r.as_ref().expect("a replica");
        r.wait_applied(at, COMMIT).expect("applied everywhere");
        assert_eq!(take(r, &mut newest[k]).as_deref(), Some(&b"one"[..]));
    }
    let follower = (first + 1) % 3;
    let refused = replicas[follower]
        .as_ref()
        .expect("a follower")
        .propose(b"not mine".to_vec(), COMMIT);
    assert!(refused.is_err(), "a follower committed");

    // The leader goes: its Raft stops and its session closes.
    replicas[first].take().expect("the leader").shutdown();
    let _ = links[first].take().expect("its session").close().wait();
    let second = leader_of(&replicas, term);
    assert_ne!(second, first);
    let lead = replicas[second].as_ref().expect("the new leader");
    assert_eq!(
        take(lead, &mut newest[second]).as_deref(),
        Some(&b"one"[..]),
        "the state survived"
    );
    let at = lead
        .propose(b"two".to_vec(), COMMIT)
        .expect("committed by two of three");
    for (k, r) in replicas.iter().enumerate() {
        let Some(r) = r else { continue };
        r.wait_applied(at, COMMIT)
            .expect("applied by the survivors");
        assert_eq!(take(r, &mut newest[k]).as_deref(), Some(&b"two"[..]));
    }

    // One station left alone cannot commit anything.
    let other = (0..3)
        .find(|&i| i != first && i != second)
        .expect("the third");
    replicas[other].take().expect("the third").shutdown();
    let _ = links[other].take().expect("its session").close().wait();
    let alone = replicas[second].as_ref().expect("the last station");
    let lonely = alone.propose(b"three".to_vec(), Duration::from_millis(1_500));
    assert!(lonely.is_err(), "a station without a majority committed");
    assert_eq!(
        take(alone, &mut newest[second]).as_deref(),
        Some(&b"two"[..])
    );
}
