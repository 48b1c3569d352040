//! Independent reference: ode_solvers' DOP853 (8th order) at tight tolerance. Only its
//! stepped values are used (Sparse output; its last value is at x_end), never its dense
//! output.

use ode::Dopri5;
use ode_solvers::{Dop853, OutputType, SVector, System};

use crate::{lorenz, Res};

struct Sys<const N: usize>(fn(f64, &[f64; N], &mut [f64; N]) -> Res);

impl<const N: usize> System<f64, SVector<f64, N>> for Sys<N> {
    fn system(&self, t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        let ya: [f64; N] = (*y).into();
        let mut d = [0.0; N];
        (self.0)(t, &ya, &mut d).unwrap();
        *dy = SVector::from(d);
    }
}

fn dop853<const N: usize>(f: fn(f64, &[f64; N], &mut [f64; N]) -> Res, y0: [f64; N], t_end: f64) -> [f64; N] {
    let mut s = Dop853::from_param(
        Sys(f),
        0.0,
        t_end,
        0.0,
        SVector::from(y0),
        1e-14,
        1e-14,
        0.9,
        0.0,
        0.333,
        6.0,
        t_end,
        0.0,
        1_000_000,
        1000,
        OutputType::Sparse,
    );
    s.integrate().unwrap();
    assert_eq!(*s.x_out().last().unwrap(), t_end);
    (*s.y_out().last().unwrap()).into()
}

fn arenstorf(_t: f64, y: &[f64; 4], dy: &mut [f64; 4]) -> Res {
    // Restricted three-body problem (Hairer et al. I, II.0, Eq. (0.1)).
    let mu = 0.012277471;
    let mu1 = 1.0 - mu;
    let d1 = ((y[0] + mu).powi(2) + y[1].powi(2)).powf(1.5);
    let d2 = ((y[0] - mu1).powi(2) + y[1].powi(2)).powf(1.5);
    dy[0] = y[2];
    dy[1] = y[3];
    dy[2] = y[0] + 2.0 * y[3] - mu1 * (y[0] + mu) / d1 - mu * (y[0] - mu1) / d2;
    dy[3] = y[1] - 2.0 * y[2] - mu1 * y[1] / d1 - mu * y[1] / d2;
    Ok(())
}
#[allow(clippy::excessive_precision)] // Hairer et al. I, Eq. (0.2)
const ARENSTORF_Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
#[allow(clippy::excessive_precision)]
const ARENSTORF_PERIOD: f64 = 17.0652165601579625588917206249;

