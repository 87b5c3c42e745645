//! The token's wire envelope (feature `wire`): binary round trips over random tokens, with and
//! without a key; random and mutated frames never panic and are refused; the acceptor refuses
//! other missions, older epochs, replays and wrong keys; the sizes the docs state.
#![cfg(feature = "wire")]

use frta_token::wire::{
    Acceptor, Envelope, HEADER_BYTES, Key, MissionId, Refusal, Sender, TAG_BYTES, WireError,
    decode, encode,
};
use frta_token::{MissionToken, RobotId};
use proptest::prelude::*;

mod common;
use common::history;

fn envelope(token: MissionToken, epoch: u32, seq: u64) -> Envelope {
    Envelope {
        mission: MissionId([3; 16]),
        epoch,
        seq,
        sender: if seq.is_multiple_of(2) {
            Sender::BaseStation
        } else {
            Sender::Robot(RobotId(seq as u32))
        },
        token,
        draws: Default::default(),
    }
}

fn key() -> Key {
    Key::for_mission(b"sixteen or more bytes", MissionId([3; 16])).expect("long enough")
}

proptest! {
    #[test]
    fn envelopes_round_trip(
        robots in 1u32..30,
        tasks in 0u32..60,
        steps in proptest::collection::vec((any::<u8>(), any::<u32>()), 0..120),
        seed in any::<u64>(),
        epoch in any::<u32>(),
        seq in any::<u64>(),
        keyed in any::<bool>(),
    ) {
        let token = history(robots, tasks, &steps, seed);
        // The token alone in postcard (the serde form used to fail to read back).
        let bytes = postcard::to_allocvec(&token).expect("serialises");
        let back: MissionToken = postcard::from_bytes(&bytes).expect("reads back");
        prop_assert_eq!(&back, &token);
        let env = envelope(token, epoch, seq);
        let k = keyed.then(key);
        let frame = encode(&env, k.as_ref()).expect("encodes");
        prop_assert_eq!(decode(&frame, k.as_ref()).expect("decodes"), env);
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400), keyed in any::<bool>()) {
        let k = keyed.then(key);
        prop_assert!(decode(&bytes, k.as_ref()).is_err());
    }

    #[test]
    fn mutated_frames_are_refused(
        steps in proptest::collection::vec((any::<u8>(), any::<u32>()), 0..60),
        at in any::<prop::sample::Index>(),
        bit in 0u8..8,
        cut in any::<prop::sample::Index>(),
        extra in proptest::collection::vec(any::<u8>(), 1..8),
    ) {
        let env = envelope(history(6, 12, &steps, 1), 2, 9);
        let k = key();
        let frame = encode(&env, Some(&k)).expect("encodes");
        // Any bit flipped anywhere: refused (the tag covers header and body).
        let mut flipped = frame.clone();
        let i = at.index(flipped.len());
        flipped[i] ^= 1 << bit;
        prop_assert!(decode(&flipped, Some(&k)).is_err(), "a flip at byte {} passed", i);
        // Cut short or lengthened: refused.
        let n = cut.index(frame.len());
        prop_assert!(decode(&frame[..n], Some(&k)).is_err());
        let mut longer = frame.clone();
        longer.extend_from_slice(&extra);
        prop_assert!(decode(&longer, Some(&k)).is_err());
        // Without a key, body mutations either fail to parse or give another valid envelope:
        // never a panic.
        let plain = encode(&env, None).expect("encodes");
        let mut m = plain.clone();
        let j = at.index(m.len());
        m[j] ^= 1 << bit;
        let _ = decode(&m, None);
    }
}

