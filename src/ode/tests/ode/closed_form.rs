//! Accuracy against closed-form solutions, convergence order, dense output.

use ode::{Dopri5, Options};

use crate::Res;

fn decay(lambda: f64) -> impl FnMut(f64, &[f64; 1], &mut [f64; 1]) -> Res {
    move |_t, y, dy| {
        dy[0] = -lambda * y[0];
        Ok(())
    }
}

/// y'' = −ω² y as (y, y').
fn oscillator(omega: f64) -> impl FnMut(f64, &[f64; 2], &mut [f64; 2]) -> Res {
    move |_t, y, dy| {
        dy[0] = y[1];
        dy[1] = -omega * omega * y[0];
        Ok(())
    }
}

#[test]
fn exponential_decay_meets_tolerance() {
    for &rtol in &[1e-4, 1e-6, 1e-8, 1e-10] {
        let mut d = Dopri5::new(0.0, [1.0], rtol, [rtol * 1e-3]);
        let y = d.integrate_to(&mut decay(2.0), 3.0).unwrap();
        let exact = (-6.0f64).exp();
        let rel = (y[0] - exact).abs() / exact;
        eprintln!(
            "decay rtol {rtol:e}: rel err {rel:.3e}, {} steps, {} rejected",
            d.n_accept(),
            d.n_reject()
        );
        assert!(rel < 20.0 * rtol, "rtol {rtol}: relative error {rel}");
        // And not absurdly over-resolved: the error is within a few decades of rtol.
        assert!(rel > 1e-4 * rtol || rel < 1e-14, "rtol {rtol}: suspiciously small error {rel}");
        assert_eq!(d.t(), 3.0);
        // FSAL: 6 evaluations per attempt, plus k1 at start and one in HINIT.
        assert_eq!(d.n_eval(), 6 * (d.n_accept() + d.n_reject()) + 2);
    }
}

#[test]
fn harmonic_oscillator_many_periods() {
    let omega = 2.0 * std::f64::consts::PI; // period 1
    let periods = 200.0;
    let rtol = 1e-10;
    let mut d = Dopri5::new(0.0, [1.0, 0.0], rtol, [1e-12; 2]);
    let mut f = oscillator(omega);
    let mut max_err: f64 = 0.0;
    while d.t() < periods {
        d.step(&mut f, periods).unwrap();
        let t = d.t();
        let e0 = (d.y()[0] - (omega * t).cos()).abs();
        let e1 = (d.y()[1] + omega * (omega * t).sin()).abs() / omega;
        max_err = max_err.max(e0).max(e1);
    }
    assert_eq!(d.t(), periods);
    // Global error grows ~linearly with the number of periods; 200 periods at rtol 1e-10.
    eprintln!("oscillator 200 periods: max err {max_err:.3e}, {} steps", d.n_accept());
    assert!(max_err < 2e-7, "max error {max_err}");
    assert!(max_err > 1e-12, "error {max_err} too small to be believable for DOPRI5 at rtol 1e-10");
    // Energy drift.
    let energy = d.y()[0].powi(2) + (d.y()[1] / omega).powi(2);
    assert!((energy - 1.0).abs() < 2e-7, "energy {energy}");
}

#[test]
fn global_error_converges_with_rtol() {
    // Tolerance proportionality: a 100x tighter rtol must give a much smaller error.
    let omega = 1.0;
    let t_end = 10.0;
    let mut errs = Vec::new();
    for k in 0..4 {
        let rtol = 1e-4 * 0.01f64.powi(k);
        let mut d = Dopri5::new(0.0, [1.0, 0.0], rtol, [rtol; 2]);
        let y = d.integrate_to(&mut oscillator(omega), t_end).unwrap();
        errs.push((y[0] - t_end.cos()).abs().max((y[1] + t_end.sin()).abs()));
    }
    eprintln!("rtol 1e-4..1e-10 errors {errs:?}");
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        // Ideal is 100; DOPRI5's error per unit step ~ rtol, so ratio in [20, 500].
        assert!(ratio > 20.0 && ratio < 500.0, "errors {errs:?}");
    }
}

/// Constant step: fac_min = fac_max = 1 and huge tolerances so every step is accepted.
fn fixed_step_options<const N: usize>(h: f64) -> Options<N> {
    let mut o = Options::scalar(1e6, 1e6);
    o.h_init = h;
    o.fac_min = 1.0;
    o.fac_max = 1.0;
    o
}

#[test]
fn fixed_step_global_error_is_fifth_order() {
    let omega = 1.0;
    let t_end = 4.0;
    let mut errs = Vec::new();
    for &n in &[10usize, 20, 40, 80] {
        let h = t_end / n as f64;
        let mut d = Dopri5::with_options(0.0, [1.0, 0.0], fixed_step_options(h));
        let mut f = oscillator(omega);
        d.integrate_to(&mut f, t_end).unwrap();
        assert_eq!(d.n_reject(), 0);
        assert!(d.n_accept() as usize >= n && d.n_accept() as usize <= n + 1);
        let y = d.y();
        errs.push((y[0] - t_end.cos()).abs().max((y[1] + t_end.sin()).abs()));
    }
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        eprintln!("fixed-step observed order {order:.3}");
        assert!((order - 5.0).abs() < 0.35, "observed order {order}, errors {errs:?}");
    }
}

