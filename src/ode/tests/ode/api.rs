//! Stepping contract: exact landing, restart, cut/event location, error paths, counters.

use ode::{Dopri5, IntegratorError, Options};

use crate::{lorenz, oscillator, oscillator_with, Res};

/// Everything `step` promises not to touch on failure.
#[derive(Debug, PartialEq)]
struct Snapshot<const N: usize> {
    t: u64,
    y: [u64; N],
    t_prev: u64,
    y_prev: [u64; N],
    dense_mid: [u64; N],
    n_accept: u64,
}

fn snap<const N: usize>(d: &Dopri5<N>) -> Snapshot<N> {
    let mid = 0.5 * (d.t_prev() + d.t());
    Snapshot {
        t: d.t().to_bits(),
        y: d.y().map(f64::to_bits),
        t_prev: d.t_prev().to_bits(),
        y_prev: d.y_prev().map(f64::to_bits),
        dense_mid: d.dense(mid).map(f64::to_bits),
        n_accept: d.n_accept(),
    }
}

#[test]
fn integrate_to_lands_exactly_on_awkward_times() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-8, [1e-10; 2]);
    let mut f = oscillator;
    let mut t_end = 0.0;
    for k in 1..=50 {
        // Communication points with rounding noise: 0.1*k accumulated.
        t_end += 0.1;
        let y = d.integrate_to(&mut f, t_end).unwrap();
        assert_eq!(d.t().to_bits(), t_end.to_bits(), "k = {k}");
        assert_eq!(y, *d.y());
    }
    let t_end2 = 1.0 / 3.0 + 5.0;
    d.integrate_to(&mut f, t_end2).unwrap();
    assert_eq!(d.t(), t_end2);
    // t_end == t is a no-op.
    let before = snap(&d);
    let n = d.n_eval();
    d.integrate_to(&mut f, t_end2).unwrap();
    assert_eq!(snap(&d), before);
    assert_eq!(d.n_eval(), n);
}

#[test]
fn step_never_passes_t_max_and_reports_landing() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-8; 2]);
    let mut f = oscillator;
    let t_max = 0.123456789;
    let mut landed = false;
    for _ in 0..1000 {
        let info = d.step(&mut f, t_max).unwrap();
        assert!(info.t <= t_max);
        assert_eq!(info.t, d.t());
        assert_eq!(info.t_prev, d.t_prev());
        if info.reached_t_max {
            assert_eq!(d.t(), t_max);
            landed = true;
            break;
        }
    }
    assert!(landed);
    // No further step to t_max possible.
    match d.step(&mut f, t_max) {
        Err(IntegratorError::InvalidInput(e)) => assert_eq!(e.name, "t_max"),
        other => panic!("expected InvalidInput(t_max), got {other:?}"),
    }
    // Infinity is allowed and the step is the proposed one (exactly h()).
    let h = d.h();
    let info = d.step(&mut f, f64::INFINITY).unwrap();
    assert!(!info.reached_t_max);
    assert!(info.h <= h);
}

#[test]
fn short_communication_steps_do_not_shrink_the_step_size() {
    // Co-simulation with communication step 1e-3 on a smooth problem: each doStep lands on
    // its end point with one short step; the proposal must survive.
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-8; 2]);
    let mut f = oscillator;
    d.integrate_to(&mut f, 1.0).unwrap();
    let h_free = d.h();
    assert!(h_free > 0.05, "h {h_free}");
    let mut t = 1.0;
    for _ in 0..100 {
        t += 1e-3;
        d.integrate_to(&mut f, t).unwrap();
    }
    assert!(d.h() >= h_free * 0.5, "h shrank from {h_free} to {}", d.h());
}

#[test]
fn one_call_and_many_calls_agree() {
    let y0 = [1.0, 1.0, 1.0];
    let rtol = 1e-10;
    let mut a = Dopri5::new(0.0, y0, rtol, [1e-10; 3]);
    let ya = a.integrate_to(&mut lorenz, 2.0).unwrap();
    let mut b = Dopri5::new(0.0, y0, rtol, [1e-10; 3]);
    for k in 1..=200 {
        b.integrate_to(&mut lorenz, k as f64 * 0.01).unwrap();
    }
    assert_eq!(b.t(), 2.0);
    let yb = *b.y();
    let scale = ya.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..3 {
        let e = (ya[i] - yb[i]).abs() / scale;
        // Lorenz amplifies perturbations ~e^(0.9 t); at t=2 still well within 1e-7.
        assert!(e < 1e-7, "component {i}: {} vs {}", ya[i], yb[i]);
    }
    // ...but they are different computations.
    assert_ne!(ya, yb);
}