#[test]
fn the_acceptor_refuses_what_does_not_belong() {
    let token = history(4, 6, &[(0, 1), (1, 0), (2, 0)], 3);
    let k = key();
    let frame =
        |epoch, seq| encode(&envelope(token.clone(), epoch, seq), Some(&k)).expect("encodes");
    let mut gate = Acceptor::new(MissionId([3; 16]), Some(key()));
    assert!(gate.accept(&frame(0, 1)).is_ok());
    assert_eq!(gate.accept(&frame(0, 1)), Err(Refusal::Replay));
    assert_eq!(gate.accept(&frame(0, 0)), Err(Refusal::Replay));
    assert!(gate.accept(&frame(0, 5)).is_ok());
    assert!(
        gate.accept(&frame(1, 0)).is_ok(),
        "a re-issue raises the epoch"
    );
    assert_eq!(
        gate.accept(&frame(0, 99)),
        Err(Refusal::StaleEpoch { got: 0, current: 1 })
    );
    // Another mission's frame, with its own key: the tag fails under this mission's key.
    let other = MissionId([4; 16]);
    let other_key = Key::for_mission(b"sixteen or more bytes", other).expect("key");
    let foreign = encode(
        &Envelope {
            mission: other,
            ..envelope(token.clone(), 2, 1)
        },
        Some(&other_key),
    )
    .expect("encodes");
    assert_eq!(gate.accept(&foreign).map_err(|r| r.reason()), Err("tag"));
    // The same mission id under a forged key.
    let forged_key =
        Key::for_mission(b"not the mission's secret", MissionId([3; 16])).expect("key");
    let forged = encode(&envelope(token.clone(), 2, 1), Some(&forged_key)).expect("encodes");
    assert_eq!(gate.accept(&forged), Err(Refusal::Frame(WireError::Tag)));
    // Without keys, the mission id is checked.
    let mut open = Acceptor::new(MissionId([3; 16]), None);
    let plain = encode(
        &Envelope {
            mission: other,
            ..envelope(token.clone(), 0, 1)
        },
        None,
    )
    .expect("encodes");
    assert_eq!(open.accept(&plain), Err(Refusal::Mission));
    assert_eq!(open.accept(&foreign).map_err(|r| r.reason()), Err("tag"));
    // A newer version is named.
    let mut v2 = encode(&envelope(token, 0, 1), None).expect("encodes");
    v2[2] = 2;
    assert!(matches!(
        decode(&v2, None),
        Err(WireError::Version {
            got: 2,
            expected: 1
        })
    ));
    assert!(Key::for_mission(b"short", MissionId([0; 16])).is_err());
}

/// An envelope decoded once and checked (`Acceptor::check`) meets the same verdicts as the
/// frame accepted whole, and a refusal changes nothing.
#[test]
fn checking_a_decoded_envelope_is_accepting_its_frame() {
    let token = history(4, 6, &[(0, 1), (1, 0), (2, 0)], 3);
    let k = key();
    let order = [
        (0, 1),
        (0, 1),
        (0, 0),
        (0, 5),
        (1, 0),
        (0, 99),
        (1, 0),
        (1, 2),
    ];
    let mut whole = Acceptor::new(MissionId([3; 16]), Some(key()));
    let mut once = Acceptor::new(MissionId([3; 16]), Some(key()));
    for (epoch, seq) in order {
        let frame = encode(&envelope(token.clone(), epoch, seq), Some(&k)).expect("encodes");
        let a = whole.accept(&frame).map(|e| (e.epoch, e.seq));
        let env = decode(&frame, Some(&k)).expect("decodes");
        let b = once.check(&env).map(|()| (env.epoch, env.seq));
        assert_eq!(a, b, "envelope ({epoch}, {seq})");
        assert_eq!(whole.epoch(), once.epoch());
    }
    let foreign = Envelope {
        mission: MissionId([9; 16]),
        ..envelope(token, 5, 1)
    };
    assert_eq!(once.check(&foreign), Err(Refusal::Mission));
    assert_eq!(once.epoch(), 1, "a refusal changes nothing");
}

/// The sizes docs/benchmarks.md states: the token on the wire for 6, 100 and 1 000 robots.
#[test]
fn sizes_on_the_wire() {
    let mut rows = Vec::new();
    for (robots, tasks) in [(6u32, 64u32), (100, 500), (1_000, 10_000)] {
        let fresh = history(robots, tasks, &[], 1);
        let steps: Vec<(u8, u32)> = (0..2 * tasks).map(|k| ((k % 3) as u8, k * 7)).collect();
        let mid = history(robots, tasks, &steps, 1);
        let size = |t: &MissionToken, keyed: bool| {
            encode(&envelope(t.clone(), 1, 2), keyed.then(key).as_ref())
                .expect("encodes")
                .len()
        };
        let (a, b, c) = (size(&fresh, false), size(&mid, false), size(&mid, true));
        assert_eq!(c, b + TAG_BYTES);
        assert!(
            a > HEADER_BYTES && a < 64 + 8 * (robots + tasks) as usize,
            "{robots}: {a} bytes"
        );
        rows.push(format!(
            "{robots} robots, {tasks} tasks: {a} bytes fresh, {b} mid-mission, {c} with a tag"
        ));
    }
    eprintln!("{}", rows.join("\n"));
}
