//! Malformed bytes never panic a node and are never applied: random and mutated control
//! frames are refused; a token envelope is never read as a control message nor the other
//! way round.

use frta_net::msg::{Action, Control, Message, Motion, MotionReport, NodeStats};
use frta_token::wire::{Envelope, Key, MissionId, Sender, decode, encode};
use frta_token::{MissionToken, RobotId, TaskId};
use proptest::prelude::*;

fn key() -> Key {
    Key::for_mission(b"sixteen or more bytes", MissionId([9; 16])).expect("long enough")
}

fn controls(tick: u32, seq: u64) -> Vec<Control> {
    let m = MissionId([9; 16]);
    let motion = MotionReport {
        worked: true,
        motion: Motion {
            x: 1.5,
            y: -2.0,
            resource: 7,
            travelled: 3.25,
            idle_ticks: 2,
            completed: Some(TaskId(4)),
            wants_heading: true,
        },
    };
    [
        Message::Tick {
            tick,
            completed: vec![TaskId(1)],
            failed: vec![RobotId(2)],
            headings: vec![(RobotId(0), 90.0)],
            action: Action::HandOver(RobotId(1)),
        },
        Message::Move { tick },
        Message::End,
        Message::Epoch {
            failed: vec![RobotId(3)],
            completed: vec![TaskId(5)],
            reissued_to: Some(RobotId(1)),
            last_reissue: 2,
            seen_seq: 9,
        },
        Message::Ack {
            robot: RobotId(1),
            seq,
        },
        Message::Moved {
            robot: RobotId(1),
            tick,
            motion,
            stats: NodeStats::default(),
        },
    ]
    .into_iter()
    .map(|message| Control {
        mission: m,
        epoch: 2,
        seq,
        message,
    })
    .collect()
}

proptest! {
    #[test]
    fn random_bytes_are_refused(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        prop_assert!(Control::from_frame(&bytes, Some(&key())).is_err());
        // Without a key a random frame is refused too (it lacks the magic and the length),
        // and in any case nothing panics.
        let _ = Control::from_frame(&bytes, None);
    }

    #[test]
    fn every_flipped_bit_is_refused(
        which in 0usize..6,
        tick in any::<u32>(),
        seq in any::<u64>(),
        at in any::<prop::sample::Index>(),
        bit in 0u8..8,
        cut in any::<prop::sample::Index>(),
    ) {
        let k = key();
        let c = controls(tick, seq).swap_remove(which);
        let frame = c.to_frame(Some(&k)).expect("seals");
        prop_assert_eq!(Control::from_frame(&frame, Some(&k)).expect("opens"), c.clone());
        let mut m = frame.clone();
        let i = at.index(m.len());
        m[i] ^= 1 << bit;
        prop_assert!(Control::from_frame(&m, Some(&k)).is_err(), "a flip at byte {} passed", i);
        prop_assert!(Control::from_frame(&frame[..cut.index(frame.len())], Some(&k)).is_err());
        // The same mutation without a key: refused or read as some other control, never a
        // panic.
        let plain = c.to_frame(None).expect("seals");
        let mut p = plain.clone();
        let j = at.index(p.len());
        p[j] ^= 1 << bit;
        let _ = Control::from_frame(&p, None);
    }
}

#[test]
fn envelopes_and_controls_are_never_confused() {
    let k = key();
    let token = MissionToken::new((0..3).map(RobotId), (0..4).map(TaskId)).expect("token");
    let env = Envelope {
        mission: MissionId([9; 16]),
        epoch: 1,
        seq: 2,
        sender: Sender::BaseStation,
        token,
        draws: Default::default(),
    };
    for key in [Some(&k), None] {
        let envelope = encode(&env, key).expect("encodes");
        assert!(Control::from_frame(&envelope, key).is_err());
        for c in controls(3, 4) {
            let frame = c.to_frame(key).expect("seals");
            assert!(decode(&frame, key).is_err());
        }
    }
}