#[test]
fn restart_after_discontinuity_keeps_step_hint() {
    // y' = u with u piecewise constant: +1 on [0,1), −2 on [1,2]. y(2) = 1 − 2 = −1 exactly
    // (DOPRI5 integrates constants exactly).
    let mut u = 1.0;
    let mut d = Dopri5::new(0.0, [0.0, 0.0], 1e-8, [1e-10; 2]);
    let mut f = |t: f64, _y: &[f64; 2], dy: &mut [f64; 2]| -> Res {
        dy[0] = u;
        dy[1] = t; // y1 = t²/2, smooth, to keep the controller busy
        Ok(())
    };
    d.integrate_to(&mut f, 1.0).unwrap();
    let h_before = d.h();
    let evals = d.n_eval();
    let y = *d.y();
    u = -2.0;
    let mut f = |t: f64, _y: &[f64; 2], dy: &mut [f64; 2]| -> Res {
        dy[0] = u;
        dy[1] = t;
        Ok(())
    };
    d.restart(1.0, y);
    assert_eq!(d.t_prev(), 1.0);
    assert_eq!(d.dense(0.5), y);
    assert_eq!(d.h(), h_before);
    let info = d.step(&mut f, 2.0).unwrap();
    // First step after restart: 1 FSAL evaluation + 6 stages; HINIT did not run.
    assert_eq!(d.n_eval() - evals, 7 + 6 * info.rejected as u64);
    assert!(info.h <= h_before);
    d.integrate_to(&mut f, 2.0).unwrap();
    assert!((d.y()[0] + 1.0).abs() < 1e-14, "{}", d.y()[0]);
    assert!((d.y()[1] - 2.0).abs() < 1e-13, "{}", d.y()[1]);
}

#[test]
fn restart_without_hint_runs_hinit() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-8; 2]);
    assert_eq!(d.h(), 0.0);
    d.step(&mut oscillator, 1.0).unwrap();
    assert_eq!(d.n_eval(), 1 + 1 + 6 * (1 + d.n_reject()));
}

#[test]
fn bouncing_ball_event_location_with_cut() {
    // Ball: x'' = −g, x(0) = 1, bounce with restitution e at x = 0. Impact times in closed
    // form: t1 = √(2/g), then each flight lasts 2 v_k / g with v_{k+1} = e v_k.
    let g = 9.81;
    let e = 0.8;
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-10, [1e-12; 2]);
    let mut f = |_t: f64, _y: &[f64; 2], dy: &mut [f64; 2]| -> Res {
        dy[0] = _y[1];
        dy[1] = -g;
        Ok(())
    };
    let mut t_exact = (2.0f64 / g).sqrt();
    let mut v = g * t_exact;
    for bounce in 0..5 {
        loop {
            d.step(&mut f, 10.0).unwrap();
            if d.y()[0] < 0.0 {
                break;
            }
        }
        // Bisection on the dense output (the caller's job).
        let (mut lo, mut hi) = (d.t_prev(), d.t());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if d.dense(mid)[0] > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        d.cut(hi).unwrap();
        assert_eq!(d.t(), hi);
        // Dense output still valid on the shortened step.
        assert!(d.try_dense(0.5 * (d.t_prev() + hi)).is_ok());
        assert!(d.try_dense(hi + 1e-9).is_err());
        assert!((d.t() - t_exact).abs() < 1e-9, "bounce {bounce}: {} vs {t_exact}", d.t());
        let y = *d.y();
        assert!((y[1] + v).abs() < 1e-8, "bounce {bounce}: v {} vs {}", y[1], -v);
        d.restart(d.t(), [0.0, -e * y[1]]);
        v *= e;
        t_exact += 2.0 * v / g;
    }
}

#[test]
fn cut_rejects_times_outside_the_last_step() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-8; 2]);
    d.step(&mut oscillator, 10.0).unwrap();
    let t = d.t();
    assert_eq!(d.cut(t + 1e-3).unwrap_err().name, "t_c");
    assert!(d.cut(-1.0).is_err());
    assert!(d.cut(f64::NAN).is_err());
    assert_eq!(d.t(), t);
    let msg = d.cut(-1.0).unwrap_err().to_string();
    assert!(msg.contains("t_c") && msg.contains("-1"), "{msg}");
}

#[derive(Debug, Clone, PartialEq)]
struct Boom(f64);
impl std::fmt::Display for Boom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "boom at y = {}", self.0)
    }
}

