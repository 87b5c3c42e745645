//! `Engine::eval` performs no heap allocation per call (after a thread's first call).

#[global_allocator]
static GLOBAL: frta_testkit::CountingAlloc = frta_testkit::CountingAlloc;

#[test]
fn eval_does_not_allocate() {
    let frta = frta_fuzzy::presets::frta();
    let table_d = frta_fuzzy::presets::frta_table_d();
    let ifis = frta_fuzzy::presets::ifis();
    let mut out = [0.0];
    let mut scratch = frta_fuzzy::Scratch::new();
    // Warm up: the thread-local and explicit scratch buffers grow once.
    frta.eval(&[0.3, 0.7], &mut out).expect("in range");
    table_d.eval(&[0.3, 0.7], &mut out).expect("in range");
    ifis.eval(&[0.3, 0.7], &mut out).expect("in range");
    frta.eval_with(&mut scratch, &[0.3, 0.7], &mut out)
        .expect("in range");
    let inputs: Vec<[f64; 2]> = (0..2000)
        .map(|k| [f64::from(k % 41) / 40.0, f64::from(k % 37) / 36.0])
        .collect();
    let mut batch_out = vec![0.0; 2000];
    let flat: Vec<f64> = inputs.iter().flatten().copied().collect();
    frta.eval_batch(&flat, &mut batch_out).expect("in range");

    let before = frta_testkit::allocations();
    let mut sum = 0.0;
    for x in &inputs {
        frta.eval(x, &mut out).expect("in range");
        sum += out[0];
        table_d.eval(x, &mut out).expect("in range");
        sum += out[0];
        ifis.eval(x, &mut out).expect("in range");
        sum += out[0];
        frta.eval_with(&mut scratch, x, &mut out).expect("in range");
        sum += out[0];
        sum += frta.eval_one(x).expect("in range");
    }
    frta.eval_batch(&flat, &mut batch_out).expect("in range");
    let after = frta_testkit::allocations();
    assert!(sum > 0.0);
    assert_eq!(after - before, 0, "eval allocated {} times", after - before);
    // The counter does see this thread's allocations.
    let b = frta_testkit::allocations();
    drop(std::hint::black_box(vec![1u8; 16]));
    assert!(frta_testkit::allocations() > b);
}

/// An engine with every kind of output and rule (Takagi-Sugeno with Constant, Linear and a
/// Function reading an input and an earlier output; Tsukamoto; a Discrete Mamdani output on
/// an Einstein aggregation; hedges, a chained rule, an activation method, lock-previous)
/// evaluates without allocating, through `eval` and through a session.
const EVERY_KIND: &str = include_str!("data/every_kind.fll");

#[test]
fn every_kind_of_engine_evaluates_without_allocating() {
    let e = frta_fuzzy::Engine::from_fll(EVERY_KIND).expect("valid");
    let mut out = [0.0; 4];
    let mut session = e.session();
    let xs: Vec<[f64; 2]> = (0..200)
        .map(|k| [f64::from(k % 11) / 10.0, f64::from(k % 7) * 1.5])
        .collect();
    e.eval(&xs[0], &mut out).expect("in range");
    session.eval(&xs[0], &mut out).expect("in range");
    let before = frta_testkit::allocations();
    let mut sum = 0.0;
    for x in &xs {
        e.eval(x, &mut out).expect("in range");
        sum += out.iter().filter(|v| v.is_finite()).sum::<f64>();
        session.eval(x, &mut out).expect("in range");
        sum += out.iter().filter(|v| v.is_finite()).sum::<f64>();
    }
    let after = frta_testkit::allocations();
    assert!(sum.is_finite() && sum != 0.0);
    assert_eq!(after - before, 0, "eval allocated {} times", after - before);
}
