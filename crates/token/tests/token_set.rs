//! The guarantees of one token, extended to a set of tokens: random operation sequences over
//! several tokens, failures included, against a reference model of claims and owners.
//!
//! After every operation, accepted or refused: every token's invariants hold, every task is in
//! exactly one token (the one it started in, or was added to), a task is claimed by at most one
//! robot and only by a robot of its own token, the model's claims equal the tokens', and a
//! refused operation changed nothing.

use std::collections::BTreeMap;

use frta_token::{RobotId, RobotStatus, TaskId, TokenError, TokenSet};
use proptest::prelude::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

#[derive(Debug, Clone)]
enum Op {
    Issue(usize),
    HandOver(usize),
    /// The `n`-th robot (mod robots) claims the `t`-th task (mod tasks).
    Claim(u32, u32),
    /// Token `k`'s holder (if any) claims the `t`-th task (mod tasks).
    ClaimByHolder(usize, u32),
    FinishVisit(u32, bool),
    Complete(u32),
    Fail(u32),
    AddTask(usize, u32),
    Expire(u32),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        2 => (0usize..5).prop_map(Op::Issue),
        2 => (0usize..5).prop_map(Op::HandOver),
        3 => (0u32..12, 0u32..40).prop_map(|(r, t)| Op::Claim(r, t)),
        4 => (0usize..5, 0u32..40).prop_map(|(k, t)| Op::ClaimByHolder(k, t)),
        3 => (0u32..12, any::<bool>()).prop_map(|(r, a)| Op::FinishVisit(r, a)),
        3 => (0u32..40).prop_map(Op::Complete),
        2 => (0u32..12).prop_map(Op::Fail),
        1 => (0usize..5, 0u32..48).prop_map(|(k, t)| Op::AddTask(k, t)),
        1 => (0u32..40).prop_map(Op::Expire),
    ]
}

/// What the model knows of each task: its owner token, claimant, completion and expiry.
#[derive(Debug, Clone, Default)]
struct TaskModel {
    owner: usize,
    claimant: Option<RobotId>,
    completed: bool,
    expired: bool,
}

struct Run {
    set: TokenSet,
    tasks: BTreeMap<TaskId, TaskModel>,
    robot_token: BTreeMap<RobotId, usize>,
    failed: Vec<RobotId>,
    rng: ChaCha8Rng,
}