#[test]
fn a_failing_trial_stage_is_a_rejected_attempt() {
    // A stage evaluation that fails (a trial state outside the RHS's domain) rejects the
    // attempt and retries a shorter step; the result equals an undisturbed run to
    // tolerance.
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-8, [1e-10; 2]);
    let mut good = oscillator_with::<Boom>;
    d.integrate_to(&mut good, 1.0).unwrap();
    let mut calls = 0;
    // Fails on the third stage evaluation of the next step only.
    let mut bad = |t: f64, y: &[f64; 2], dy: &mut [f64; 2]| -> Result<(), Boom> {
        calls += 1;
        if calls == 3 {
            return Err(Boom(y[0]));
        }
        oscillator_with(t, y, dy)
    };
    let info = d.step(&mut bad, 2.0).unwrap();
    assert!(info.rejected >= 1, "{info:?}");
    assert!(d.t() > 1.0);
    d.integrate_to(&mut good, 2.0).unwrap();
    assert!((d.y()[0] - 2.0f64.cos()).abs() < 1e-7, "{:?}", d.y());
}

#[test]
fn a_persistent_rhs_error_leaves_state_intact_and_is_recoverable() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-8, [1e-10; 2]);
    let mut good = oscillator_with::<Boom>;
    d.integrate_to(&mut good, 1.0).unwrap();
    let before = snap(&d);
    // Every trial stage fails: the step shrinks until it underflows, then the RHS's own
    // error is reported.
    let mut bad = |_t: f64, y: &[f64; 2], _dy: &mut [f64; 2]| -> Result<(), Boom> { Err(Boom(y[0])) };
    let err = d.step(&mut bad, 2.0).unwrap_err();
    match &err {
        IntegratorError::Rhs { t, error } => {
            assert!(*t > 1.0 && *t < 2.0);
            assert!(error.0.is_finite());
        }
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.starts_with("right-hand side failed at t = ") && msg.contains("boom"), "{msg}");
    // The accepted state is untouched (the proposed step size is not part of it).
    assert_eq!(snap(&d), before);
    // Continue with the good RHS.
    d.integrate_to(&mut good, 2.0).unwrap();
    assert!((d.y()[0] - 2.0f64.cos()).abs() < 1e-7);
}

#[test]
fn rhs_error_in_first_evaluation() {
    let mut d = Dopri5::new(0.0, [1.0], 1e-6, [1e-8]);
    let mut bad = |_t: f64, _y: &[f64; 1], _dy: &mut [f64; 1]| -> Result<(), &'static str> { Err("no") };
    assert!(matches!(d.step(&mut bad, 1.0), Err(IntegratorError::Rhs { t, error: "no" }) if t == 0.0));
    assert_eq!(d.t(), 0.0);
    assert_eq!(d.h(), 0.0);
    let mut good = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| -> Result<(), &'static str> {
        dy[0] = -y[0];
        Ok(())
    };
    let y = d.integrate_to(&mut good, 1.0).unwrap();
    assert!((y[0] - (-1.0f64).exp()).abs() < 1e-6);
}

