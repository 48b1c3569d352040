//! The method: the DOPRI5 stepper, its PI step-size control and the automatic initial step.

use serde::{Deserialize, Serialize};

use crate::bits;
use crate::error::{IntegratorError, InvalidInput};
use crate::options::Options;
use crate::tableau::*;

/// Initial value of the PI controller's memory of the previous error (`FACOLD` in dopri5.f).
const FACOLD_INIT: f64 = 1.0e-4;

/// What one accepted step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Start of the step.
    pub t_prev: f64,
    /// End of the step (`== t_max` exactly if `reached_t_max`).
    pub t: f64,
    /// Step size used (`t - t_prev` up to rounding).
    pub h: f64,
    /// Scaled error norm of the accepted step (≤ 1).
    pub err: f64,
    /// Number of rejected attempts before this step was accepted.
    pub rejected: u32,
    /// The step was shortened to end exactly at `t_max`.
    pub reached_t_max: bool,
}

/// Adaptive Dormand–Prince 5(4) integrator for `N` equations. See the crate docs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Dopri5<const N: usize> {
    pub(crate) options: Options<N>,
    /// Current (last accepted) time and state.
    #[serde(with = "bits::scalar")]
    pub(crate) t: f64,
    #[serde(with = "bits::array")]
    pub(crate) y: [f64; N],
    /// Start of the last accepted step; `== t` after `new`/`restart`.
    #[serde(with = "bits::scalar")]
    pub(crate) t_prev: f64,
    #[serde(with = "bits::array")]
    pub(crate) y_prev: [f64; N],
    /// Proposed next step; 0 = unknown (HINIT runs at the next step).
    #[serde(with = "bits::scalar")]
    pub(crate) h: f64,
    /// Width of the step the dense coefficients belong to (`H` in `CONTD5`).
    #[serde(with = "bits::scalar")]
    pub(crate) h_dense: f64,
    /// Dense output coefficients `CONT(NRD+1..5 NRD)` of dopri5.f (the first block is `y_prev`).
    #[serde(with = "bits::matrix4")]
    pub(crate) dense: [[f64; N]; 4],
    /// FSAL stage f(t, y), valid if `fsal_valid`.
    #[serde(with = "bits::array")]
    pub(crate) k1: [f64; N],
    pub(crate) fsal_valid: bool,
    /// PI controller memory: error of the last accepted step (`FACOLD`).
    #[serde(with = "bits::scalar")]
    pub(crate) facold: f64,
    pub(crate) n_eval: u64,
    pub(crate) n_accept: u64,
    pub(crate) n_reject: u64,
}

/// Evaluates the right-hand side and checks its output for NaN/∞.
#[inline(always)]
pub(crate) fn eval<const N: usize, E>(
    f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
    n_eval: &mut u64,
    t: f64,
    y: &[f64; N],
    out: &mut [f64; N],
) -> Result<(), IntegratorError<E>> {
    *n_eval += 1;
    f(t, y, out).map_err(|error| IntegratorError::Rhs { t, error })?;
    for (i, &v) in out.iter().enumerate() {
        if !v.is_finite() {
            return Err(IntegratorError::NonFinite { t, quantity: "dy/dt", index: Some(i), value: v });
        }
    }
    Ok(())
}

impl<const N: usize> Dopri5<N> {
    /// Makes `(y, t)` the accepted point after a step of width `h` from `prev`, whose
    /// dense coefficients the step has written.
    #[inline(always)]
    pub(crate) fn accept(&mut self, prev: ([f64; N], f64), (y, t): ([f64; N], f64), h: f64) {
        (self.y_prev, self.t_prev) = prev;
        (self.y, self.t) = (y, t);
        self.h_dense = h;
        self.n_accept += 1;
    }

    /// Integrator at `(t0, y0)` with Hairer's default options and the given tolerances.
    pub fn new(t0: f64, y0: [f64; N], rtol: f64, atol: [f64; N]) -> Self {
        Self::with_options(t0, y0, Options::new(rtol, atol))
    }

