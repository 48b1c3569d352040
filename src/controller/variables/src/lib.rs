//! The controller FMU's variable table: every variable declared once, read by the
//! binary's dispatch, `modelDescription.xml`, `documentation/index.html` and the tests
//! (the aerobot's pattern, docs/architecture.md). Start values are read through each
//! entry's accessor from a [`Values`], so every default lives once, in the control law's
//! crate (`controller_physics::Params::for_aerobot`: the aerobot's own limits).
//!
//! Value references: inputs 1-99, parameters 100-199, outputs 200-299.

use controller_physics::Values;
use model_description::{integer, real};
use model_description::{Entry, Feedthrough, LogCategory, ModelDescription};

pub use model_description::GENERATION_TOOL;

// One line per variable (`model_description::declare`): value reference, name, field path
// in [`Values`], unit, display unit (`_` for none), [min, max], description.
static TABLE: [Entry<Values>; 15] = [
    // --- inputs ----------------------------------------------------------------------
    real!(input 1, "z", inputs.z, "m", "km", [,],
        "Altitude of the aerobot (connect to the aerobot's output z)"),
    real!(input 2, "dP_SP", inputs.dp_sp, "Pa", "kPa", [,],
        "SP gauge pressure of the aerobot (connect to the aerobot's output dP_SP); gates venting and pumping"),
    real!(input 3, "z_target", inputs.z_target, "m", "km", [,],
        "Target altitude (an input, so that a master or a schedule can move it)"),
    // --- parameters ------------------------------------------------------------------
    real!(param 100, "deadband", params.deadband, "m", _, [0.0,],
        "Half-width of the band around z_target the aerobot is to be kept in"),
    real!(param 101, "hold_fraction", params.hold_fraction, "1", _, [0.0, 1.0],
        "Hold band as a fraction of the deadband: a transfer starts when the predicted error leaves hold_fraction*deadband, and stops when it crosses zero"),
    real!(param 102, "lead_time", params.lead_time, "s", _, [0.0,],
        "How far ahead the altitude error is predicted from the altitude rate (the plant's lag: the vent changes buoyancy at once, the altitude follows over minutes)"),
    real!(param 103, "dP_SP_min", params.dp_sp_min, "Pa", "kPa", [,],
        "No venting at or below this SP gauge pressure (default: the aerobot's dP_vent_linear, where its vent flow vanishes)"),
    real!(param 104, "dP_SP_max", params.dp_sp_max, "Pa", "kPa", [,],
        "No pumping at or above this SP gauge pressure (default: the aerobot's SP rating dP_SP_max)"),
    real!(param 105, "max_rate", params.max_rate, "m/s", _, [0.0,],
        "A vertical rate estimate above this speed is not believed (a master's initial zero, a restart) and restarts the estimate"),
    real!(param 106, "rate_time_constant", params.rate_time_constant, "s", _, [0.0,],
        "Time constant of the first-order filter on the vertical rate estimate (seconds, not steps: the same estimate at any communication step; 0: the one-step finite difference)"),
    // --- outputs ---------------------------------------------------------------------
    real!(output 200, "pump_cmd", outputs.pump_cmd, "1", "%", [0.0, 1.0],
        "Pump command for the aerobot's input pump_cmd, 0..1 (sinks the aerobot)"),
    real!(output 201, "vent_cmd", outputs.vent_cmd, "1", "%", [0.0, 1.0],
        "Vent command for the aerobot's input vent_cmd, 0..1 (raises the aerobot)"),
    integer!(output 202, "mode", outputs.mode, [0.0, 2.0], "What the controller does: 0 hold, 1 vent, 2 pump"),
    real!(output 203, "z_rate", outputs.rate, "m/s", _, [,],
        "Estimated vertical rate of the aerobot (finite difference of z between steps, filtered with rate_time_constant)"),
    real!(output 204, "predicted_error", outputs.predicted_error, "m", _, [,],
        "Predicted altitude error z - z_target + lead_time*z_rate, what the law acts on"),
];

model_description::table_functions!(TABLE: Values, "controller FMU");

/// The outputs are the control law evaluated for the inputs at the current time
/// (`Controller::evaluate`): an input set after a communication point changes them before
/// the next step (`ModelStructure/Outputs` `dependencies`). The commands and the mode act on
/// the predicted error (z, z_target and the rate from z) and the SP gauge limits (dP_SP);
/// the rate is the filtered finite difference of z since the last step (it stays 0 until
/// the first step, with no earlier sample); the predicted error does not see dP_SP.
pub const FEEDTHROUGH: Feedthrough = Feedthrough::PerOutput(&[
    ("pump_cmd", &["z", "dP_SP", "z_target"]),
    ("vent_cmd", &["z", "dP_SP", "z_target"]),
    ("mode", &["z", "dP_SP", "z_target"]),
    ("z_rate", &["z"]),
    ("predicted_error", &["z", "z_target"]),
]);

/// The controller has no log categories beyond the fmi2 layer's.
pub const MODEL_LOG_CATEGORIES: &[LogCategory] = &[];

pub fn log_categories() -> Vec<LogCategory> {
    model_description::with_layer_log_categories(MODEL_LOG_CATEGORIES)
}

/// The model identifier (and `[lib]` name of the cdylib).
pub const MODEL_IDENTIFIER: &str = "controller";

/// A default experiment of an hour in 1 s steps: the controller is stateless but for its
/// mode and rate estimate, and 1 s is the aerobot's own output step.
pub const DEFAULT_STOP_TIME: f64 = 3600.0;
pub const DEFAULT_STEP_SIZE: f64 = 1.0;

/// The controller's model description with the start values of `values` and the GUID
/// (SHA-256 of the XML written with an empty GUID). A design point's controller
/// (`fmu-build --preset`) adds its name and description with `with_design_point`.
pub fn description(values: &Values) -> ModelDescription {
    const TEXT: &str = "Altitude hold for the variable-altitude aerobot: vents to go up, pumps to go \
down, with a deadband, hysteresis, a rate lead and the SP gauge limits (docs/controller.md)";
    ModelDescription::new(
        MODEL_IDENTIFIER,
        TEXT,
        variables(values),
        (DEFAULT_STOP_TIME, DEFAULT_STEP_SIZE, 1e-6),
    )
    .with_log_categories(MODEL_LOG_CATEGORIES)
    .with_feedthrough(FEEDTHROUGH)
    .with_guid()
}

/// The GUID of the controller FMU with the start values `values`.
pub fn guid(values: &Values) -> String {
    description(values).guid
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Causality;

    #[test]
    fn table_is_consistent() {
        model_description::check_table(table()).unwrap();
        model_description::units_used(&variables(&Values::default())).unwrap();
        FEEDTHROUGH.check(&variables(&Values::default())).unwrap();
    }

    #[test]
    fn outputs_are_named_as_the_aerobots_inputs() {
        for name in ["pump_cmd", "vent_cmd"] {
            let e = entry(name).unwrap();
            assert_eq!(e.causality, Causality::Output);
            assert_eq!((e.min, e.max), (Some(0.0), Some(1.0)));
        }
    }

    #[test]
    fn every_parameter_round_trips() {
        let mut v = Values::default();
        for e in table().iter().filter(|e| e.settable()) {
            e.set(&mut v, &model_description::Value::Real(0.25)).unwrap();
            assert_eq!(e.get(&v), model_description::Value::Real(0.25), "{}", e.name);
        }
    }
}