#[test]
fn nan_in_rhs_is_an_error_and_state_is_intact() {
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-8, [1e-10; 2]);
    d.integrate_to(&mut oscillator, 1.0).unwrap();
    let before = snap(&d);
    // NaN from every stage after t = 1 (the FSAL stage at t = 1 is the good one): every
    // attempt is rejected until the step underflows.
    let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| -> Res {
        dy[0] = y[1];
        dy[1] = f64::NAN;
        Ok(())
    };
    let err = d.step(&mut f, 5.0).unwrap_err();
    match err {
        IntegratorError::NonFinite { quantity, index, value, t } => {
            assert_eq!(quantity, "dy/dt");
            assert_eq!(index, Some(1));
            assert!(value.is_nan());
            assert!(t > 1.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("dy/dt[1] = NaN"), "{err}");
    assert_eq!(snap(&d), before);
    d.integrate_to(&mut oscillator, 2.0).unwrap();
    assert!((d.y()[0] - 2.0f64.cos()).abs() < 1e-7);
}

#[test]
fn infinite_error_estimate_is_an_error() {
    // Absurdly small atol with rtol = 0: (e/sk)² overflows.
    // Start at t = 1: the step-size underflow limit is relative to |t|.
    let mut d =
        Dopri5::with_options(1.0, [1.0, 0.0], Options { h_init: 0.5, ..Options::scalar(0.0, 1e-300) });
    let err = d.step(&mut oscillator, 10.0).unwrap_err();
    assert!(
        matches!(err, IntegratorError::NonFinite { quantity: "error estimate", index: None, .. }),
        "{err:?}"
    );
    assert_eq!(d.t(), 1.0);
    assert_eq!(*d.y(), [1.0, 0.0]);
}

#[test]
fn an_overflowing_trial_is_rejected_and_a_shorter_step_taken() {
    // A trial solution that overflows is no step (its error norm could even look small):
    // the attempt is rejected and a shorter, finite step is taken instead.
    let mut d = Dopri5::with_options(0.0, [0.0], Options { h_init: 1e3, ..Options::scalar(1e-6, 1e-6) });
    let mut f = |_t: f64, _y: &[f64; 1], dy: &mut [f64; 1]| -> Res {
        dy[0] = 1e307;
        Ok(())
    };
    let info = d.step(&mut f, f64::INFINITY).unwrap();
    assert!(info.rejected >= 1 && info.h < 1e3, "{info:?}");
    assert!(d.y()[0].is_finite() && d.y()[0] > 0.0);
}

#[test]
fn blow_up_gives_step_size_underflow_with_state_intact() {
    // y' = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
    let mut d = Dopri5::with_options(0.0, [1.0], Options { h_min: 1e-10, ..Options::scalar(1e-8, 1e-8) });
    let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| -> Res {
        dy[0] = y[0] * y[0];
        Ok(())
    };
    let err = d.integrate_to(&mut f, 2.0).unwrap_err();
    match err {
        IntegratorError::StepSizeUnderflow { t, h } => {
            assert!(h < 1e-10);
            assert_eq!(t, d.t());
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().starts_with("step size underflow at t = "));
    let t = d.t();
    assert!(t < 1.0 && t > 0.999_999, "t = {t}");
    // y = 1/(T − t) is ill-conditioned here; check the blow-up time T the state implies.
    let t_blowup = t + 1.0 / d.y()[0];
    assert!((t_blowup - 1.0).abs() < 1e-7, "implied blow-up time {t_blowup}");
    // Dense output still consistent with the last accepted step.
    assert_eq!(d.dense(t), *d.y());
}

#[test]
fn too_many_steps_stops_at_last_accepted_step_and_can_continue() {
    let mut d = Dopri5::with_options(
        0.0,
        [1.0, 0.0],
        Options { max_steps_per_call: 5, ..Options::scalar(1e-10, 1e-10) },
    );
    let err = d.integrate_to(&mut oscillator, 100.0).unwrap_err();
    assert!(matches!(err, IntegratorError::TooManySteps { max_steps: 5, .. }), "{err:?}");
    assert!(err.to_string().contains("max_steps_per_call = 5"));
    assert_eq!(d.n_accept() + d.n_reject(), 5);
    let t = d.t();
    assert!(t > 0.0 && t < 100.0);
    assert!((d.y()[0] - t.cos()).abs() < 1e-9);
    // Each call has its own budget: calls continue the integration.
    for _ in 0..3 {
        let t0 = d.t();
        let _ = d.integrate_to(&mut oscillator, 100.0);
        assert!(d.t() > t0);
    }
    // step() makes exactly one accepted step with the same budget.
    let n = d.n_accept();
    d.step(&mut oscillator, 100.0).unwrap();
    assert_eq!(d.n_accept(), n + 1);
}

#[test]
fn invalid_inputs_are_reported_by_name() {
    let cases: Vec<(Options<2>, &str)> = vec![
        (Options::scalar(-1.0, 1e-6), "rtol"),
        (Options::scalar(f64::NAN, 1e-6), "rtol"),
        (Options::new(1e-6, [1e-6, 0.0]), "atol[1]"),
        (Options { h_max: 0.0, ..Options::scalar(1e-6, 1e-6) }, "h_max"),
        (Options { h_init: -1.0, ..Options::scalar(1e-6, 1e-6) }, "h_init"),
        (Options { h_min: f64::NAN, ..Options::scalar(1e-6, 1e-6) }, "h_min"),
        (Options { max_steps_per_call: 0, ..Options::scalar(1e-6, 1e-6) }, "max_steps_per_call"),
        (Options { safety: 1.0, ..Options::scalar(1e-6, 1e-6) }, "safety"),
        (Options { fac_min: 0.0, ..Options::scalar(1e-6, 1e-6) }, "fac_min"),
        (Options { fac_max: 0.5, ..Options::scalar(1e-6, 1e-6) }, "fac_max"),
        (Options { beta: 0.3, ..Options::scalar(1e-6, 1e-6) }, "beta"),
    ];
    for (o, name) in cases {
        let mut d = Dopri5::with_options(0.0, [1.0, 0.0], o);
        let err = d.step(&mut oscillator, 1.0).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with(&format!("invalid {name} = ")), "{name}: {msg}");
        assert_eq!(d.n_eval(), 0);
        // Fixing the options makes the same integrator usable.
        d.set_options(Options::scalar(1e-6, 1e-6));
        d.step(&mut oscillator, 1.0).unwrap();
    }
    let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-6, [1e-8; 2]);
    for t_max in [0.0, -1.0, f64::NAN] {
        let msg = d.step(&mut oscillator, t_max).unwrap_err().to_string();
        assert!(msg.starts_with("invalid t_max = "), "{msg}");
    }
    assert!(d.integrate_to(&mut oscillator, -1.0).unwrap_err().to_string().starts_with("invalid t_end = -1"));
    assert!(d
        .integrate_to(&mut oscillator, f64::INFINITY)
        .unwrap_err()
        .to_string()
        .starts_with("invalid t_end = inf"));
    d.restart(0.0, [f64::NAN, 0.0]);
    let msg = d.step(&mut oscillator, 1.0).unwrap_err().to_string();
    assert!(msg.starts_with("invalid y[0] = NaN"), "{msg}");
    d.restart(f64::INFINITY, [1.0, 0.0]);
    assert!(d.step(&mut oscillator, 1.0).is_err());
    d.restart(0.0, [1.0, 0.0]);
    d.integrate_to(&mut oscillator, 1.0).unwrap();
}

