//! Test helpers shared by the `frta` crates' test suites (not published).
//!
//! [`CountingAlloc`] is the one counting allocator of the workspace: a test binary installs it
//! with `#[global_allocator]` and reads [`allocations`] around the code it measures.
//!
//! ```
//! // In a test file:
//! // #[global_allocator]
//! // static GLOBAL: frta_testkit::CountingAlloc = frta_testkit::CountingAlloc;
//! let before = frta_testkit::allocations();
//! let after = frta_testkit::allocations();
//! assert_eq!(after - before, 0); // nothing allocated between the two reads
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Only this thread's allocations count: the test harness's other threads may allocate
    // while a test measures. `const` initialisation keeps the allocator from allocating itself.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

/// Allocations (and reallocations) made by this thread so far, when [`CountingAlloc`] is the
/// global allocator (0 otherwise).
#[must_use]
pub fn allocations() -> usize {
    ALLOCS.with(Cell::get)
}

/// The system allocator, counting each allocation and reallocation of the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAlloc;

#[allow(unsafe_code)]
// SAFETY: every method forwards to the system allocator with the caller's arguments.
unsafe impl GlobalAlloc for CountingAlloc {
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
