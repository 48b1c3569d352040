//! `Dopri5::resume` and `Dopri5::step_short` (docs/performance.md, "Work-precision"): a
//! short step after an input change costs 2 (Heun) or 3 (Kutta) evaluations, has the order
//! of its method, is refused with the state untouched when its estimate exceeds the
//! tolerance, and keeps the step size.

use ode::{Dopri5, ShortMethod};

use crate::oscillator;

/// Error of one short step of size h from (cos 0, -sin 0) against the exact solution.
fn one_step_error(method: ShortMethod, h: f64) -> f64 {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-3, [1e-3; 2]);
    let info = d.step_short(&mut oscillator, h, method).unwrap().expect("accepted at a loose tolerance");
    assert_eq!(d.t(), h);
    assert_eq!(info.t, h);
    let y = d.y();
    ((y[0] - h.cos()).powi(2) + (y[1] + h.sin()).powi(2)).sqrt()
}

#[test]
fn the_local_error_has_the_order_of_the_method() {
    // Local error O(h^(p+1)): halving h divides it by 2^(p+1).
    for (method, p) in [(ShortMethod::Heun, 2), (ShortMethod::Kutta, 3)] {
        let ratio = one_step_error(method, 0.02) / one_step_error(method, 0.01);
        let expected = 2f64.powi(p + 1);
        assert!((ratio / expected - 1.0).abs() < 0.05, "{method:?}: ratio {ratio}, expected {expected}");
    }
}

#[test]
fn a_short_step_costs_two_or_three_evaluations_and_ends_on_the_dense_output() {
    for (method, evals) in [(ShortMethod::Heun, 2), (ShortMethod::Kutta, 3)] {
        let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-9; 2]);
        d.integrate_to(&mut oscillator, 1.0).unwrap();
        let (h, y) = (d.h(), *d.y());
        d.resume(1.0, y);
        assert_eq!(d.h(), h, "resume keeps the proposed step");
        let n = d.n_eval();
        assert!(d.step_short(&mut oscillator, 1.001, method).unwrap().is_some());
        assert_eq!(d.n_eval() - n, evals, "{method:?}");
        assert_eq!(d.h(), h, "the DOPRI5 proposal is kept");
        assert_eq!(d.dense(1.0), y);
        assert_eq!(d.dense(1.001), *d.y());
        // The quadratic dense output lies within the step's error of the solution from y.
        let (mid, s) = (d.dense(1.0005), 0.0005f64);
        let exact = y[0] * s.cos() + y[1] * s.sin();
        assert!((mid[0] - exact).abs() < 1e-9, "{method:?}: {mid:?} against {exact}");
    }
}

#[test]
fn a_refused_short_step_leaves_the_state_and_keeps_its_first_evaluation() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-10, [1e-12; 2]);
    let n = d.n_eval();
    // One second of a unit oscillator is far too long for Heun at 1e-10.
    assert_eq!(d.step_short(&mut oscillator, 1.0, ShortMethod::Heun).unwrap(), None);
    assert_eq!(d.n_eval() - n, 2);
    assert_eq!((d.t(), *d.y()), (0.0, [1.0, 0.0]));
    assert_eq!(d.n_reject(), 1);
    // The DOPRI5 step that follows reuses f(t, y): HINIT's one evaluation plus 6 stages.
    let n = d.n_eval();
    d.step(&mut oscillator, 1.0).unwrap();
    assert_eq!(d.n_eval() - n, 7);
}

#[test]
fn a_short_step_never_starts_from_an_invalid_target() {
    let mut d = Dopri5::new(1.0, [1.0, 0.0], 1e-6, [1e-9; 2]);
    assert!(d.step_short(&mut oscillator, 1.0, ShortMethod::Kutta).is_err());
    assert!(d.step_short(&mut oscillator, 0.5, ShortMethod::Kutta).is_err());
    assert_eq!(d.n_eval(), 0);
}