#[test]
fn h_max_is_honoured() {
    let mut d = Dopri5::with_options(0.0, [1.0, 0.0], Options { h_max: 0.01, ..Options::scalar(1e-3, 1e-3) });
    while d.t() < 1.0 {
        let info = d.step(&mut oscillator, 1.0).unwrap();
        assert!(info.h <= 0.01);
        assert!(d.h() <= 0.01);
    }
    assert!(d.n_accept() >= 100);
}

#[test]
fn beta_zero_classical_controller_also_works() {
    let mut d =
        Dopri5::with_options(0.0, [1.0, 1.0, 1.0], Options { beta: 0.0, ..Options::scalar(1e-8, 1e-10) });
    let mut p = Dopri5::new(0.0, [1.0, 1.0, 1.0], 1e-8, [1e-10; 3]);
    let ya = d.integrate_to(&mut lorenz, 1.0).unwrap();
    let yb = p.integrate_to(&mut lorenz, 1.0).unwrap();
    for i in 0..3 {
        assert!((ya[i] - yb[i]).abs() < 1e-5 * yb[i].abs().max(1.0));
    }
    assert_ne!(d.n_eval(), p.n_eval(), "beta must change the step sequence");
}

#[test]
fn deterministic_bit_identical() {
    let run = || {
        let mut d = Dopri5::new(0.0, [1.0, 1.0, 1.0], 1e-9, [1e-9; 3]);
        d.integrate_to(&mut lorenz, 5.0).unwrap();
        (d.y().map(f64::to_bits), d.h().to_bits(), d.n_eval())
    };
    assert_eq!(run(), run());
}

#[test]
fn error_type_implements_std_error() {
    let e: IntegratorError<String> = IntegratorError::Rhs { t: 1.5, error: "negative mass".to_string() };
    let boxed: Box<dyn std::error::Error> = Box::new(e);
    assert_eq!(boxed.to_string(), "right-hand side failed at t = 1.5: negative mass");
    assert!(boxed.source().is_none());
    let e: IntegratorError<String> =
        ode::InvalidInput { name: "t_max", index: None, value: -1.0, requirement: "r" }.into();
    let dynerr: &dyn std::error::Error = &e;
    assert_eq!(dynerr.source().unwrap().to_string(), "invalid t_max = -1: r");
    assert_eq!(e.to_string(), "invalid t_max = -1: r");
}

#[test]
fn rejected_attempts_do_not_touch_the_accepted_state() {
    // A far too large first step is rejected several times; the step finally accepted starts
    // from the untouched initial state.
    let mut d =
        Dopri5::with_options(0.0, [1.0, 0.0], Options { h_init: 2.0, ..Options::scalar(1e-10, 1e-10) });
    let info = d.step(&mut oscillator, 10.0).unwrap();
    assert!(info.rejected >= 3, "{info:?}");
    assert_eq!(d.n_reject(), info.rejected as u64);
    assert_eq!(d.t_prev(), 0.0);
    assert_eq!(*d.y_prev(), [1.0, 0.0]);
    assert!(info.h < 0.2 && info.err <= 1.0);
    let t = d.t();
    assert!((d.y()[0] - t.cos()).abs() < 1e-10 && (d.y()[1] + t.sin()).abs() < 1e-10);
    // No growth right after a rejection (dopri5.f).
    assert!(d.h() <= info.h);
    assert_eq!(d.n_eval(), 1 + 6 * (1 + info.rejected as u64));
}
