//! Every allocator, in every configuration the paper needs, passes the conformance suite.
#![cfg(feature = "testing")]

use frta_alloc::rand_core::Rng;
use frta_alloc::testing::{Check, check};
use frta_alloc::{
    Acceptance, AllocError, Allocator, Capability, Configured, CostBasis, CostModel, Evaluation,
    Fcfs, Fia, Frta, Ifis, Lal, Order, ResourceTest, RobotView, Sal, Selection, TaskView,
    Workspace, paper_algorithms,
};

#[test]
fn the_six_paper_algorithms_conform() {
    for a in paper_algorithms() {
        check(a.as_ref(), 400, 2023).unwrap_or_else(|v| panic!("{}: {v}", a.name()));
    }
}

#[test]
fn variants_conform() {
    let variants: Vec<Box<dyn Allocator>> = vec![
        Box::new(Frta::builder().evaluate_once(true).build().expect("valid")),
        Box::new(
            Frta::builder()
                .max_picks(Some(5))
                .exponent(3.0)
                .build()
                .expect("valid"),
        ),
        Box::new(
            Frta::builder()
                .capability(Capability::Fuzzy(frta_fuzzy::presets::frta_table_d()))
                .build()
                .expect("valid"),
        ),
        Box::new(
            Frta::builder()
                .name("FRTA-no-offsets")
                .cost_model(CostModel::without_offsets())
                .fixed_stimulus(0.3)
                .build()
                .expect("valid"),
        ),
        Box::new(
            Sal::builder()
                .resource_test(ResourceTest::AtMost)
                .alpha(0.8)
                .build()
                .expect("valid"),
        ),
        // LAL's visit-start costs are the chain's only for one pick: with more, the costs are
        // measured along the chain.
        Box::new(
            Lal::builder()
                .max_picks(Some(3))
                .cost_basis(CostBasis::CurrentPlan)
                .build()
                .expect("valid"),
        ),
        Box::new(
            Fcfs::builder()
                .acceptance(Acceptance::Greedy)
                .build()
                .expect("valid"),
        ),
        Box::new(
            Fia::builder()
                .evaluation(Evaluation::PerPick)
                .build()
                .expect("valid"),
        ),
        Box::new(Ifis::builder().max_picks(None).build().expect("valid")),
        Box::new(Fia::greedy()),
        Box::new(Ifis::greedy()),
        Box::new(
            Ifis::builder()
                .order(Order::Capability)
                .acceptance(Acceptance::Greedy)
                .max_picks(None)
                .build()
                .expect("valid"),
        ),
        Box::new(
            Configured::builder()
                .name("FRTA-lin")
                .capability(Capability::Linear { alpha: 0.8 })
                .order(Order::Tendency)
                .build()
                .expect("valid"),
        ),
    ];
    for a in &variants {
        let cost = a_cost_model(a.as_ref());
        Check::new(a.as_ref())
            .cases(300)
            .seed(99)
            .cost_model(cost)
            .run()
            .unwrap_or_else(|v| panic!("{}: {v}", a.name()));
    }
}

/// The variants above use the paper's cost model but for the one without offsets.
fn a_cost_model(a: &dyn Allocator) -> CostModel {
    if a.name() == "FRTA-no-offsets" {
        CostModel::without_offsets()
    } else {
        CostModel::default()
    }
}

/// FRTA, but the second pick's cost is reported as if measured from the visit's start (an
/// allocator that under-reports chained costs): the suite must catch it.
struct UnderReporting(Frta);

impl Allocator for UnderReporting {
    fn name(&self) -> &str {
        "FRTA-under-reporting"
    }
    fn max_picks(&self) -> Option<usize> {
        self.0.max_picks()
    }
    fn select_into(
        &self,
        robot: &RobotView<'_>,
        candidates: &[TaskView],
        rng: &mut dyn Rng,
        ws: &mut Workspace,
        out: &mut Selection,
    ) -> Result<(), AllocError> {
        self.0.select_into(robot, candidates, rng, ws, out)?;
        let cost = CostModel::default();
        for p in out.picks.iter_mut().skip(1) {
            if let Some(t) = candidates.iter().find(|t| t.id == p.task) {
                p.cost = cost.cost(
                    robot.planned,
                    t.position,
                    robot.busy,
                    robot.speed,
                    t.execution_ticks,
                );
            }
        }
        Ok(())
    }
}

#[test]
fn an_allocator_that_under_reports_chained_costs_fails() {
    let bad = UnderReporting(Frta::new());
    let v = check(&bad, 400, 2023).expect_err("the chained costs are recomputed");
    assert_eq!(
        v.property,
        "each cost is the cost model's, along the chain of picks"
    );
    // The violation carries its situation: one call reproduces the selection.
    let again = v.replay(&bad).expect("replays");
    let sit = v.situation.as_ref().expect("a situation");
    assert!(again.len() >= 2, "the second pick is the wrong one");
    assert!(sit.tasks.iter().any(|t| t.id == again.picks[1].task));
    assert!(v.to_string().contains("draw seed"), "{v}");
    // The honest allocator passes the same cases.
    check(&Frta::new(), 400, 2023).expect("FRTA conforms");
}
