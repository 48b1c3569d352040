//! Co-simulation stepping (docs/requirements.md section 7): outputs computed when asked for,
//! and one short low-order step after an input change (docs/performance.md,
//! "Work-precision").

use aerobot_physics::integrator::ShortMethod;
use aerobot_physics::simulation::{Simulation, DEFAULT_SHORT_METHOD};
use aerobot_physics::{Inputs, Params};

/// `E_ir_down` alternately times 1.001 and its value, before every step of 1 s.
fn changing(base: &Inputs, k: usize) -> Inputs {
    Inputs { e_ir_down: if k.is_multiple_of(2) { base.e_ir_down * 1.001 } else { base.e_ir_down }, ..*base }
}

#[test]
fn step_to_then_the_outputs_is_do_step_bit_for_bit() {
    let base = Inputs::default();
    let mut a = Simulation::new(&Params::nevada(), &base, 0.0).expect("Nevada initializes");
    let mut b = a.clone();
    for k in 0..600 {
        let inputs = if k >= 300 { changing(&base, k) } else { base };
        let t = (k + 1) as f64;
        let ra = a.do_step(t, &inputs).expect("do_step");
        let rb = b.step_to(t, &inputs).expect("step_to");
        assert_eq!(ra, rb, "report at {t} s");
        // read only every 7th step: the outputs do not depend on when they are read
        if k % 7 == 0 || k == 599 {
            assert_eq!(a.outputs(), b.try_outputs().expect("outputs"), "at {t} s");
        }
    }
    assert_eq!(a.state(), b.state());
}

/// Flies 30 min with `E_ir_down` changing before every 1 s step; returns the altitude and
/// the ZP gas temperature at the end and the evaluations per step.
fn fly(rtol: f64, short: Option<ShortMethod>) -> (f64, f64, f64) {
    let base = Inputs::default();
    let mut p = Params::nevada();
    p.rtol = rtol;
    let mut sim = Simulation::new(&p, &base, 0.0).expect("Nevada initializes");
    sim.set_short_method(short);
    let n0 = sim.integrator().n_eval();
    let steps = 1800;
    for k in 0..steps {
        sim.step_to((k + 1) as f64, &changing(&base, k)).expect("step");
    }
    let y = sim.state();
    (y[0], y[10], (sim.integrator().n_eval() - n0) as f64 / steps as f64)
}

#[test]
fn short_steps_after_input_changes_are_cheaper_and_as_accurate_as_dopri5() {
    assert_eq!(DEFAULT_SHORT_METHOD, Some(ShortMethod::Kutta));
    let (z_ref, t_ref, _) = fly(1e-11, None);
    let (z_d, t_d, n_d) = fly(1e-6, None);
    let (z_k, t_k, n_k) = fly(1e-6, DEFAULT_SHORT_METHOD);
    let (z_h, t_h, n_h) = fly(1e-6, Some(ShortMethod::Heun));
    // DOPRI5 restarts with a full step (7 evaluations) after every change; the short
    // steps cost 3 (Kutta) or 2 (Heun, more often refused), plus DOPRI5 where refused.
    assert!(n_d > 6.9, "DOPRI5: {n_d} evaluations per step");
    assert!(n_k < 3.5, "Kutta: {n_k} evaluations per step");
    assert!(n_h < 3.5, "Heun: {n_h} evaluations per step");
    // Within the DOPRI5 error at the same tolerance, or 1 mm and 1e-4 K.
    let (ez_d, et_d) = ((z_d - z_ref).abs(), (t_d - t_ref).abs());
    for (name, z, t) in [("Kutta", z_k, t_k), ("Heun", z_h, t_h)] {
        let (ez, et) = ((z - z_ref).abs(), (t - t_ref).abs());
        assert!(ez <= ez_d.max(1e-3), "{name}: z error {ez:e} m, DOPRI5 {ez_d:e} m");
        assert!(et <= et_d.max(1e-4), "{name}: T_ZP error {et:e} K, DOPRI5 {et_d:e} K");
    }
}
