//! The token's life cycle as a proptest state machine against a simple reference model.
//!
//! The model keeps plain sets and maps. Every transition, valid or not, is applied to both;
//! the model predicts whether the token must accept it, a refused operation must leave the
//! token unchanged, and after every step the token's invariants hold and its observable
//! state equals the model's.

use std::collections::{BTreeMap, BTreeSet};

use frta_token::rand_core::Rng;
use frta_token::{MissionToken, NextHolderPolicy, RobotId, RobotStatus, TaskId};
use proptest::prelude::*;
use proptest::test_runner::Config;
use proptest_state_machine::{ReferenceStateMachine, StateMachineTest, prop_state_machine};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

const ROBOTS: u32 = 6;
const TASKS: u32 = 10;

/// Picks the `n`-th unvisited robot by id (mod their count), so the model can predict it.
struct Nth(usize);

impl NextHolderPolicy for Nth {
    fn choose(&self, unvisited: &[RobotId], _rng: &mut dyn Rng) -> RobotId {
        let mut v = unvisited.to_vec();
        v.sort();
        v[self.0 % v.len()]
    }
}

#[derive(Debug, Clone)]
enum Op {
    Issue(u32),
    IssueNth(usize),
    Claim(u32, u32),
    ClaimAll(u32, Vec<u32>),
    Complete(u32),
    FinishVisit(u32, bool),
    MarkUnavailable(u32),
    HandOver(u32),
    HandOverNth(usize),
    StartRound,
    Fail(u32),
    Release(u32),
    ResetRound,
    HandleFailure(u32, usize),
}

#[derive(Debug, Clone)]
struct Model {
    status: BTreeMap<u32, RobotStatus>,
    claims: BTreeMap<u32, u32>,
    completed: BTreeSet<u32>,
    holder: Option<u32>,
    done: bool,
    messages: u64,
    rounds: u64,
    /// Failed robots whose tasks have been released.
    released: BTreeSet<u32>,
    /// Whether the last transition had to be accepted.
    last_ok: bool,
}

impl Model {
    fn with(&self, st: RobotStatus) -> BTreeSet<u32> {
        self.status
            .iter()
            .filter(|(_, s)| **s == st)
            .map(|(r, _)| *r)
            .collect()
    }
    fn known(r: u32) -> bool {
        r < ROBOTS
    }
    fn nth_unvisited(&self, n: usize) -> Option<u32> {
        let u: Vec<u32> = self.with(RobotStatus::Unvisited).into_iter().collect();
        (!u.is_empty()).then(|| u[n % u.len()])
    }
    fn start_round_if_done(&mut self) -> bool {
        if self.with(RobotStatus::Unvisited).is_empty() {
            for s in self.status.values_mut() {
                if *s == RobotStatus::Visited {
                    *s = RobotStatus::Unvisited;
                }
            }
            self.rounds += 1;
            true
        } else {
            false
        }
    }
    fn receive(&mut self, r: u32) {
        self.holder = Some(r);
        self.done = false;
        self.messages += 1;
    }
    fn active(&self, r: u32) -> bool {
        self.holder == Some(r) && !self.done
    }
    fn reset_round(&mut self) {
        for s in self.status.values_mut() {
            if *s != RobotStatus::Failed {
                *s = RobotStatus::Unvisited;
            }
        }
    }
    fn mark_failed(&mut self, r: u32) -> bool {
        if !Self::known(r) || self.status[&r] == RobotStatus::Failed {
            return false;
        }
        self.status.insert(r, RobotStatus::Failed);
        if self.holder == Some(r) {
            self.holder = None;
            self.done = false;
        }
        true
    }
    fn release(&mut self, r: u32) {
        self.released.insert(r);
        let completed = &self.completed;
        self.claims.retain(|t, c| *c != r || completed.contains(t));
    }
}

struct TokenMachine;

impl ReferenceStateMachine for TokenMachine {
    type State = Model;
    type Transition = Op;

    fn init_state() -> BoxedStrategy<Model> {
        Just(Model {
            status: (0..ROBOTS).map(|r| (r, RobotStatus::Unvisited)).collect(),
            claims: BTreeMap::new(),
            completed: BTreeSet::new(),
            holder: None,
            done: false,
            messages: 0,
            rounds: 0,
            released: BTreeSet::new(),
            last_ok: true,
        })
        .boxed()
    }