    /// Integrator at `(t0, y0)` with the given options. Options and the initial state are
    /// validated by every [`step`](Self::step) (see also [`Options::validate`]).
    pub fn with_options(t0: f64, y0: [f64; N], options: Options<N>) -> Self {
        Dopri5 {
            options,
            t: t0,
            y: y0,
            t_prev: t0,
            y_prev: y0,
            h: options.h_init,
            h_dense: 0.0,
            dense: [[0.0; N]; 4],
            k1: [0.0; N],
            fsal_valid: false,
            facold: FACOLD_INIT,
            n_eval: 0,
            n_accept: 0,
            n_reject: 0,
        }
    }

    /// Restarts at `(t, y)` after a discontinuity: the FSAL stage, the dense output (now
    /// `dense(t) == y`) and the PI controller memory are dropped; the proposed step `h()` is
    /// kept as the first trial step (HINIT runs only if there is none). Counters are kept.
    pub fn restart(&mut self, t: f64, y: [f64; N]) {
        self.resume(t, y);
        self.facold = FACOLD_INIT;
    }

    /// Resumes at `(t, y)` after a change of the right-hand side that leaves the solution
    /// continuous (a co-simulation input changed at a communication point): the FSAL stage
    /// and the dense output are dropped as in [`restart`](Self::restart), but the proposed
    /// step and the PI controller's error memory are kept, since they describe a solution
    /// that has not jumped. Counters are kept.
    pub fn resume(&mut self, t: f64, y: [f64; N]) {
        self.t = t;
        self.y = y;
        self.t_prev = t;
        self.y_prev = y;
        self.h_dense = 0.0;
        self.fsal_valid = false;
    }

    /// Current time (end of the last accepted step).
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Current state.
    pub fn y(&self) -> &[f64; N] {
        &self.y
    }
    /// Start of the last accepted step (`== t()` after `new`/`restart`).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }
    /// State at `t_prev()`.
    pub fn y_prev(&self) -> &[f64; N] {
        &self.y_prev
    }
    /// Proposed size of the next step (0 before the first step if `h_init = 0`).
    pub fn h(&self) -> f64 {
        self.h
    }
    /// The options.
    pub fn options(&self) -> &Options<N> {
        &self.options
    }
    /// Replaces the options (tolerances, limits); the state is kept. A new `h_init` takes
    /// effect only if no step size is known yet.
    pub fn set_options(&mut self, options: Options<N>) {
        self.options = options;
        if self.h == 0.0 {
            self.h = options.h_init;
        }
    }
    /// Number of right-hand-side evaluations so far.
    pub fn n_eval(&self) -> u64 {
        self.n_eval
    }
    /// Number of accepted steps so far.
    pub fn n_accept(&self) -> u64 {
        self.n_accept
    }
    /// Number of rejected step attempts so far.
    pub fn n_reject(&self) -> u64 {
        self.n_reject
    }

    /// Validates options, state and target before a step.
    pub(crate) fn check(&self, t_target: f64, name: &'static str) -> Result<(), InvalidInput> {
        self.options.validate()?;
        if !self.t.is_finite() {
            return Err(InvalidInput {
                name: "t",
                index: None,
                value: self.t,
                requirement: "must be finite",
            });
        }
        for (i, &v) in self.y.iter().enumerate() {
            if !v.is_finite() {
                return Err(InvalidInput {
                    name: "y",
                    index: Some(i),
                    value: v,
                    requirement: "must be finite",
                });
            }
        }
        if !(t_target > self.t) {
            return Err(InvalidInput {
                name,
                index: None,
                value: t_target,
                requirement: "must be greater than the current time t (forward integration only)",
            });
        }
        Ok(())
    }

