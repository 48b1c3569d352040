//! Work-precision of the co-simulation stepping (docs/performance.md,
//! "Work-precision"). Run with `cargo bench -p aerobot-physics --bench work_precision`
//! (optional arguments after `--`: `quick` for three tolerances only).
//!
//! The Nevada two-hour flight in 7200 communication steps of 1 s, three cases:
//! - `builtin held`: the default flight (built-in environment, commands held);
//! - `inputs held`: the environment from the inputs (their defaults), held;
//! - `inputs changing`: the same with `E_ir_down` alternately times 1.001 and its value
//!   before every step (what a coupled master does), so every step restarts.
//!
//! For each case, relative tolerance and short-step method (DOPRI5 only, Heun 2(1),
//! Kutta 3(2): `Simulation::set_short_method`), the error of the altitude and of the ZP
//! gas temperature against a reference at `rtol = 1e-12` (DOPRI5 only, same inputs), at
//! the end and the largest over the 1 s grid; the right-hand-side evaluations of the
//! integrator per step (outputs are not read: `Simulation::step_to`); and the wall time
//! per step (one run, a loaded machine: compare within one run).

use std::sync::Arc;
use std::time::Instant;

use aerobot_physics::integrator::ShortMethod;
use aerobot_physics::simulation::Simulation;
use aerobot_physics::{EnvironmentModel, Inputs, Params};
use environment_physics::Environment;

const STEPS: usize = 7200;
const Z: usize = 0;
const TZP: usize = 10;

#[derive(Clone, Copy, PartialEq)]
enum Case {
    BuiltinHeld,
    InputsHeld,
    InputsChanging,
}

impl Case {
    fn name(self) -> &'static str {
        match self {
            Case::BuiltinHeld => "builtin held",
            Case::InputsHeld => "inputs held",
            Case::InputsChanging => "inputs changing",
        }
    }
}

struct Run {
    z: Vec<f64>,
    t_zp: Vec<f64>,
    evals_per_step: f64,
    us_per_step: f64,
}

fn fly(case: Case, rtol: f64, short: Option<ShortMethod>) -> Run {
    let mut p = Params::nevada();
    p.rtol = rtol;
    let base = Inputs::default();
    let env: Option<Arc<dyn EnvironmentModel>> = match case {
        Case::BuiltinHeld => Some(Arc::new(Environment::new(&p.site).expect("Nevada environment"))),
        _ => None,
    };
    let mut sim = Simulation::with_environment(&p, &base, 0.0, env).expect("Nevada initializes");
    sim.set_short_method(short);
    let n0 = sim.integrator().n_eval();
    let (mut z, mut t_zp) = (Vec::with_capacity(STEPS), Vec::with_capacity(STEPS));
    let mut inputs = base;
    let start = Instant::now();
    for k in 0..STEPS {
        if case == Case::InputsChanging {
            inputs.e_ir_down = if k.is_multiple_of(2) { base.e_ir_down * 1.001 } else { base.e_ir_down };
        }
        sim.step_to((k + 1) as f64, &inputs).unwrap_or_else(|e| panic!("{} rtol {rtol:e}: {e}", case.name()));
        z.push(sim.state()[Z]);
        t_zp.push(sim.state()[TZP]);
    }
    let us_per_step = start.elapsed().as_secs_f64() / STEPS as f64 * 1e6;
    let evals_per_step = (sim.integrator().n_eval() - n0) as f64 / STEPS as f64;
    Run { z, t_zp, evals_per_step, us_per_step }
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let rtols: &[f64] = if quick { &[1e-5, 1e-6, 1e-7] } else { &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9] };
    let methods: [(&str, Option<ShortMethod>); 3] =
        [("DOPRI5", None), ("Heun", Some(ShortMethod::Heun)), ("Kutta", Some(ShortMethod::Kutta))];
    println!(
        "| case | method | rtol | z error at 2 h [m] | max z error [m] | T_ZP error at 2 h [K] | max T_ZP error [K] | RHS evaluations per step | us per step |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for case in [Case::BuiltinHeld, Case::InputsHeld, Case::InputsChanging] {
        let reference = fly(case, 1e-12, None);
        println!(
            "| {} | reference DOPRI5 | 1e-12 | z = {:.6} | | T_ZP = {:.6} | | {:.3} | {:.2} |",
            case.name(),
            reference.z[STEPS - 1],
            reference.t_zp[STEPS - 1],
            reference.evals_per_step,
            reference.us_per_step
        );
        for &rtol in rtols {
            for (name, short) in methods {
                // The short step only acts after an input change.
                if case != Case::InputsChanging && short.is_some() {
                    continue;
                }
                let r = fly(case, rtol, short);
                println!(
                    "| {} | {name} | {rtol:e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {:.2} |",
                    case.name(),
                    (r.z[STEPS - 1] - reference.z[STEPS - 1]).abs(),
                    max_diff(&r.z, &reference.z),
                    (r.t_zp[STEPS - 1] - reference.t_zp[STEPS - 1]).abs(),
                    max_diff(&r.t_zp, &reference.t_zp),
                    r.evals_per_step,
                    r.us_per_step
                );
            }
        }
    }
}
