//! Algorithms 1 and 2 step by step, and the typed refusals.

use frta_token::{MissionToken, RobotId, RobotStatus, SmallestId, TaskId, TokenError};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

fn token() -> MissionToken {
    MissionToken::new((1..=3).map(RobotId), (0..5).map(TaskId)).expect("distinct ids")
}

#[test]
fn construction_refuses_duplicates() {
    assert_eq!(
        MissionToken::new([RobotId(1), RobotId(1)], []).unwrap_err(),
        TokenError::DuplicateRobot(RobotId(1))
    );
    assert_eq!(
        MissionToken::new([RobotId(1)], [TaskId(3), TaskId(3)]).unwrap_err(),
        TokenError::DuplicateTask(TaskId(3))
    );
}

#[test]
fn a_full_round_then_a_new_one() {
    let mut k = token();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    k.issue(RobotId(2)).expect("unvisited");
    k.claim_all(RobotId(2), &[TaskId(0), TaskId(4)])
        .expect("free tasks");
    assert!(!k.finish_visit(RobotId(2), true).expect("holder"));
    assert_eq!(k.status(RobotId(2)), Ok(RobotStatus::Visited));
    let next = k.hand_over_random(&mut rng).expect("two unvisited");
    assert_ne!(next, RobotId(2));
    k.finish_visit(next, false).expect("holder"); // cannot afford anything: X
    assert_eq!(k.status(next), Ok(RobotStatus::Unavailable));
    let last = k
        .hand_over_with(&SmallestId, &mut rng)
        .expect("one unvisited");
    assert!(
        k.finish_visit(last, true).expect("holder"),
        "U empty: a new round starts"
    );
    // New round: U = alive robots not in X; V empty.
    let mut u: Vec<RobotId> = k.unvisited().collect();
    u.sort();
    let mut want = vec![RobotId(2), last];
    want.sort();
    assert_eq!(u, want);
    assert_eq!(k.visited().len(), 0);
    assert_eq!(k.unavailable().collect::<Vec<_>>(), vec![next]);
    assert_eq!(k.messages(), 3);
    assert_eq!(k.rounds(), 1);
    k.check_invariants().expect("consistent");
}

#[test]
fn refusals_leave_the_token_unchanged() {
    let mut k = token();
    k.issue(RobotId(1)).expect("unvisited");
    k.claim(RobotId(1), TaskId(2)).expect("free");
    let snapshot = k.clone();
    let cases: Vec<(TokenError, Result<(), TokenError>)> = vec![
        (
            TokenError::AlreadyClaimed {
                task: TaskId(2),
                by: RobotId(1),
            },
            k.clone().claim(RobotId(1), TaskId(2)),
        ),
        (
            TokenError::UnknownTask(TaskId(9)),
            k.clone().claim(RobotId(1), TaskId(9)),
        ),
        (
            TokenError::NotHolder {
                robot: RobotId(2),
                holder: Some(RobotId(1)),
            },
            k.clone().claim(RobotId(2), TaskId(3)),
        ),
        (
            TokenError::UnknownRobot(RobotId(7)),
            k.clone().claim(RobotId(7), TaskId(3)),
        ),
        (
            TokenError::VisitOpen(RobotId(1)),
            k.clone().hand_over(RobotId(2)),
        ),
        (
            TokenError::HolderState("the token is already held"),
            k.clone().issue(RobotId(2)),
        ),
        (
            TokenError::DuplicateTask(TaskId(3)),
            k.clone().claim_all(RobotId(1), &[TaskId(3), TaskId(3)]),
        ),
        (
            TokenError::NotClaimed(TaskId(0)),
            k.clone().mark_completed(TaskId(0)),
        ),
        (
            TokenError::NotFailed(RobotId(1)),
            k.clone().release_tasks_of(RobotId(1)).map(drop),
        ),
    ];
    for (want, got) in cases {
        assert_eq!(got, Err(want));
    }
    // The same calls on the token itself: refused, nothing changed.
    assert!(k.claim(RobotId(1), TaskId(2)).is_err());
    assert!(
        k.claim_all(RobotId(1), &[TaskId(3), TaskId(2)]).is_err(),
        "all or nothing"
    );
    assert!(k.hand_over(RobotId(2)).is_err());
    assert_eq!(k, snapshot);
    // Handing over to a visited, unavailable or failed robot.
    k.finish_visit(RobotId(1), true).expect("holder");
    assert_eq!(
        k.hand_over(RobotId(1)),
        Err(TokenError::NotUnvisited {
            robot: RobotId(1),
            status: RobotStatus::Visited
        })
    );
    k.mark_unavailable(RobotId(2)).expect("alive");
    assert_eq!(
        k.hand_over(RobotId(2)),
        Err(TokenError::NotUnvisited {
            robot: RobotId(2),
            status: RobotStatus::Unavailable
        })
    );
    k.mark_failed(RobotId(3)).expect("alive");
    assert_eq!(
        k.hand_over(RobotId(3)),
        Err(TokenError::NotUnvisited {
            robot: RobotId(3),
            status: RobotStatus::Failed
        })
    );
    assert_eq!(
        k.mark_failed(RobotId(3)),
        Err(TokenError::RobotFailed(RobotId(3)))
    );
    k.check_invariants().expect("consistent");
}