impl Run {
    fn new(tokens: usize, robots: u32, tasks: u32, seed: u64) -> Run {
        let parts: Vec<(Vec<RobotId>, Vec<TaskId>)> = (0..tokens)
            .map(|k| {
                let rs = (0..robots)
                    .filter(|r| *r as usize % tokens == k)
                    .map(RobotId)
                    .collect();
                let ts = (0..tasks)
                    .filter(|t| (*t as usize * 7 + 3) % tokens == k)
                    .map(TaskId)
                    .collect();
                (rs, ts)
            })
            .collect();
        let mut model = BTreeMap::new();
        let mut robot_token = BTreeMap::new();
        for (k, (rs, ts)) in parts.iter().enumerate() {
            for &t in ts {
                model.insert(
                    t,
                    TaskModel {
                        owner: k,
                        ..TaskModel::default()
                    },
                );
            }
            for &r in rs {
                robot_token.insert(r, k);
            }
        }
        Run {
            set: TokenSet::new(parts).expect("disjoint parts"),
            tasks: model,
            robot_token,
            failed: Vec::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    fn robot(&self, n: u32) -> RobotId {
        let ids: Vec<RobotId> = self.robot_token.keys().copied().collect();
        ids[n as usize % ids.len()]
    }

    fn task(&self, n: u32) -> Option<TaskId> {
        let ids: Vec<TaskId> = self.tasks.keys().copied().collect();
        (!ids.is_empty()).then(|| ids[n as usize % ids.len()])
    }

    /// Applies `op` to the set and, when accepted, to the model; checks what the model can
    /// predict. Returns whether the set accepted it.
    fn apply(&mut self, op: &Op) -> Result<bool, TestCaseError> {
        let before = self.set.clone();
        let accepted = match *op {
            Op::Issue(k) => self.set.issue_random(k, &mut self.rng).is_ok(),
            Op::HandOver(k) => self.set.hand_over_random(k, &mut self.rng).is_ok(),
            Op::Claim(r, t) => {
                let (r, Some(t)) = (self.robot(r), self.task(t)) else {
                    return Ok(false);
                };
                self.claim(r, t)?
            }
            Op::ClaimByHolder(k, t) => {
                // The holder of token k claims one of its own token's tasks.
                let Some(token) = self.set.tokens().get(k) else {
                    return Ok(false);
                };
                let own = token.tasks();
                let (Some(r), false) = (token.holder(), own.is_empty()) else {
                    return Ok(false);
                };
                let t = own[t as usize % own.len()];
                self.claim(r, t)?
            }
            Op::FinishVisit(r, a) => self.set.finish_visit(self.robot(r), a).is_ok(),
            Op::Complete(t) => {
                let Some(t) = self.task(t) else {
                    return Ok(false);
                };
                let m = &self.tasks[&t];
                let expect = m.claimant.is_some() && !m.completed && !m.expired;
                let ok = self.set.mark_completed(t).is_ok();
                prop_assert_eq!(ok, expect, "completion of {} (model {:?})", t, m);
                if ok {
                    self.tasks.get_mut(&t).expect("known").completed = true;
                }
                ok
            }
            Op::Fail(r) => self.fail(self.robot(r))?,
            Op::AddTask(k, t) => {
                let t = TaskId(t);
                let expect = k < self.set.len() && !self.tasks.contains_key(&t);
                let ok = self.set.add_task(k, t).is_ok();
                prop_assert_eq!(ok, expect, "adding {} to token {}", t, k);
                if ok {
                    self.tasks.insert(
                        t,
                        TaskModel {
                            owner: k,
                            ..TaskModel::default()
                        },
                    );
                }
                ok
            }
            Op::Expire(t) => {
                let Some(t) = self.task(t) else {
                    return Ok(false);
                };
                let ok = self.set.expire_task(t).is_ok();
                if ok {
                    let m = self.tasks.get_mut(&t).expect("known");
                    m.expired = true;
                    m.claimant = None;
                }
                ok
            }
        };
        if !accepted {
            prop_assert_eq!(&self.set, &before, "a refused {:?} changed the set", op);
        }
        Ok(accepted)
    }

    fn claim(&mut self, r: RobotId, t: TaskId) -> Result<bool, TestCaseError> {
        let k = self.robot_token[&r];
        let token = &self.set.tokens()[k];
        let m = &self.tasks[&t];
        let holds = token.holder() == Some(r) && !token.visit_done();
        let expect = holds && m.owner == k && m.claimant.is_none() && !m.expired;
        let result = self.set.claim(r, t);
        if m.owner != k {
            prop_assert!(
                matches!(result, Err(TokenError::ForeignTask { .. })),
                "{} of token {} claimed by {} of token {}: {:?}",
                t,
                m.owner,
                r,
                k,
                result
            );
        }
        prop_assert_eq!(result.is_ok(), expect, "claim of {} by {}", t, r);
        if result.is_ok() {
            self.tasks.get_mut(&t).expect("known").claimant = Some(r);
        }
        Ok(result.is_ok())
    }

    fn fail(&mut self, r: RobotId) -> Result<bool, TestCaseError> {
        let k = self.robot_token[&r];
        let others: Vec<_> = (0..self.set.len())
            .filter(|&j| j != k)
            .map(|j| self.set.tokens()[j].clone())
            .collect();
        let Ok(report) = self.set.handle_failure(r, &mut self.rng) else {
            prop_assert!(self.failed.contains(&r), "a live robot's failure refused");
            return Ok(false);
        };
        prop_assert!(!self.failed.contains(&r), "{} failed twice", r);
        self.failed.push(r);
        let mut expected: Vec<TaskId> = self
            .tasks
            .iter()
            .filter(|(_, m)| m.claimant == Some(r) && !m.completed)
            .map(|(t, _)| *t)
            .collect();
        let mut released = report.released.clone();
        expected.sort_unstable();
        released.sort_unstable();
        prop_assert_eq!(&released, &expected, "what {} released", r);
        for t in &released {
            // Back in the token that owns them, unallocated.
            prop_assert_eq!(self.set.token_of_task(*t).expect("known"), k);
            prop_assert!(self.set.tokens()[k].unallocated().any(|u| u == *t));
            self.tasks.get_mut(t).expect("known").claimant = None;
        }
        // The other tokens are untouched by this robot's failure.
        let after: Vec<_> = (0..self.set.len())
            .filter(|&j| j != k)
            .map(|j| self.set.tokens()[j].clone())
            .collect();
        prop_assert_eq!(
            others,
            after,
            "a failure in token {} changed another token",
            k
        );
        prop_assert_eq!(
            self.set.tokens()[k].status(r).expect("known"),
            RobotStatus::Failed
        );
        Ok(true)
    }

    /// The set's invariants and its agreement with the model.
    fn check(&self) -> Result<(), TestCaseError> {
        prop_assert_eq!(self.set.check_invariants(), Ok(()));
        let mut seen: BTreeMap<TaskId, usize> = BTreeMap::new();
        for (k, token) in self.set.tokens().iter().enumerate() {
            for &t in token.tasks() {
                prop_assert!(seen.insert(t, k).is_none(), "{} in two tokens", t);
                let m = &self.tasks[&t];
                prop_assert_eq!(m.owner, k, "{} moved token", t);
                let claimant = token.claimant(t).expect("known");
                if let Some(c) = claimant {
                    prop_assert_eq!(self.robot_token[&c], k, "{} claimed across tokens", t);
                }
                prop_assert_eq!(claimant, m.claimant, "claimant of {}", t);
                prop_assert_eq!(token.is_completed(t).expect("known"), m.completed);
            }
        }
        prop_assert_eq!(seen.len(), self.tasks.len(), "a task was lost");
        Ok(())
    }
}

/// Drives one token's round the way the simulator does, so that claims are often accepted:
/// the holder claims, finishes, hands over.
fn visit_ops() -> impl Strategy<Value = Vec<Op>> {
    prop::collection::vec(op(), 1..80)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn several_tokens_keep_one_tokens_guarantees(
        tokens in 1usize..5,
        robots in 2u32..10,
        tasks in 0u32..16,
        seed in any::<u64>(),
        ops in visit_ops(),
    ) {
        let mut run = Run::new(tokens, robots, tasks, seed);
        run.check()?;
        let mut claimed = 0;
        for op in &ops {
            let ok = run.apply(op)?;
            claimed += usize::from(ok && matches!(op, Op::Claim(..) | Op::ClaimByHolder(..)));
            run.check()?;
        }
        CLAIMS.fetch_add(claimed, std::sync::atomic::Ordering::Relaxed);
    }

    /// Failures of the holders of several tokens at once (the scale-out mode's dynamic
    /// scenario): each token re-issued on its own, nothing lost or duplicated.
    #[test]
    fn holders_of_several_tokens_fail_together(
        tokens in 2usize..5,
        robots in 6u32..12,
        tasks in 4u32..20,
        seed in any::<u64>(),
        claims in prop::collection::vec(0u32..40, 1..6),
    ) {
        let mut run = Run::new(tokens, robots, tasks, seed);
        let mut holders = Vec::new();
        for k in 0..tokens {
            let Ok(h) = run.set.issue_random(k, &mut run.rng) else { continue };
            for &c in &claims {
                let Some(t) = run.task(c) else { continue };
                if run.set.token_of_task(t).expect("known") == k {
                    run.claim(h, t)?;
                }
            }
            holders.push((k, h));
        }
        prop_assert!(holders.len() >= 2);
        for &(k, h) in &holders {
            prop_assert!(run.fail(h)?);
            let token = &run.set.tokens()[k];
            // Re-issued to a live robot of the same token whenever one is unvisited.
            if token.unvisited().len() > 0 {
                let now = token.holder().expect("re-issued");
                prop_assert_eq!(run.set.token_of_robot(now).expect("known"), k);
                prop_assert!(!run.failed.contains(&now));
            }
            run.check()?;
        }
    }
}

/// Accepted claims over every case of the first property (so it cannot pass vacuously).
static CLAIMS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

#[test]
fn claims_are_exercised() {
    several_tokens_keep_one_tokens_guarantees();
    let n = CLAIMS.load(std::sync::atomic::Ordering::Relaxed);
    // About 130 on average over the 256 cases; 50 leaves room for the random seeds.
    assert!(n > 50, "only {n} claims accepted over the cases");
}

#[test]
fn overlapping_parts_are_refused() {
    let twice_robot = TokenSet::new([
        (vec![RobotId(0)], vec![TaskId(0)]),
        (vec![RobotId(0)], vec![TaskId(1)]),
    ]);
    assert_eq!(twice_robot, Err(TokenError::DuplicateRobot(RobotId(0))));
    let twice_task = TokenSet::new([
        (vec![RobotId(0)], vec![TaskId(3)]),
        (vec![RobotId(1)], vec![TaskId(3)]),
    ]);
    assert_eq!(twice_task, Err(TokenError::DuplicateTask(TaskId(3))));
    let mut set = TokenSet::new([(vec![RobotId(0)], vec![TaskId(0)])]).expect("known");
    assert_eq!(
        set.add_task(1, TaskId(9)),
        Err(TokenError::NoSuchToken {
            index: 1,
            tokens: 1
        })
    );
    assert_eq!(
        set.add_task(0, TaskId(0)),
        Err(TokenError::DuplicateTask(TaskId(0)))
    );
}
