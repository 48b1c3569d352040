//! `Simulation::do_step` allocates nothing (docs/requirements.md section 7), also when inputs change,
//! the envelope modes switch or the aerobot touches down. A counting global allocator
//! wraps the system one for this test binary (one test: no other thread allocates).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn do_step_does_not_allocate() {
    // Free lift 2 kg: the ZP fills during the run; the vent phase and the pump phase
    // restart the integrator; clamped commands are reported without allocating.
    let p = Params { free_lift0: 2.0, ..Params::default() };
    let mut inputs = Inputs::default();
    let mut sim = Simulation::new(&p, &inputs, 0.0).unwrap();
    let mut steps = 0u64;
    let mut filled = false;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 1..=4000 {
        inputs.pump_cmd = if (2500..3000).contains(&k) { 1.5 } else { 0.0 };
        inputs.vent_cmd = if (3000..3300).contains(&k) { 1.0 } else { 0.0 };
        let r = sim.do_step(k as f64, &inputs).unwrap();
        filled |= r.zp_filled.is_some();
        steps += r.internal_steps as u64;
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(filled, "the run should cross the ZP-full event");
    assert!(steps > 50);
    assert_eq!(allocations, 0, "{allocations} heap allocations in 4000 do_step calls");
}
