//! `Environment::sample` and `Sample::to_model_inputs` allocate nothing, on either planet
//! and on the error path. A counting global allocator wraps the system one for this test
//! binary and counts the allocations of the test's own thread (the test harness's main
//! thread allocates now and then while the test runs, e.g. under load: 4 such allocations
//! were seen once with a process-wide count).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use aerobot_physics::Inputs;
use environment_physics::{Environment, Params};

struct Counting;

thread_local! {
    // Const-initialized, no destructor: reading it never allocates.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn sample_does_not_allocate() {
    let earth = Environment::new(&Params::nevada()).unwrap();
    let venus = Environment::new(&Params::venus()).unwrap();
    let mut inputs = Inputs::default();
    let mut sum = 0.0;
    let before = allocations();
    for k in 0..2000 {
        let t = k as f64 * 97.0;
        let s = earth.sample(t, 1300.0 + k as f64, 40.87, -119.06).unwrap();
        s.to_model_inputs(&mut inputs);
        sum += inputs.e_solar_direct + s.e_ir_up;
        let s = venus.sample(t * 400.0, 52_000.0 + 5.0 * k as f64, 5.0, -0.1 * k as f64).unwrap();
        s.to_model_inputs(&mut inputs);
        sum += inputs.e_solar_direct + s.e_ir_up;
        assert!(earth.sample(t, f64::NAN, 0.0, 0.0).is_err());
        assert!(venus.sample(t, 1.0e6, 0.0, 0.0).is_err());
    }
    let after = allocations();
    // The counter sees this thread's allocations.
    let probe: Vec<u8> = std::hint::black_box(Vec::with_capacity(3));
    assert!(allocations() > after && probe.capacity() >= 3);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "{} allocations in 8000 samples", after - before);
}
