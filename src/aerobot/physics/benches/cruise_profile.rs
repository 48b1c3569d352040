//! A fixed workload for instruction counting (`valgrind --tool=callgrind`), which repeats
//! on a shared, noisy machine where wall-clock timings do not: the Nevada default flight
//! advanced one hour with 1 s steps (not counted), then `STEPS` communication steps of
//! `DT` seconds in [`measured`] (counted with `--toggle-collect='*measured*'`).
//!
//! ```text
//! cargo bench -p aerobot-physics --bench cruise_profile --no-run
//! valgrind --tool=callgrind --toggle-collect='*measured*' <bench binary> [STEPS [DT [MODE]]]
//! ```
//!
//! MODE `same` (default) holds the inputs; `drift` changes the direct solar irradiance by
//! 0.01 W/m2 every step, which forces the integrator restart at every communication point;
//! `same+get`, `drift+get` also read the outputs after every step. The steps are the FMU's
//! (`Simulation::step_to`, outputs computed only when read).
//! benches/callgrind.sh runs it and prints instructions per step. Without valgrind it just
//! runs (and prints the internal steps taken), so `cargo bench` runs it as a smoke test.

use std::hint::black_box;

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

#[inline(never)]
fn measured(sim: &mut Simulation, steps: usize, dt: f64, drift: bool, get: bool) -> u64 {
    let t0 = sim.time();
    let mut inputs = Inputs::default();
    let mut internal = 0u64;
    for k in 1..=steps {
        if drift {
            inputs.e_solar_direct = Inputs::default().e_solar_direct + 0.01 * k as f64;
        }
        let report = sim.step_to(t0 + k as f64 * dt, black_box(&inputs)).expect("cruise step");
        internal += report.internal_steps as u64;
        if get {
            black_box(sim.try_outputs().expect("cruise outputs"));
        }
    }
    internal
}

fn main() {
    // `cargo bench` passes `--bench`; take only the positional arguments.
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let steps: usize = args.first().map_or(1000, |s| s.parse().expect("STEPS: a count"));
    let dt: f64 = args.get(1).map_or(1.0, |s| s.parse().expect("DT: seconds"));
    let (drift, get) = match args.get(2).map(String::as_str) {
        None | Some("same") => (false, false),
        Some("drift") => (true, false),
        Some("same+get") => (false, true),
        Some("drift+get") => (true, true),
        Some(m) => panic!("MODE = {m}: expected same, drift, same+get or drift+get"),
    };
    let inputs = Inputs::default();
    let mut sim = Simulation::new(&Params::nevada(), &inputs, 0.0).expect("Nevada defaults initialize");
    for k in 1..=3600 {
        sim.do_step(k as f64, &inputs).expect("ascent step");
    }
    let internal = measured(&mut sim, steps, dt, drift, get);
    println!(
        "cruise_profile: {steps} steps of {dt} s ({}): {internal} internal steps, t = {} s, z = {:.1} m",
        if drift { "an input changes every step" } else { "inputs unchanged" },
        sim.time(),
        sim.outputs().z
    );
}