    /// Exactly one accepted step, never beyond `t_max` (`t_max > t()`, may be `∞`); rejected
    /// attempts are retried with a smaller step. On error the accepted state is unchanged.
    pub fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
        t_max: f64,
    ) -> Result<StepInfo, IntegratorError<E>> {
        self.check(t_max, "t_max")?;
        let mut attempts = 0;
        self.step_inner(f, t_max, &mut attempts)
    }

    /// Steps until `t()` is exactly `t_end` (finite, `t_end ≥ t()`) and returns the state there. The
    /// step-attempt limit `max_steps_per_call` counts for the whole call. On error the state
    /// is the one after the last accepted step (clone the integrator before the call to
    /// roll back further).
    pub fn integrate_to<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
        t_end: f64,
    ) -> Result<[f64; N], IntegratorError<E>> {
        if t_end == self.t {
            return Ok(self.y);
        }
        self.check(t_end, "t_end")?;
        if !t_end.is_finite() {
            return Err(IntegratorError::InvalidInput(InvalidInput {
                name: "t_end",
                index: None,
                value: t_end,
                requirement: "must be finite",
            }));
        }
        let mut attempts = 0;
        while self.t < t_end {
            self.step_inner(f, t_end, &mut attempts)?;
        }
        Ok(self.y)
    }

    /// Hairer's HINIT (dopri5.f): initial step from `f0 = f(t, y)`, order 5.
    fn hinit<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
    ) -> Result<f64, IntegratorError<E>> {
        let o = &self.options;
        let (t, y, f0) = (self.t, &self.y, &self.k1);
        // Norms of y and f0 (dopri5.f sums without dividing by N).
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..N {
            let sk = o.atol[i] + o.rtol * y[i].abs();
            dnf += (f0[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1.0e-10 || dny <= 1.0e-10 { 1.0e-6 } else { (dny / dnf).sqrt() * 0.01 };
        h = h.min(o.h_max);
        // One explicit Euler step to estimate the second derivative.
        let mut y1 = [0.0; N];
        for i in 0..N {
            y1[i] = y[i] + h * f0[i];
        }
        let mut f1 = [0.0; N];
        eval(f, &mut self.n_eval, t + h, &y1, &mut f1)?;
        let o = &self.options;
        let mut der2: f64 = 0.0;
        for i in 0..N {
            let sk = o.atol[i] + o.rtol * self.y[i].abs();
            der2 += ((f1[i] - self.k1[i]) / sk).powi(2);
        }
        der2 = der2.sqrt() / h;
        // Step such that max(‖f'‖, √‖f‖) h^5 = 0.01.
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1.0e-15 { (h * 1.0e-3).max(1.0e-6) } else { (0.01 / der12).powf(1.0 / 5.0) };
        let h = (100.0 * h).min(h1).min(o.h_max);
        if !(h > 0.0 && h.is_finite()) {
            return Err(IntegratorError::NonFinite { t, quantity: "initial step", index: None, value: h });
        }
        Ok(h)
    }

    fn step_inner<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
        t_max: f64,
        attempts: &mut u64,
    ) -> Result<StepInfo, IntegratorError<E>> {
        let t = self.t;
        if !self.fsal_valid {
            let mut k1 = [0.0; N];
            eval(f, &mut self.n_eval, t, &self.y, &mut k1)?;
            self.k1 = k1;
            self.fsal_valid = true;
        }
        if !(self.h > 0.0) {
            self.h = self.hinit(f)?;
        }
        let o = self.options;
        self.h = self.h.min(o.h_max);

        let expo1 = 0.2 - o.beta * 0.75;
        let facc1 = 1.0 / o.fac_min;
        let facc2 = 1.0 / o.fac_max;
        let y = &self.y;
        let k1 = &self.k1;
        let (mut k2, mut k3, mut k4, mut k5, mut k6, mut k7) =
            ([0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N]);
        let mut ys = [0.0; N];
        let mut y1 = [0.0; N];
        let mut rejected: u32 = 0;
        // A trial stage outside the right-hand side's domain (an `Err`, or a non-finite
        // value) is a rejected attempt, not a failure: an explicit step much longer than a
        // fast time constant can overshoot a state far out of range before the error
        // estimate sees it. The step is retried at a quarter of its size; only when the
        // step size underflows is the last such failure returned.
        let mut stage_failure: Option<IntegratorError<E>> = None;
        // Restored when stage failures end the call: the caller may go on with another
        // right-hand side (or the same after a restart) at the step size it had.
        let h_entry = self.h;

        loop {
            if *attempts >= o.max_steps_per_call {
                if let Some(e) = stage_failure {
                    self.h = h_entry;
                    return Err(e);
                }
                return Err(IntegratorError::TooManySteps { t, max_steps: o.max_steps_per_call });
            }
            let h_proposed = self.h;
            if !(h_proposed >= o.h_min) || 0.1 * h_proposed <= f64::EPSILON * t.abs() {
                if let Some(e) = stage_failure {
                    self.h = h_entry;
                    return Err(e);
                }
                return Err(IntegratorError::StepSizeUnderflow { t, h: h_proposed });
            }
            *attempts += 1;
            // Land exactly on t_max if the step would pass it or end within 1 % of it.
            let (h, t_new, clipped) = if t + 1.01 * h_proposed >= t_max {
                (t_max - t, t_max, true)
            } else {
                (h_proposed, t + h_proposed, false)
            };

            // The six new stages (k7 = f(t + h, y1) becomes the next FSAL stage), then the
            // scaled RMS norm of the embedded error estimate.
            let trial = (|| -> Result<f64, IntegratorError<E>> {
                for i in 0..N {
                    ys[i] = y[i] + h * A21 * k1[i];
                }
                eval(f, &mut self.n_eval, t + C2 * h, &ys, &mut k2)?;
                for i in 0..N {
                    ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
                }
                eval(f, &mut self.n_eval, t + C3 * h, &ys, &mut k3)?;
                for i in 0..N {
                    ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
                }
                eval(f, &mut self.n_eval, t + C4 * h, &ys, &mut k4)?;
                for i in 0..N {
                    ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
                }
                eval(f, &mut self.n_eval, t + C5 * h, &ys, &mut k5)?;
                for i in 0..N {
                    ys[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
                }
                eval(f, &mut self.n_eval, t_new, &ys, &mut k6)?;
                for i in 0..N {
                    y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
                }
                eval(f, &mut self.n_eval, t_new, &y1, &mut k7)?;

                // An overflowed solution is no step (its error norm could even look small).
                for (i, &v) in y1.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(IntegratorError::NonFinite {
                            t,
                            quantity: "y",
                            index: Some(i),
                            value: v,
                        });
                    }
                }
                // Scaled RMS norm of the embedded error estimate.
                let mut sum = 0.0;
                for i in 0..N {
                    let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                    let sk = o.atol[i] + o.rtol * y[i].abs().max(y1[i].abs());
                    sum += (e / sk) * (e / sk);
                }
                let err = if N == 0 { 0.0 } else { (sum / N as f64).sqrt() };
                if !err.is_finite() {
                    return Err(IntegratorError::NonFinite {
                        t,
                        quantity: "error estimate",
                        index: None,
                        value: err,
                    });
                }
                Ok(err)
            })();
            let err = match trial {
                Ok(err) => err,
                Err(e) => {
                    self.h = 0.25 * h;
                    self.n_reject += 1;
                    rejected += 1;
                    stage_failure = Some(e);
                    continue;
                }
            };

            // PI step-size control (dopri5.f; Hairer et al. 1996, IV.2, Eq. (2.43c)).
            let fac11 = err.powf(expo1);
            let fac = (fac11 / self.facold.powf(o.beta) / o.safety).min(facc1).max(facc2);
            let mut h_new = h / fac;

            if err <= 1.0 {
                // Accepted: dense coefficients, FSAL, new state.
                for i in 0..N {
                    let ydiff = y1[i] - y[i];
                    let bspl = h * k1[i] - ydiff;
                    self.dense[0][i] = ydiff;
                    self.dense[1][i] = bspl;
                    self.dense[2][i] = ydiff - h * k7[i] - bspl;
                    self.dense[3][i] =
                        h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
                }
                self.facold = err.max(FACOLD_INIT);
                h_new = h_new.min(o.h_max);
                if rejected > 0 {
                    // No growth right after a rejection.
                    h_new = h_new.min(h);
                } else if clipped {
                    // See "Deviation from dopri5.f" in the crate docs.
                    h_new = h_new.max(h_proposed).min(o.h_max);
                }
                self.accept((self.y, t), (y1, t_new), h);
                self.k1 = k7;
                self.h = h_new;
                return Ok(StepInfo { t_prev: t, t: t_new, h, err, rejected, reached_t_max: clipped });
            }
            // Rejected: shrink (no PI memory) and retry; the accepted state is untouched.
            self.h = h / facc1.min(fac11 / o.safety);
            self.n_reject += 1;
            rejected += 1;
        }
    }
}
