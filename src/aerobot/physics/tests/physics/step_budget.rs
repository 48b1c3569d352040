//! A doStep ends after a bounded number of integrator steps whatever the step-size limit:
//! with `h_max` tiny (legal: the parameter only has to be > 0) a long communication step
//! would need billions of integrator steps. Found by the fuzz target `deserialize_state` (fuzz/, a restored state
//! whose 600 s step never returned); the step is refused with the step's own error instead.

use aerobot_physics::simulation::{Simulation, StepError};
use aerobot_physics::{Inputs, Params};

#[test]
fn a_step_needing_too_many_integrator_steps_fails_in_bounded_time() {
    let p = Params { h_max: 1e-7, ..Params::nevada() };
    let inputs = Inputs::default();
    let mut sim = Simulation::new(&p, &inputs, 0.0).expect("Nevada defaults initialize");
    let t0 = sim.time();
    let y0 = *sim.state();
    match sim.do_step(600.0, &inputs) {
        Err(e @ StepError::TooManyInternalSteps { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("h_max") && msg.contains("internal steps"), "{msg}");
        }
        other => panic!("expected TooManyInternalSteps, got {:?}", other.map(|_| ())),
    }
    // On error the simulation stays at the start of the step.
    assert_eq!(sim.time(), t0);
    assert_eq!(*sim.state(), y0);
    // A shorter step with the same settings still works.
    assert!(sim.do_step(0.005, &inputs).is_ok());
}
