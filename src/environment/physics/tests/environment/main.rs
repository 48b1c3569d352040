//! The aerobot model flown through this environment, and the environment's own contracts:
//! one test binary, one module per area; the fixtures they share are here.

mod flight;
mod no_alloc;
mod release;

use std::sync::Arc;

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};
use environment_physics::{Environment, Params as EnvParams};

// no_alloc counts the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

/// The Venus preset, read with the model's preset format.
fn venus() -> (Params, Inputs) {
    let v = testkit::preset("venus", aerobot_physics::preset::Preset::from_toml).values;
    (v.params, v.inputs)
}

/// `p`'s built-in environment (its site's planet, launch place and time, winds).
fn builtin(p: &Params) -> Environment {
    Environment::new(&EnvParams::of_aerobot(p)).expect("the aerobot's built-in environment")
}

/// A run of `p` from `inputs` with its built-in environment evaluated inside the model's
/// right-hand side (what the FMU does with `environment = builtin`).
fn with_builtin(p: &Params, inputs: &Inputs) -> Simulation {
    Simulation::with_environment(p, inputs, 0.0, Some(Arc::new(builtin(p)))).expect("the aerobot initializes")
}
