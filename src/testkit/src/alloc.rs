//! A global allocator that counts the allocations of each thread.
//!
//! A test binary installs it with
//! `#[global_allocator] static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;`.
//! The count is per thread, so tests running in parallel, and the harness's own thread, do
//! not see each other's allocations: the allocation tests can share a binary with the rest.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting every allocation and reallocation of the calling thread.
pub struct CountingAllocator;

thread_local! {
    // Const-initialized, no destructor: touching it never allocates.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down may still allocate after its locals are gone.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// The allocations of the calling thread so far (0 forever if [`CountingAllocator`] is not
/// the global allocator: see [`assert_counting`]).
pub fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// `f`'s result and the number of allocations the calling thread made while it ran.
pub fn count_allocations<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = allocations();
    let r = f();
    (r, allocations() - before)
}

/// Panics unless the counter sees an allocation of this thread, i.e. unless
/// [`CountingAllocator`] is the global allocator: a zero count means something only then.
pub fn assert_counting() {
    let (probe, n) = count_allocations(|| std::hint::black_box(Vec::<u8>::with_capacity(3)));
    assert!(n >= 1 && probe.capacity() >= 3, "the counting allocator is not the global allocator");
}
