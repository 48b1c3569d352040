//! `Simulation::do_step` allocates nothing (docs/requirements.md section 7), also when inputs change,
//! the envelope modes switch or the aerobot touches down. The counting global allocator
//! (main.rs) counts the allocations of the test's own thread.

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

#[test]
fn do_step_does_not_allocate() {
    // Free lift 2 kg: the ZP fills during the run; the vent phase and the pump phase
    // restart the integrator; clamped commands are reported without allocating.
    let p = Params { free_lift0: 2.0, ..Params::default() };
    let mut inputs = Inputs::default();
    let mut sim = Simulation::new(&p, &inputs, 0.0).unwrap();
    let mut steps = 0u64;
    let mut filled = false;
    testkit::assert_counting();
    let ((), allocations) = testkit::count_allocations(|| {
        for k in 1..=4000 {
            inputs.pump_cmd = if (2500..3000).contains(&k) { 1.5 } else { 0.0 };
            inputs.vent_cmd = if (3000..3300).contains(&k) { 1.0 } else { 0.0 };
            let r = sim.do_step(k as f64, &inputs).unwrap();
            filled |= r.zp_filled.is_some();
            steps += r.internal_steps as u64;
        }
    });
    assert!(filled, "the run should cross the ZP-full event");
    assert!(steps > 50);
    assert_eq!(allocations, 0, "{allocations} heap allocations in 4000 do_step calls");
}
