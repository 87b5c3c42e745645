//! What the token's tests share: a random but valid history.
#![allow(dead_code, unreachable_pub)]

use frta_token::{MissionToken, RobotId, TaskId};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

/// Drives a token through a random but valid history.
pub fn history(robots: u32, tasks: u32, steps: &[(u8, u32)], seed: u64) -> MissionToken {
    let mut k =
        MissionToken::new((0..robots).map(RobotId), (0..tasks).map(TaskId)).expect("distinct");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let _ = k.issue_random(&mut rng);
    for &(op, x) in steps {
        let _ = match op % 6 {
            0 => k
                .holder()
                .map_or(Ok(()), |h| k.claim(h, TaskId(x % tasks.max(1)))),
            1 => k
                .holder()
                .map_or(Ok(()), |h| k.finish_visit(h, x % 4 != 0).map(drop)),
            2 => k.hand_over_random(&mut rng).map(drop),
            3 => k.mark_completed(TaskId(x % tasks.max(1))),
            4 => k.expire_task(TaskId(x % tasks.max(1))).map(drop),
            _ => k
                .handle_failure(RobotId(x % robots.max(1)), &mut rng)
                .map(drop),
        };
    }
    k
}
