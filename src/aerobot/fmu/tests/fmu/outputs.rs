//! Outputs read after a doStep through the C ABI: a state output read alone (written from
//! the state, no evaluation) has the bits it has once every output has been computed.

use aerobot::*;
use aerobot_physics::simulation::is_state_output;
use fmi2::ffi::*;

use crate::common;
use model_description::{Access, Causality};

const VENT_CMD: fmi2ValueReference = 2;
const Z: fmi2ValueReference = 200;

/// The value references of the Real outputs that are state components and of all Real
/// outputs.
fn real_outputs() -> (Vec<fmi2ValueReference>, Vec<fmi2ValueReference>) {
    let reals: Vec<_> = aerobot_variables::table()
        .iter()
        .filter(|e| e.causality == Causality::Output && matches!(e.access, Access::Real { .. }))
        .collect();
    let state = reals.iter().filter(|e| is_state_output(e.name)).map(|e| e.value_reference).collect();
    (state, reals.iter().map(|e| e.value_reference).collect())
}

/// Flies `steps` doSteps of 1 s with `environment` (1 builtin, 2 inputs), vent_cmd changed
/// every tenth step; after each, reads the state outputs (z alone first), then every Real
/// output, and checks that the state outputs read first are the bits read after.
fn state_outputs_read_alone_are_the_full_sets(environment: i32, steps: usize) {
    let (state, all) = real_outputs();
    assert_eq!(state.len(), 15, "{state:?}");
    assert!(state.contains(&Z));
    let cap = Box::<common::Capture>::default();
    let cb = common::callbacks(&*cap);
    unsafe {
        let c = crate::initialized("outputs", environment, &cb, &cap);
        let (mut first, mut after) = (vec![0.0; state.len()], vec![0.0; state.len()]);
        let mut every = vec![0.0; all.len()];
        for i in 0..steps {
            if i % 10 == 0 {
                let vent = if i % 20 == 0 { 0.001 } else { 0.0 };
                assert_eq!(fmi2SetReal(c, &VENT_CMD, 1, &vent), fmi2OK);
            }
            assert_eq!(fmi2DoStep(c, i as f64, 1.0, fmi2True), fmi2OK, "{:?}", cap.messages());
            let mut z = 0.0;
            assert_eq!(fmi2GetReal(c, &Z, 1, &mut z), fmi2OK);
            assert_eq!(fmi2GetReal(c, state.as_ptr(), state.len(), first.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetReal(c, all.as_ptr(), all.len(), every.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetReal(c, state.as_ptr(), state.len(), after.as_mut_ptr()), fmi2OK);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&first), bits(&after), "step {i}: {first:?} != {after:?}");
            assert_eq!(z.to_bits(), after[state.iter().position(|&r| r == Z).unwrap()].to_bits(), "step {i}");
        }
        fmi2FreeInstance(c);
    }
}

#[test]
fn state_outputs_read_alone_are_those_of_the_full_outputs_with_inputs() {
    state_outputs_read_alone_are_the_full_sets(2, 400);
}

#[test]
fn state_outputs_read_alone_are_those_of_the_full_outputs_with_the_builtin_environment() {
    state_outputs_read_alone_are_the_full_sets(1, 400);
}