    fn transitions(_: &Model) -> BoxedStrategy<Op> {
        // One id past the known ones, to exercise the unknown-id errors.
        let r = 0..=ROBOTS;
        let t = 0..=TASKS;
        prop_oneof![
            1 => r.clone().prop_map(Op::Issue),
            2 => any::<usize>().prop_map(Op::IssueNth),
            4 => (r.clone(), t.clone()).prop_map(|(r, t)| Op::Claim(r, t)),
            1 => (r.clone(), proptest::collection::vec(t.clone(), 0..4)).prop_map(|(r, ts)| Op::ClaimAll(r, ts)),
            2 => t.clone().prop_map(Op::Complete),
            4 => (r.clone(), prop::bool::weighted(0.8)).prop_map(|(r, a)| Op::FinishVisit(r, a)),
            1 => r.clone().prop_map(Op::MarkUnavailable),
            2 => r.clone().prop_map(Op::HandOver),
            4 => any::<usize>().prop_map(Op::HandOverNth),
            1 => Just(Op::StartRound),
            1 => r.clone().prop_map(Op::Fail),
            1 => r.clone().prop_map(Op::Release),
            1 => Just(Op::ResetRound),
            1 => (r, any::<usize>()).prop_map(|(r, n)| Op::HandleFailure(r, n)),
        ]
        .boxed()
    }

    fn apply(mut m: Model, op: &Op) -> Model {
        let unvisited =
            |m: &Model, r: u32| Model::known(r) && m.status[&r] == RobotStatus::Unvisited;
        let ok = match op {
            Op::Issue(r) => {
                let ok = m.holder.is_none() && unvisited(&m, *r);
                if ok {
                    m.receive(*r);
                }
                ok
            }
            Op::IssueNth(n) => match (m.holder, m.nth_unvisited(*n)) {
                (None, Some(r)) => {
                    m.receive(r);
                    true
                }
                _ => false,
            },
            Op::Claim(r, t) => {
                let ok = m.active(*r) && *t < TASKS && !m.claims.contains_key(t);
                if ok {
                    m.claims.insert(*t, *r);
                }
                ok
            }
            Op::ClaimAll(r, ts) => {
                let distinct: BTreeSet<u32> = ts.iter().copied().collect();
                let ok = m.active(*r)
                    && distinct.len() == ts.len()
                    && ts.iter().all(|t| *t < TASKS && !m.claims.contains_key(t));
                if ok {
                    for t in ts {
                        m.claims.insert(*t, *r);
                    }
                }
                ok
            }
            Op::Complete(t) => {
                let ok = m.claims.contains_key(t) && !m.completed.contains(t);
                if ok {
                    m.completed.insert(*t);
                }
                ok
            }
            Op::FinishVisit(r, available) => {
                let ok = m.active(*r);
                if ok {
                    let st = if *available {
                        RobotStatus::Visited
                    } else {
                        RobotStatus::Unavailable
                    };
                    m.status.insert(*r, st);
                    m.done = true;
                    m.start_round_if_done();
                }
                ok
            }
            Op::MarkUnavailable(r) => {
                let ok = Model::known(*r) && m.status[r] != RobotStatus::Failed;
                if ok {
                    m.status.insert(*r, RobotStatus::Unavailable);
                    if m.holder == Some(*r) {
                        m.done = true;
                    }
                }
                ok
            }
            Op::HandOver(r) => {
                let ok = m.holder.is_some() && m.done && unvisited(&m, *r);
                if ok {
                    m.receive(*r);
                }
                ok
            }
            Op::HandOverNth(n) => match (m.holder, m.done, m.nth_unvisited(*n)) {
                (Some(_), true, Some(r)) => {
                    m.receive(r);
                    true
                }
                _ => false,
            },
            Op::StartRound => {
                m.start_round_if_done();
                true
            }
            Op::Fail(r) => m.mark_failed(*r),
            Op::Release(r) => {
                let ok = Model::known(*r) && m.status[r] == RobotStatus::Failed;
                if ok {
                    m.release(*r);
                }
                ok
            }
            Op::ResetRound => {
                m.reset_round();
                true
            }
            Op::HandleFailure(r, n) => {
                let was_holder = m.holder == Some(*r);
                let ok = m.mark_failed(*r);
                if ok {
                    m.release(*r);
                    m.reset_round();
                    if was_holder && let Some(next) = m.nth_unvisited(*n) {
                        m.receive(next);
                    }
                }
                ok
            }
        };
        m.last_ok = ok;
        m
    }
}

struct TokenTest;

