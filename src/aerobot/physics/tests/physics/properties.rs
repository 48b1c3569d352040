//! Invariants that must hold for any input sequence (property tests).
//!
//! One Nevada simulation is initialized once (the shape table dominates the cost) and
//! cloned for every case. Each case drives it with random commands, fluxes, winds and
//! communication steps, including values outside the allowed ranges and non-numbers.

use std::sync::OnceLock;

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Outputs, Params};
use proptest::prelude::*;

fn launched() -> &'static Simulation {
    static SIM: OnceLock<Simulation> = OnceLock::new();
    SIM.get_or_init(|| {
        let mut sim = Simulation::new(&Params::nevada(), &Inputs::default(), 0.0).unwrap();
        // Off the ground and climbing, so that pumping and venting act in free flight.
        sim.do_step(120.0, &Inputs::default()).unwrap();
        sim
    })
}

fn helium(o: &Outputs) -> f64 {
    o.m_zp + o.m_sp
}

fn all_finite(o: &Outputs) -> bool {
    o.reals().iter().all(|(_, v)| v.is_finite())
}

/// One communication step's inputs: plausible ranges, and sometimes out of range.
fn step_inputs() -> impl Strategy<Value = (f64, Inputs)> {
    (
        prop_oneof![0.1f64..2.0, 2.0f64..60.0],
        prop_oneof![3 => 0.0f64..=1.0, 1 => -0.5f64..1.5],
        prop_oneof![3 => 0.0f64..=1.0, 1 => -0.5f64..1.5],
        0.0f64..1200.0,
        0.0f64..std::f64::consts::PI,
        -8.0f64..8.0,
        -2.0f64..2.0,
    )
        .prop_map(|(dt, pump, vent, sun, zenith, wind, up)| {
            let inputs = Inputs {
                pump_cmd: pump,
                vent_cmd: vent,
                e_solar_direct: sun,
                sun_zenith: zenith,
                wind_east: wind,
                wind_north: -wind / 2.0,
                wind_up: up,
                ..Inputs::default()
            };
            (dt, inputs)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Whatever the commands, fluxes, winds and steps: helium is only moved between the
    /// envelopes (conserved to round-off), every output stays a number, and a failed step
    /// leaves the simulation where it was.
    #[test]
    fn helium_is_conserved_and_outputs_stay_finite(steps in prop::collection::vec(step_inputs(), 1..12)) {
        let mut sim = launched().clone();
        let m0 = helium(sim.outputs());
        for (dt, inputs) in steps {
            let (t, before) = (sim.time(), *sim.outputs());
            match sim.do_step(t + dt, &inputs) {
                Ok(_) => {
                    prop_assert!(all_finite(sim.outputs()), "non-finite output after {inputs:?}");
                    prop_assert!((helium(sim.outputs()) - m0).abs() <= 1e-12 * m0,
                        "helium {} kg vs {} kg at launch", helium(sim.outputs()), m0);
                    prop_assert!(sim.outputs().mdot_pump >= 0.0 && sim.outputs().mdot_vent >= 0.0);
                }
                Err(_) => {
                    prop_assert_eq!(sim.time(), t);
                    prop_assert_eq!(*sim.outputs(), before);
                }
            }
        }
    }

    /// A non-number in any input is refused with an error naming the input, and the
    /// simulation keeps its last good state.
    #[test]
    fn a_non_number_input_is_an_error_and_changes_nothing(field in 0usize..10, bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]) {
        let mut sim = launched().clone();
        let mut inputs = Inputs::default();
        let names = ["pump_cmd", "vent_cmd", "E_solar_direct", "E_solar_up", "E_ir_up",
                     "E_ir_down", "sun_zenith", "wind_east", "wind_north", "wind_up"];
        let slot = [
            &mut inputs.pump_cmd, &mut inputs.vent_cmd, &mut inputs.e_solar_direct,
            &mut inputs.e_solar_up, &mut inputs.e_ir_up, &mut inputs.e_ir_down,
            &mut inputs.sun_zenith, &mut inputs.wind_east, &mut inputs.wind_north,
            &mut inputs.wind_up,
        ];
        *slot.into_iter().nth(field).unwrap() = bad;
        let (t, before) = (sim.time(), *sim.outputs());
        let err = sim.do_step(t + 1.0, &inputs).expect_err("a non-number input must be refused");
        prop_assert!(err.to_string().contains(names[field]), "{err} does not name {}", names[field]);
        prop_assert_eq!(sim.time(), t);
        prop_assert_eq!(*sim.outputs(), before);
    }
}