fn van_der_pol(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Res {
    let mu = 1.0;
    dy[0] = y[1];
    dy[1] = mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
    Ok(())
}

fn max_abs_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn arenstorf_orbit_matches_dop853_and_closes() {
    let mut f = arenstorf;
    let times = [1.0, 3.0, 6.0, 10.0, ARENSTORF_PERIOD];
    let mut at_period = Vec::new();
    for &rtol in &[1e-7, 1e-10] {
        let mut d = Dopri5::new(0.0, ARENSTORF_Y0, rtol, [rtol; 4]);
        for &t in &times {
            let y = d.integrate_to(&mut f, t).unwrap();
            let r = dop853(arenstorf, ARENSTORF_Y0, t);
            let e = max_abs_diff(&y, &r);
            eprintln!("arenstorf rtol {rtol:e} t {t:.3}: |dopri5 - dop853| = {e:.3e}");
            if t < ARENSTORF_PERIOD {
                assert!(e < 300.0 * rtol, "rtol {rtol} t {t}: {e}");
            } else {
                // The period ends at the close approach to the moon (x = 0.994 vs. the moon
                // at 1 - mu = 0.988), where errors are amplified by ~1e4.
                assert!(e < 1e5 * rtol, "rtol {rtol} t {t}: {e}");
                at_period.push(e);
            }
        }
        // Periodic orbit: back at the start after one period.
        let e = max_abs_diff(d.y(), &ARENSTORF_Y0);
        assert!(e < 1e5 * rtol, "orbit closes to {e}");
    }
    // 1000x tighter tolerance: the end-of-period error drops by > 100.
    assert!(at_period[1] < at_period[0] / 100.0, "{at_period:?}");
    // DOP853 itself closes the orbit to < 1e-8: it is a valid reference.
    let r = dop853(arenstorf, ARENSTORF_Y0, ARENSTORF_PERIOD);
    assert!(max_abs_diff(&r, &ARENSTORF_Y0) < 1e-8);
}

#[test]
fn lorenz_short_time_matches_dop853() {
    let y0 = [1.0, 1.0, 1.0];
    let mut f = lorenz;
    for &rtol in &[1e-6, 1e-9, 1e-12] {
        let mut d = Dopri5::new(0.0, y0, rtol, [rtol; 3]);
        for k in 1..=4 {
            let t = 0.5 * k as f64;
            let y = d.integrate_to(&mut f, t).unwrap();
            let r = dop853(lorenz, y0, t);
            let e = max_abs_diff(&y, &r) / r.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            eprintln!("lorenz rtol {rtol:e} t {t}: rel diff {e:.3e}");
            assert!(e < 300.0 * rtol, "rtol {rtol} t {t}: {e}");
        }
    }
}

#[test]
fn van_der_pol_mu1_matches_dop853() {
    let y0 = [2.0, 0.0];
    let mut f = van_der_pol;
    for &rtol in &[1e-6, 1e-9, 1e-12] {
        let mut d = Dopri5::new(0.0, y0, rtol, [rtol; 2]);
        for &t in &[2.0, 5.0, 10.0, 20.0] {
            let y = d.integrate_to(&mut f, t).unwrap();
            let r = dop853(van_der_pol, y0, t);
            let e = max_abs_diff(&y, &r);
            eprintln!("vdp rtol {rtol:e} t {t}: diff {e:.3e}");
            assert!(e < 200.0 * rtol, "rtol {rtol} t {t}: {e}");
        }
    }
}

/// ode_solvers' Dopri5 is another port of Hairer's dopri5.f: with the same parameters the
/// step-size sequence (HINIT, PI controller, 1 % landing rule) must coincide up to rounding.
#[test]
fn step_sequence_matches_ode_solvers_dopri5_port() {
    let y0 = [1.0, 1.0, 1.0];
    let t_end = 3.0;
    for &rtol in &[1e-5, 1e-8, 1e-11] {
        let mut s = ode_solvers::Dopri5::from_param(
            Sys(lorenz),
            0.0,
            t_end,
            0.0,
            SVector::from(y0),
            rtol,
            rtol,
            0.9,
            0.04,
            0.2,
            10.0,
            t_end,
            0.0,
            100_000,
            1_000_000,
            OutputType::Sparse,
        );
        let stats = s.integrate().unwrap();
        let mut o = ode::Options::scalar(rtol, rtol);
        o.h_max = t_end;
        let mut d = Dopri5::with_options(0.0, y0, o);
        let mut times = vec![0.0];
        let mut f = lorenz;
        while d.t() < t_end {
            times.push(d.step(&mut f, t_end).unwrap().t);
        }
        eprintln!(
            "rtol {rtol:e}: ours {} accepted / {} rejected / {} evals, ode_solvers {} / {} / {}",
            d.n_accept(),
            d.n_reject(),
            d.n_eval(),
            stats.accepted_steps,
            stats.rejected_steps,
            stats.num_eval
        );
        assert_eq!(times.len(), s.x_out().len());
        assert_eq!(d.n_accept() as usize, stats.accepted_steps as usize);
        // The two differ only in the order of floating-point operations; Lorenz amplifies
        // that rounding, the step sizes follow it through err^(1/5).
        let dt = times.iter().zip(s.x_out()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let r: [f64; 3] = (*s.y_out().last().unwrap()).into();
        let dy = max_abs_diff(d.y(), &r);
        eprintln!("  max |t_ours - t_theirs| = {dt:.2e}, final |dy| = {dy:.2e}");
        assert!(dt < 1e-7, "step times differ by {dt}");
        assert!(dy < 1e-10, "final states differ by {dy}");
    }
}