impl StateMachineTest for TokenTest {
    type SystemUnderTest = MissionToken;
    type Reference = TokenMachine;

    fn init_test(_: &Model) -> MissionToken {
        MissionToken::new((0..ROBOTS).map(RobotId), (0..TASKS).map(TaskId)).expect("distinct ids")
    }

    fn apply(mut k: MissionToken, m: &Model, op: Op) -> MissionToken {
        let before = k.clone();
        let before_visited: BTreeSet<RobotId> = k.visited().collect();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let res: Result<(), frta_token::TokenError> = match &op {
            Op::Issue(r) => k.issue(RobotId(*r)),
            Op::IssueNth(n) => k.issue_with(&Nth(*n), &mut rng).map(drop),
            Op::Claim(r, t) => k.claim(RobotId(*r), TaskId(*t)),
            Op::ClaimAll(r, ts) => k.claim_all(
                RobotId(*r),
                &ts.iter().map(|t| TaskId(*t)).collect::<Vec<_>>(),
            ),
            Op::Complete(t) => k.mark_completed(TaskId(*t)),
            Op::FinishVisit(r, a) => {
                let res = k.finish_visit(RobotId(*r), *a).map(drop);
                if res.is_ok() {
                    // A round never visits a robot twice.
                    assert!(
                        !before_visited.contains(&RobotId(*r)),
                        "{r} visited twice in a round"
                    );
                }
                res
            }
            Op::MarkUnavailable(r) => k.mark_unavailable(RobotId(*r)),
            Op::HandOver(r) => k.hand_over(RobotId(*r)),
            Op::HandOverNth(n) => k.hand_over_with(&Nth(*n), &mut rng).map(drop),
            Op::StartRound => {
                k.start_round_if_done();
                Ok(())
            }
            Op::Fail(r) => k.mark_failed(RobotId(*r)).map(drop),
            Op::Release(r) => k.release_tasks_of(RobotId(*r)).map(drop),
            Op::ResetRound => {
                k.reset_round();
                Ok(())
            }
            Op::HandleFailure(r, n) => k
                .handle_failure_with(RobotId(*r), &Nth(*n), &mut rng)
                .map(drop),
        };
        assert_eq!(res.is_ok(), m.last_ok, "{op:?} gave {res:?}");
        if res.is_err() {
            assert_eq!(k, before, "{op:?} was refused but changed the token");
        }
        k
    }

    fn check_invariants(k: &MissionToken, m: &Model) {
        k.check_invariants().expect("invariants hold");
        for r in 0..ROBOTS {
            assert_eq!(
                k.status(RobotId(r)).expect("known"),
                m.status[&r],
                "status of {r}"
            );
        }
        for t in 0..TASKS {
            let want = m.claims.get(&t).map(|r| RobotId(*r));
            assert_eq!(
                k.claimant(TaskId(t)).expect("known"),
                want,
                "claimant of {t}"
            );
            assert_eq!(
                k.is_completed(TaskId(t)).expect("known"),
                m.completed.contains(&t)
            );
        }
        let unallocated: Vec<TaskId> = (0..TASKS)
            .filter(|t| !m.claims.contains_key(t))
            .map(TaskId)
            .collect();
        assert_eq!(
            k.unallocated().collect::<Vec<_>>(),
            unallocated,
            "unallocated in token order"
        );
        assert_eq!(k.holder(), m.holder.map(RobotId));
        assert_eq!(k.messages(), m.messages, "messages = passes");
        assert_eq!(k.rounds(), m.rounds);
        // V, U, X and failed partition the robots.
        let count =
            k.visited().len() + k.unvisited().len() + k.unavailable().len() + k.failed().len();
        assert_eq!(count, ROBOTS as usize);
        let v: Vec<RobotId> = k.visited().collect();
        assert_eq!(
            v.iter().collect::<BTreeSet<_>>().len(),
            v.len(),
            "a round never visits a robot twice"
        );
        // A failed robot holds no uncompleted claims once released, and never the token.
        for f in k.failed() {
            assert_ne!(k.holder(), Some(f));
            if m.released.contains(&f.0) {
                for t in k.claims_of(f).expect("known") {
                    assert!(
                        k.is_completed(t).expect("known"),
                        "released {f} still claims {t}"
                    );
                }
            }
        }
    }
}

prop_state_machine! {
    #![proptest_config(Config { cases: 256, failure_persistence: None, .. Config::default() })]

    #[test]
    fn token_life_cycle(sequential 1..200 => TokenTest);
}
