//! # controller: the aerobot's altitude hold behind the generic FMI 2.0 layer
//!
//! The FMU's shared library (`controller.so`). No control logic and no C here: the law is
//! `controller-physics`, the C ABI and the FMI state machine are `fmi2`, the variables are
//! the table of `controller-variables`. This crate binds them:
//!
//! - start values: the built-in defaults (the limits of the model's default aerobot), or
//!   a design point's ratings that `fmu-build --preset` baked into
//!   `resources/start-values.bin` (the XML's start values and GUID follow the same values);
//! - the outputs are a direct function of the inputs at the current time and of the state
//!   committed at the last step ([`Controller::evaluate`]): a master that sets `z` and
//!   reads `vent_cmd` at the same time gets the command for that altitude, also in
//!   initialization mode and at time 0 (valid commands before the first step);
//! - `fmi2DoStep` commits the update at the step's start time (mode, rate estimate); the
//!   outputs read after it, before any input is set, are those committed commands (a
//!   Jacobi master reads them so), not an evaluation of the old inputs at the new time;
//! - a value that is not a finite number, or a parameter outside its range, is an error
//!   naming the variable and the value; inconsistent parameters (dP_SP_min >= dP_SP_max,
//!   deadband 0) are refused at fmi2ExitInitializationMode by name.

use std::path::Path;
use std::sync::Arc;

use controller_physics::{Controller, Values};
use controller_variables as table;
use fmi2::{DesignCache, Experiment, Fmi2Model, InstantiateContext, Logger, SetOutcome, Step, StepOutcome};
use fmi2::{Table, TableModel};
use model_description::{Entry, LogCategory, Value, Variable};
use serde::{Deserialize, Serialize};

/// The start values (a design point's ratings baked in `resources/start-values.bin` by
/// `fmu-build --preset`, else the built-in defaults), their variables and GUID.
type Design = fmi2::Design<Values>;

/// The variable table, and the designs by resources directory, built once per process and
/// released on unload (fmi2's `release_process_caches`).
static TABLE: Table<Values> = Table::new(table::table);
static DESIGNS: DesignCache<Design> = DesignCache::new();

fn design(resources: Option<&Path>) -> Result<Arc<Design>, String> {
    DESIGNS.get(resources, |resources| {
        let defaults = fmi2::start_values::read(resources, |v: &Values| v.params.check())?;
        let md = table::description(&defaults);
        Ok(Design::new(defaults, md, ()))
    })
}

/// What a saved FMU state holds: every value, the committed law state and the time.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ControllerState {
    values: Values,
    law: Controller,
    t: f64,
    /// An input was set since the last step: the outputs are evaluated for it at `t`;
    /// otherwise they are the commands the last step committed (held over the step).
    fresh_inputs: bool,
}

pub struct ControllerFmu {
    state: ControllerState,
    /// The start values (restored by fmi2Reset), variables and GUID (shared by the
    /// process's instances of the FMU).
    design: Arc<Design>,
}

impl TableModel for ControllerFmu {
    type Values = Values;

    const TABLE: &'static Table<Values> = &TABLE;

    fn values(&self) -> &Values {
        &self.state.values
    }

    fn update_outputs(&mut self, _row: usize) -> Result<(), String> {
        if self.state.fresh_inputs {
            let s = &mut self.state;
            s.values.outputs = s.law.evaluate(&s.values.params, s.t, &s.values.inputs)?;
        }
        Ok(())
    }

    fn write(&mut self, e: &'static Entry<Values>, value: Value) -> Result<SetOutcome, String> {
        e.set(&mut self.state.values, &value)?;
        self.state.fresh_inputs = true;
        Ok(SetOutcome::Ok)
    }
}

impl ControllerFmu {
    fn fresh(defaults: &Values) -> ControllerState {
        ControllerState { values: defaults.clone(), law: Controller::new(), t: 0.0, fresh_inputs: true }
    }

    fn new(design: Arc<Design>) -> Self {
        ControllerFmu { state: Self::fresh(&design.defaults), design }
    }
}

impl Fmi2Model for ControllerFmu {
    type State = ControllerState;

    fn guid(resources: Option<&Path>) -> Result<String, String> {
        Ok(design(resources)?.guid.clone())
    }

