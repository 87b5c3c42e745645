//! A run performs no heap allocation per token pass once warm: allocations are counted
//! between consecutive passes by an observer (which itself does not allocate).

use frta_alloc::{Allocator, Frta, Ifis, Lal};
use frta_sim::{Observer, PassEvent, Scenario, SimConfig, simulate};

#[global_allocator]
static GLOBAL: frta_testkit::CountingAlloc = frta_testkit::CountingAlloc;

struct PerPass {
    passes: usize,
    last: usize,
    after_warm_up: usize,
}

impl Observer for PerPass {
    fn on_pass(&mut self, _t: u32, _p: &PassEvent<'_>) {
        let now = frta_testkit::allocations();
        self.passes += 1;
        if self.passes > 3 {
            self.after_warm_up += now - self.last;
        }
        self.last = now;
    }
}

#[test]
fn passes_do_not_allocate() {
    let s = Scenario::paper_instance(4).expect("shipped");
    let algos: Vec<Box<dyn Allocator>> = vec![
        Box::new(Frta::new()),
        Box::new(Lal::new()),
        Box::new(Ifis::new()),
    ];
    for a in &algos {
        let mut obs = PerPass {
            passes: 0,
            last: 0,
            after_warm_up: 0,
        };
        let r = simulate(
            &s,
            a.as_ref(),
            &SimConfig {
                measure_runtime: false,
                ..SimConfig::default()
            },
            3,
            0,
            &mut obs,
        )
        .expect("runs");
        assert!(obs.passes > 100, "{}: {} passes", a.name(), obs.passes);
        assert_eq!(r.messages as usize, obs.passes);
        assert_eq!(
            obs.after_warm_up,
            0,
            "{}: {} allocations over {} passes",
            a.name(),
            obs.after_warm_up,
            obs.passes
        );
    }
}