#[test]
fn failure_of_the_holder_releases_and_reissues() {
    let mut k = token();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    k.issue(RobotId(1)).expect("unvisited");
    k.claim_all(RobotId(1), &[TaskId(1), TaskId(3)])
        .expect("free");
    k.mark_completed(TaskId(1)).expect("claimed");
    k.finish_visit(RobotId(1), false).expect("holder");
    let report = k.handle_failure(RobotId(1), &mut rng).expect("alive");
    assert!(report.was_holder);
    assert_eq!(
        report.released,
        vec![TaskId(3)],
        "the completed task stays done"
    );
    assert_eq!(k.claimant(TaskId(1)), Ok(Some(RobotId(1))));
    assert_eq!(k.claimant(TaskId(3)), Ok(None));
    let to = report.reissued_to.expect("two alive robots");
    assert_eq!(k.holder(), Some(to));
    assert_ne!(to, RobotId(1));
    assert_eq!(k.unavailable().len(), 0, "Algorithm 2 empties X");
    assert_eq!(k.messages(), 2, "the re-issue is a message");
    assert!(
        k.issue(RobotId(1)).is_err(),
        "a failed robot never receives the token"
    );
    k.check_invariants().expect("consistent");
}

#[test]
fn failure_of_another_robot_resets_the_round() {
    let mut k = token();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    k.issue(RobotId(1)).expect("unvisited");
    k.finish_visit(RobotId(1), true).expect("holder");
    k.hand_over(RobotId(2)).expect("unvisited");
    k.claim(RobotId(2), TaskId(0)).expect("free");
    k.finish_visit(RobotId(2), true).expect("holder");
    let r = k.handle_failure(RobotId(3), &mut rng).expect("alive");
    assert!(!r.was_holder && r.reissued_to.is_none() && r.released.is_empty());
    assert_eq!(k.holder(), Some(RobotId(2)), "the holder keeps the token");
    assert_eq!(k.unvisited().len(), 2, "U = every alive robot");
    k.hand_over(RobotId(1)).expect("robot 1 is unvisited again");
}

/// Tasks that arrive join the unallocated list; tasks that expire leave the token for good,
/// whether claimed or not; the invariants hold throughout.
#[test]
fn tasks_arrive_and_expire() {
    let mut k = MissionToken::new([RobotId(0), RobotId(1)], [TaskId(5)]).expect("valid");
    k.add_task(TaskId(2)).expect("new id");
    assert!(matches!(
        k.add_task(TaskId(5)),
        Err(TokenError::DuplicateTask(_))
    ));
    assert_eq!(
        k.unallocated().collect::<Vec<_>>(),
        vec![TaskId(5), TaskId(2)]
    );
    k.check_invariants().expect("consistent");
    k.issue(RobotId(0)).expect("issues");
    k.claim(RobotId(0), TaskId(2)).expect("claims");
    assert_eq!(k.expire_task(TaskId(2)).expect("expires"), Some(RobotId(0)));
    assert_eq!(k.expire_task(TaskId(5)).expect("expires"), None);
    assert!(k.is_expired(TaskId(2)).expect("known"));
    assert_eq!(k.num_unallocated(), 0);
    assert!(matches!(
        k.claim(RobotId(0), TaskId(5)),
        Err(TokenError::TaskExpired(_))
    ));
    assert!(matches!(
        k.expire_task(TaskId(5)),
        Err(TokenError::TaskExpired(_))
    ));
    assert!(k.mark_completed(TaskId(2)).is_err());
    k.check_invariants().expect("consistent");
}