    fn log_categories() -> &'static [LogCategory] {
        table::MODEL_LOG_CATEGORIES
    }

    fn release_process_caches() {
        TABLE.release();
        DESIGNS.release();
    }

    fn instantiate(ctx: &InstantiateContext<'_>, _log: &mut Logger<'_>) -> Result<Self, String> {
        Ok(Self::new(design(ctx.resources.as_deref())?))
    }

    fn variables(&self) -> &[Variable] {
        &self.design.variables
    }

    fmi2::table_get_set!();

    fn setup_experiment(&mut self, exp: &Experiment, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state.t = exp.start_time;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state.values.params.check()
    }

    fn do_step(&mut self, step: &Step, _log: &mut Logger<'_>) -> StepOutcome {
        let s = &mut self.state;
        // The commands over [t, t_end] are those for the inputs at t (zero-order hold).
        match s.law.update(&s.values.params, step.t, &s.values.inputs) {
            Ok(o) => {
                s.values.outputs = o;
                s.t = step.t_end;
                s.fresh_inputs = false;
                StepOutcome::Ok
            }
            Err(e) => StepOutcome::Error(e),
        }
    }

    fn reset(&mut self, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state = Self::fresh(&self.design.defaults);
        Ok(())
    }

    fn get_state(&self) -> Self::State {
        self.state.clone()
    }

    fn set_state(&mut self, state: &Self::State) {
        self.state = state.clone();
    }

    fn serialize_state(state: &Self::State, out: &mut Vec<u8>) {
        if let Ok(bytes) = postcard::to_stdvec(state) {
            out.extend_from_slice(&bytes);
        }
    }

    fn deserialize_state(bytes: &[u8]) -> Result<Self::State, String> {
        postcard::from_bytes(bytes).map_err(|e| format!("the saved controller state is corrupt: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Access;

    #[test]
    fn every_table_entry_is_dispatched() {
        for e in table::table() {
            let got = e.get(&Values::default());
            match (e.access, got) {
                (Access::Real { .. }, Value::Real(_)) | (Access::Integer { .. }, Value::Integer(_)) => {}
                (_, g) => panic!("{}: accessor of type {:?} returned {g:?}", e.name, e.var_type()),
            }
        }
    }

    fn vr(name: &str) -> u32 {
        table::entry(name).unwrap().value_reference
    }

    /// A fresh instance with the inputs z, dP_SP and z_target set.
    fn with_inputs(z: f64, dp_sp: f64, z_target: f64) -> ControllerFmu {
        let mut c = ControllerFmu::new(design(None).unwrap());
        for (name, x) in [("z", z), ("dP_SP", dp_sp), ("z_target", z_target)] {
            c.set_real(vr(name), x).unwrap();
        }
        c
    }

    #[test]
    fn baked_ratings_are_the_start_values_and_make_the_guid() {
        let root = std::env::temp_dir().join(format!("controller-start-values-{}", std::process::id()));
        let bake = |name: &str, values: &Values| {
            let dir = root.join(name);
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join(fmi2::start_values::FILE), fmi2::start_values::encode(values)).unwrap();
            dir
        };
        let mut values = Values::default();
        values.params.dp_sp_max = 30_000.0;
        let dir = bake("venus", &values);
        let mut c = ControllerFmu::new(design(Some(&dir)).unwrap());
        assert_eq!(c.get_real(vr("dP_SP_max")).unwrap(), 30_000.0);
        assert_eq!(ControllerFmu::guid(Some(&dir)).unwrap(), table::guid(&values));
        assert_ne!(ControllerFmu::guid(Some(&dir)).unwrap(), ControllerFmu::guid(None).unwrap());
        // Baked values are checked as the parameters are at initialization.
        values.params.deadband = 0.0;
        let e = design(Some(&bake("bad", &values))).err().unwrap();
        assert!(e.contains("deadband"), "{e}");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn non_finite_input_is_refused_by_name() {
        let mut c = ControllerFmu::new(design(None).unwrap());
        let e = c.set_real(vr("z"), f64::NAN).unwrap_err();
        assert!(e.starts_with("z = NaN"), "{e}");
    }

    #[test]
    fn after_a_step_the_committed_commands_are_read() {
        let mut c = with_inputs(900.0, 1000.0, 1000.0);
        let before = c.get_real(vr("vent_cmd")).unwrap();
        let s = &mut c.state;
        let o = s.law.update(&s.values.params, 0.0, &s.values.inputs).unwrap();
        s.values.outputs = o;
        s.t = 1.0;
        s.fresh_inputs = false;
        assert_eq!(c.get_real(vr("vent_cmd")).unwrap(), before);
        assert_eq!(c.get_real(vr("z_rate")).unwrap(), 0.0);
    }

    #[test]
    fn outputs_follow_the_inputs_before_the_first_step() {
        let mut c = with_inputs(500.0, 1000.0, 1000.0);
        assert_eq!(c.get_real(vr("vent_cmd")).unwrap(), 1.0);
        assert_eq!(c.get_real(vr("pump_cmd")).unwrap(), 0.0);
    }
}

fmi2::export_fmi2!(ControllerFmu);
