//! `Engine::eval` performs no heap allocation per call (after a thread's first call).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Only this thread's allocations count: the test harness's other threads may allocate
    // while we measure. `const` initialisation keeps the allocator from allocating itself.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn allocs() -> usize {
    ALLOCS.with(Cell::get)
}

// SAFETY-free wrapper: forwards to the system allocator and counts calls.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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

    let before = allocs();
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
    let after = allocs();
    assert!(sum > 0.0);
    assert_eq!(after - before, 0, "eval allocated {} times", after - before);
    // The counter does see this thread's allocations.
    let b = allocs();
    drop(std::hint::black_box(vec![1u8; 16]));
    assert!(allocs() > b);
}