#[test]
fn fixed_step_local_error_estimate_matches_truth() {
    // The embedded estimate is the 4th-order solution's local error, O(h^5): halving h
    // must divide it by ~32.
    let mut last = None;
    for k in 0..4 {
        let h = 0.4 / 2f64.powi(k);
        let mut d = Dopri5::with_options(0.0, [1.0], fixed_step_options(h));
        let info = d.step(&mut decay(1.0), f64::INFINITY).unwrap();
        assert_eq!(info.h, h);
        // err is scaled by sk = 1e6 + 1e6 * |y|, undo it.
        let est = info.err * (1e6 + 1e6 * 1.0);
        if let Some(prev) = last {
            let r: f64 = prev / est;
            eprintln!("error-estimate order {:.3}", r.log2());
            assert!((r.log2() - 5.0).abs() < 0.3, "ratio {r}");
        }
        last = Some(est);
    }
}

#[test]
fn dense_output_between_steps_matches_closed_form() {
    let omega = 1.0;
    let rtol = 1e-8;
    let mut d = Dopri5::new(0.0, [1.0, 0.0], rtol, [1e-10; 2]);
    let mut f = oscillator(omega);
    let mut max_err: f64 = 0.0;
    let mut steps = 0;
    while d.t() < 20.0 {
        d.step(&mut f, 20.0).unwrap();
        steps += 1;
        // Endpoints bit-exact.
        assert_eq!(d.dense(d.t()), *d.y());
        assert_eq!(d.dense(d.t_prev()), *d.y_prev());
        for j in 1..10 {
            let t = d.t_prev() + (d.t() - d.t_prev()) * j as f64 / 10.0;
            let y = d.dense(t);
            max_err = max_err.max((y[0] - t.cos()).abs()).max((y[1] + t.sin()).abs());
        }
    }
    assert!(steps > 20, "{steps} steps");
    // Dense output is 4th order; with rtol 1e-8 it must still be within ~1e-7.
    eprintln!("dense max err {max_err:.3e} over {steps} steps");
    assert!(max_err < 1e-7, "dense error {max_err}");
}

#[test]
fn dense_output_is_fourth_order_within_a_step() {
    // Interpolation error at mid-step of one fixed step scales like h^5 (local order 5).
    let mut prev: Option<f64> = None;
    for k in 0..4 {
        let h = 0.8 / 2f64.powi(k);
        let mut d = Dopri5::with_options(0.0, [1.0, 0.0], fixed_step_options(h));
        d.step(&mut oscillator(1.0), f64::INFINITY).unwrap();
        let tm = 0.37 * h;
        let y = d.dense(tm);
        let e = (y[0] - tm.cos()).abs().max((y[1] + tm.sin()).abs());
        if let Some(p) = prev {
            let order = (p / e).log2();
            eprintln!("dense local order {order:.3}");
            assert!(order > 4.6 && order < 5.6, "order {order}");
        }
        prev = Some(e);
    }
}

#[test]
fn dense_output_clamps_and_try_dense_rejects_outside() {
    let mut d = Dopri5::new(0.0, [1.0], 1e-6, [1e-9]);
    let mut f = decay(1.0);
    d.step(&mut f, 10.0).unwrap();
    assert_eq!(d.dense(d.t() + 1.0), *d.y());
    assert_eq!(d.dense(-1.0), *d.y_prev());
    assert_eq!(d.dense(f64::NAN), *d.y_prev());
    let e = d.try_dense(d.t() + 1.0).unwrap_err();
    assert_eq!(e.name, "t");
    assert!(d.try_dense(0.5 * d.t()).is_ok());
}

#[test]
fn van_der_pol_mu1_meets_tolerance_vs_tight_self_reference() {
    // Non-stiff Van der Pol (mu = 1): loose solution vs. a 1e-13 solution of the same code.
    // (An independent DOP853 reference is in the module `reference`.)
    let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| -> Res {
        dy[0] = y[1];
        dy[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    };
    let mut r = Dopri5::new(0.0, [2.0, 0.0], 1e-13, [1e-13; 2]);
    let yr = r.integrate_to(&mut f, 20.0).unwrap();
    for &rtol in &[1e-5, 1e-7, 1e-9] {
        let mut d = Dopri5::new(0.0, [2.0, 0.0], rtol, [rtol; 2]);
        let y = d.integrate_to(&mut f, 20.0).unwrap();
        let e = (y[0] - yr[0]).abs().max((y[1] - yr[1]).abs());
        eprintln!("vdp rtol {rtol:e}: err {e:.3e}");
        assert!(e < 200.0 * rtol, "rtol {rtol}: error {e}");
    }
}
