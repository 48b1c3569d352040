//! The aerobot model through its public API: one test binary, one module per area; the
//! fixtures several areas use are here.

mod atmosphere;
mod design_range;
mod environment_flight;
mod environment_release;
mod external_convection;
mod extremes;
mod no_alloc;
mod properties;
mod shape_start;
mod simulation;
mod step_budget;
mod stepping;
mod table_widening;
mod thermal_init;
mod venus_design;
mod zp_superpressure;

use std::sync::Arc;

use aerobot_physics::environment::EnvironmentModel;
use aerobot_physics::simulation::{ModelError, Simulation};
use aerobot_physics::{EnvironmentSource, Inputs, Params};
use environment_physics::Environment;

// no_alloc counts the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

/// `presets/<name>.toml`, read with the model's preset format (`aerobot_physics::preset`;
/// the FMU's loader adds the variable table's range checks, tested in `aerobot-variables`).
fn preset(name: &str) -> (Params, Inputs) {
    let v = testkit::preset(name, aerobot_physics::preset::Preset::from_toml).values;
    (v.params, v.inputs)
}

/// `p`'s built-in environment (its site's planet, launch place and time, winds).
fn builtin(p: &Params) -> Arc<dyn EnvironmentModel> {
    Arc::new(Environment::new(&p.site).expect("the preset's environment"))
}

/// The simulation the FMU builds for `p`: with its built-in environment, if it has one.
fn simulation(p: &Params, i: &Inputs) -> Result<Simulation, ModelError> {
    let env = match p.environment {
        EnvironmentSource::Builtin => Some(builtin(p)),
        EnvironmentSource::Inputs => None,
    };
    Simulation::with_environment(p, i, 0.0, env)
}
