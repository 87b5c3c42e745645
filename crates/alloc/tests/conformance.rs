//! Every allocator, in every configuration the paper needs, passes the conformance suite.
#![cfg(feature = "testing")]

use frta_alloc::testing::check;
use frta_alloc::{
    Acceptance, Allocator, Capability, Configured, CostModel, Evaluation, Fcfs, Fia, Frta, Ifis,
    Lal, Order, ResourceTest, Sal, paper_algorithms,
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
        Box::new(Lal::builder().max_picks(Some(3)).build().expect("valid")),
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
        check(a.as_ref(), 300, 99).unwrap_or_else(|v| panic!("{}: {v}", a.name()));
    }
}
