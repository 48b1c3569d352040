//! The low-order short step: Heun or Kutta with an embedded pair, to exactly `t_end`.

use serde::{Deserialize, Serialize};

use crate::dopri5::{eval, Dopri5, StepInfo};
use crate::error::IntegratorError;

/// The low-order embedded pair of [`Dopri5::step_short`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShortMethod {
    /// Heun's method (order 2) with explicit Euler embedded: 2 evaluations.
    Heun,
    /// Kutta's third-order method with the midpoint rule embedded: 3 evaluations.
    Kutta,
}

impl<const N: usize> Dopri5<N> {
    /// One step to exactly `t_end` with a low-order embedded pair ([`ShortMethod`]: 2 or 3
    /// evaluations, the first at `(t, y)`), for a step much shorter than the proposed
    /// DOPRI5 step `h()` right after a [`resume`](Self::resume), where a DOPRI5 step costs 7
    /// evaluations (its FSAL stage is lost). Returns `Ok(None)` when the estimate exceeds
    /// the tolerance (same error norm as the DOPRI5 steps), with the state as it was but
    /// `f(t, y)` kept as the FSAL stage of the [`step`](Self::step)s the caller then takes.
    /// The dense output on the step is the quadratic through both ends with the slope
    /// `f(t, y)` at the start (order 2; event location only bisects on it). The proposed
    /// DOPRI5 step and the PI memory are kept; there is no FSAL stage after the step. On an
    /// error the accepted state is unchanged.
    pub fn step_short<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<(), E>,
        t_end: f64,
        method: ShortMethod,
    ) -> Result<Option<StepInfo>, IntegratorError<E>> {
        self.check(t_end, "t_end")?;
        let (t, y) = (self.t, self.y);
        let h = t_end - t;
        if !self.fsal_valid {
            let mut k1 = [0.0; N];
            eval(f, &mut self.n_eval, t, &y, &mut k1)?;
            self.k1 = k1;
            self.fsal_valid = true;
        }
        let k1 = self.k1;
        let (mut k2, mut k3, mut ys) = ([0.0; N], [0.0; N], [0.0; N]);
        let mut y1 = [0.0; N];
        let mut e = [0.0; N];
        match method {
            ShortMethod::Heun => {
                // Heun's method, b = (1/2, 1/2), with explicit Euler embedded.
                for i in 0..N {
                    ys[i] = y[i] + h * k1[i];
                }
                eval(f, &mut self.n_eval, t_end, &ys, &mut k2)?;
                for i in 0..N {
                    y1[i] = y[i] + 0.5 * h * (k1[i] + k2[i]);
                    e[i] = 0.5 * h * (k2[i] - k1[i]);
                }
            }
            ShortMethod::Kutta => {
                // Kutta's third-order method, b = (1/6, 2/3, 1/6), with the midpoint rule
                // b̂ = (0, 1, 0) embedded.
                for i in 0..N {
                    ys[i] = y[i] + 0.5 * h * k1[i];
                }
                eval(f, &mut self.n_eval, t + 0.5 * h, &ys, &mut k2)?;
                for i in 0..N {
                    ys[i] = y[i] + h * (2.0 * k2[i] - k1[i]);
                }
                eval(f, &mut self.n_eval, t_end, &ys, &mut k3)?;
                for i in 0..N {
                    y1[i] = y[i] + h * (k1[i] + 4.0 * k2[i] + k3[i]) / 6.0;
                    e[i] = h * (k1[i] - 2.0 * k2[i] + k3[i]) / 6.0;
                }
            }
        }
        let o = &self.options;
        let mut sum = 0.0;
        for i in 0..N {
            if !y1[i].is_finite() {
                return Err(IntegratorError::NonFinite { t, quantity: "y", index: Some(i), value: y1[i] });
            }
            let sk = o.atol[i] + o.rtol * y[i].abs().max(y1[i].abs());
            sum += (e[i] / sk) * (e[i] / sk);
        }
        let err = if N == 0 { 0.0 } else { (sum / N as f64).sqrt() };
        if !(err <= 1.0) {
            self.n_reject += 1;
            return Ok(None);
        }
        for i in 0..N {
            let ydiff = y1[i] - y[i];
            self.dense[0][i] = ydiff;
            self.dense[1][i] = h * k1[i] - ydiff;
            self.dense[2][i] = 0.0;
            self.dense[3][i] = 0.0;
        }
        self.accept((y, t), (y1, t_end), h);
        self.fsal_valid = false;
        Ok(Some(StepInfo { t_prev: t, t: t_end, h, err, rejected: 0, reached_t_max: true }))
    }
}
