//! doStep, fmi2SetReal and fmi2GetReal of the aerobot allocate nothing (docs/requirements.md
//! section 7), in cruise, with the inputs held and with an input changed before every step,
//! for both environment sources, reading derived outputs or state outputs alone: testkit's
//! counting global allocator around the C ABI calls.

use aerobot::*;
use fmi2::ffi::*;

use crate::common;

const VENT_CMD: fmi2ValueReference = 2;
const E_IR_DOWN: fmi2ValueReference = 6;
/// z, v_z, T_ZP, T_SP, m_ZP, m_SP, P_atm, T_atm, free_lift, F_drag_z.
const OUTPUTS: [fmi2ValueReference; 10] = [200, 201, 214, 215, 220, 221, 230, 231, 240, 242];

/// z, lat, T_ZP, m_SP, pump_energy: state outputs, written without an evaluation.
const STATE_OUTPUTS: [fmi2ValueReference; 5] = [200, 202, 214, 221, 253];

/// Counts the allocations of `steps` cruise steps (after an hour of 1 s steps) of the
/// aerobot with `environment` (1 builtin, 2 inputs), each a doStep then a getReal of
/// `outputs`, with `changing` the input (E_ir_down, or vent_cmd with the built-in
/// environment, which does not read the flux inputs) set to a new value before every step.
fn count(environment: i32, changing: bool, steps: usize, outputs: &[fmi2ValueReference]) -> u64 {
    let cap = Box::<common::Capture>::default();
    let cb = common::callbacks(&*cap);
    unsafe {
        let c = crate::initialized("alloc", environment, &cb, &cap);
        let mut t = 0.0;
        for _ in 0..3600 {
            // fmi2OK also where an envelope passes its rating in the climb (a flag and a
            // warning-level message, not a fault of the step).
            assert_eq!(fmi2DoStep(c, t, 1.0, fmi2True), fmi2OK, "{:?}", cap.messages());
            t += 1.0;
        }
        let (vr, base) = if environment == 2 { (E_IR_DOWN, 370.0) } else { (VENT_CMD, 0.0) };
        let mut out = vec![0.0; outputs.len()];
        let (ok, count) = testkit::count_allocations(|| {
            let mut ok = true;
            for i in 0..steps {
                if changing {
                    let u = if i.is_multiple_of(2) { base * 1.001 + 1e-3 } else { base };
                    ok &= fmi2SetReal(c, &vr, 1, &u) == fmi2OK;
                }
                ok &= fmi2DoStep(c, t, 1.0, fmi2True) == fmi2OK;
                t += 1.0;
                ok &= fmi2GetReal(c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()) == fmi2OK;
            }
            ok
        });
        assert!(ok, "{:?}", cap.messages());
        testkit::assert_counting();
        assert!(out.iter().all(|v| v.is_finite()) && out[0] > 1300.0, "{out:?}");
        fmi2FreeInstance(c);
        count
    }
}

#[test]
fn cruise_steps_with_held_inputs_do_not_allocate() {
    assert_eq!(count(2, false, 1000, &OUTPUTS), 0, "environment = inputs");
    assert_eq!(count(1, false, 1000, &OUTPUTS), 0, "environment = builtin");
}

#[test]
fn cruise_steps_with_an_input_changing_every_step_do_not_allocate() {
    assert_eq!(count(2, true, 1000, &OUTPUTS), 0, "environment = inputs, E_ir_down changing");
    assert_eq!(count(1, true, 1000, &OUTPUTS), 0, "environment = builtin, vent_cmd changing");
}

#[test]
fn cruise_steps_reading_state_outputs_alone_do_not_allocate() {
    for (environment, name) in [(2, "inputs"), (1, "builtin")] {
        for changing in [false, true] {
            let n = count(environment, changing, 1000, &STATE_OUTPUTS);
            assert_eq!(n, 0, "environment = {name}, changing = {changing}");
        }
    }
}
