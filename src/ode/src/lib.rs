//! Allocation-free adaptive Dormand–Prince 5(4) integrator (Hairer's DOPRI5) for
//! fixed-size systems `y' = f(t, y)`, `y ∈ ℝᴺ`, with a const generic `N`.
//!
//! It follows E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, Section II.4/II.5/II.6, and the reference code
//! `dopri5.f` (version of 2004) of the same authors:
//!
//! * the 7-stage Dormand–Prince pair with FSAL (the last stage of an accepted step is the
//!   first stage of the next one, so an accepted step costs 6 evaluations);
//! * error norm `err = sqrt(1/N Σ (ê_i / sk_i)²)`, `sk_i = atol_i + rtol·max(|y_i|, |y1_i|)`;
//! * PI (Lund-stabilised) step-size control `fac = err^(1/5 − 0.75β) / err_old^β`, with
//!   Hairer's defaults `β = 0.04`, safety factor `0.9`, `fac_min = 0.2`, `fac_max = 10`
//!   ([`Options::beta`] = 0 gives the classical I controller);
//! * the automatic initial step of Hairer's `HINIT` (Hairer et al. 1993, II.4, p. 169);
//! * Hairer's 4th-order continuous extension (dense output, `CONTD5`) with the
//!   `d` coefficients of `dopri5.f`.
//!
//! Integration runs forward in time only (the FMU use case).
//!
//! # API
//!
//! ```text
//! Dopri5::<N>::new(t0, y0, rtol, atol)            // Options::new(rtol, atol): Hairer's defaults
//! Dopri5::<N>::with_options(t0, y0, Options {..})
//! d.step(&mut f, t_max)    -> Result<StepInfo, IntegratorError<E>>  // exactly one accepted step
//! d.integrate_to(&mut f, t_end) -> Result<[f64; N], IntegratorError<E>>  // lands exactly on t_end
//! d.restart(t, y)          // after a discontinuity: FSAL stage, dense data and PI memory dropped
//! d.resume(t, y)           // after an input change: FSAL stage and dense data dropped, h and PI kept
//! d.step_short(&mut f, t_end, m) -> Result<Option<StepInfo>, ..>  // one 2- or 3-evaluation step to t_end, if accurate
//! d.locate_event(g, n)     // earliest root of signed event functions g(t, y) in the last step
//! d.cut(t_c)               // shorten the last step to t_c ∈ [t_prev, t] (event location)
//! d.t(), d.y(), d.t_prev(), d.y_prev(), d.h(), d.dense(t), d.try_dense(t)
//! d.n_eval(), d.n_accept(), d.n_reject()
//! ```
//!
//! The right-hand side is `FnMut(t, &y, &mut dydt) -> Result<(), E>`. An `Err(E)` (or a
//! non-finite value) at a trial stage rejects the attempt and retries at a quarter of the
//! step, since an explicit trial can overshoot out of the right-hand side's domain before the
//! error estimate sees it; only when the step size underflows is it returned, as
//! [`IntegratorError::Rhs`] (or `NonFinite`). An `Err` at the accepted state itself (the
//! first evaluation after `new`/`restart`) is returned at once.
//!
//! ```
//! use dopri::{Dopri5, IntegratorError};
//!
//! // y'' = -y, y(0) = 1, y'(0) = 0.
//! let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| -> Result<(), String> {
//!     dy[0] = y[1];
//!     dy[1] = -y[0];
//!     Ok(())
//! };
//! let mut d = Dopri5::new(0.0, [1.0, 0.0], 1e-9, [1e-12; 2]);
//! // An FMU doStep from t = 0 to t = 0.5: lands exactly on 0.5.
//! let y = d.integrate_to(&mut f, 0.5)?;
//! assert_eq!(d.t(), 0.5);
//! assert!((y[0] - 0.5f64.cos()).abs() < 1e-8);
//!
//! // Event location: step until the signed event function -y[0] turns positive, locate
//! // its root on the dense output, cut the step there.
//! let g = |_t: f64, y: &[f64; 2]| Ok::<_, String>([-y[0]]);
//! let event = loop {
//!     d.step(&mut f, 10.0)?;
//!     if let Some(e) = d.locate_event(g, 60)? {
//!         break e;
//!     }
//! };
//! d.cut(event.t)?;
//! assert!((d.t() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
//! // A discontinuity at the event (here: velocity reversed): restart there.
//! let y_event = *d.y();
//! d.restart(d.t(), [y_event[0], -y_event[1]]);
//! d.integrate_to(&mut f, 3.0)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Guarantees
//!
//! * **No heap allocation**: all state is in fixed-size arrays; stages live on the stack.
//! * **Atomic steps**: the accepted state (`t`, `y`, `t_prev`, `y_prev`, dense output, FSAL
//!   stage) changes only when a step is accepted. A rejected step, an `Err` from the
//!   right-hand side, a non-finite value or any other error leave it as it was after the last
//!   accepted step, so a caller can report `fmi2Discard`, keep its last good state and call
//!   [`Dopri5::step`] / [`Dopri5::restart`] again.
//! * **Exact landing**: a step never passes `t_max`; if the proposed step would pass it (or
//!   come within 1 % of it, as in `dopri5.f`), the step is shortened to end exactly at
//!   `t_max` (`t()` is then bit-identical to `t_max`). `t_max = f64::INFINITY` is allowed.
//! * **Determinism**: the same inputs give bit-identical results.
//! * **Serialisation**: `Dopri5<N>` and `Options<N>` implement `Serialize`/`Deserialize` for
//!   every `N`. Every `f64` is stored as its IEEE-754 bit pattern (`u64`), so any serde format
//!   (JSON included) round-trips it bit-exactly, including `±∞` (e.g. `h_max`) and `-0.0`;
//!   a deserialised integrator continues bit-identically.
//!
//! # Deviation from `dopri5.f`
//!
//! When a step is shortened to land on `t_max` and is accepted without rejection, the
//! proposed next step ([`Dopri5::h`]) is the larger of the controller's proposal and the step
//! that was proposed before the shortening. Otherwise a co-simulation master with short
//! communication steps would shrink the step size at every communication point (the error
//! of a short step says nothing against the longer one that was proposed before).

#![forbid(unsafe_code)]

use core::fmt;
use serde::{Deserialize, Serialize};

// ---------------------------------------------------------------------------------------------
// Dormand–Prince 5(4) coefficients (dopri5.f, subroutine CDOPRI).
// ---------------------------------------------------------------------------------------------
const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate coefficients e = b(5) − b̂(4).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (continuous extension of order 4), Hairer et al. 1993, II.6, Eq. (6.12)ff.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Initial value of the PI controller's memory of the previous error (`FACOLD` in dopri5.f).
const FACOLD_INIT: f64 = 1.0e-4;

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

/// Integration options. [`Options::new`] gives Hairer's defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Options<const N: usize> {
    /// Relative tolerance (≥ 0).
    #[serde(with = "bits::scalar")]
    pub rtol: f64,
    /// Absolute tolerance per component (> 0).
    #[serde(with = "bits::array")]
    pub atol: [f64; N],
    /// Largest step (> 0); `f64::INFINITY` for no limit.
    #[serde(with = "bits::scalar")]
    pub h_max: f64,
    /// Initial step (≥ 0); `0` selects Hairer's `HINIT` heuristic.
    #[serde(with = "bits::scalar")]
    pub h_init: f64,
    /// Absolute lower bound of the step (≥ 0). A step below it, or below `10 ε |t|`
    /// (dopri5.f's test `0.1 |h| ≤ uround |t|`), is a [`IntegratorError::StepSizeUnderflow`].
    #[serde(with = "bits::scalar")]
    pub h_min: f64,
    /// Maximum number of step attempts (accepted + rejected) in one call of
    /// [`Dopri5::step`] or [`Dopri5::integrate_to`] (dopri5.f's `NMAX`, default 100 000).
    pub max_steps_per_call: u64,
    /// Safety factor of the step-size controller, in (0, 1); default 0.9.
    #[serde(with = "bits::scalar")]
    pub safety: f64,
    /// Smallest step-size ratio `h_new / h`, in (0, 1]; default 0.2 (dopri5.f `FAC1`).
    #[serde(with = "bits::scalar")]
    pub fac_min: f64,
    /// Largest step-size ratio `h_new / h`, ≥ 1; default 10 (dopri5.f `FAC2`).
    #[serde(with = "bits::scalar")]
    pub fac_max: f64,
    /// PI stabilisation exponent β in [0, 0.2]; default 0.04 (Hairer), 0 = I controller.
    #[serde(with = "bits::scalar")]
    pub beta: f64,
}

impl<const N: usize> Options<N> {
    /// Hairer's defaults with the given tolerances.
    pub fn new(rtol: f64, atol: [f64; N]) -> Self {
        Options {
            rtol,
            atol,
            h_max: f64::INFINITY,
            h_init: 0.0,
            h_min: 0.0,
            max_steps_per_call: 100_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.04,
        }
    }

    /// Hairer's defaults with one absolute tolerance for every component.
    pub fn scalar(rtol: f64, atol: f64) -> Self {
        Self::new(rtol, [atol; N])
    }

    /// Checks every option; the error names the option and its value.
    pub fn validate(&self) -> Result<(), InvalidInput> {
        let bad = |name, index, value, requirement| Err(InvalidInput { name, index, value, requirement });
        if !(self.rtol >= 0.0 && self.rtol.is_finite()) {
            return bad("rtol", None, self.rtol, "must be finite and >= 0");
        }
        for (i, &a) in self.atol.iter().enumerate() {
            if !(a > 0.0 && a.is_finite()) {
                return bad("atol", Some(i), a, "must be finite and > 0");
            }
        }
        if !(self.h_max > 0.0) {
            return bad("h_max", None, self.h_max, "must be > 0 (f64::INFINITY for no limit)");
        }
        if !(self.h_init >= 0.0 && self.h_init.is_finite()) {
            return bad("h_init", None, self.h_init, "must be finite and >= 0 (0 = automatic)");
        }
        if !(self.h_min >= 0.0 && self.h_min.is_finite()) {
            return bad("h_min", None, self.h_min, "must be finite and >= 0");
        }
        if self.max_steps_per_call == 0 {
            return bad("max_steps_per_call", None, 0.0, "must be >= 1");
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return bad("safety", None, self.safety, "must be in (0, 1)");
        }
        if !(self.fac_min > 0.0 && self.fac_min <= 1.0) {
            return bad("fac_min", None, self.fac_min, "must be in (0, 1]");
        }
        if !(self.fac_max >= 1.0 && self.fac_max.is_finite()) {
            return bad("fac_max", None, self.fac_max, "must be finite and >= 1");
        }
        if !(self.beta >= 0.0 && self.beta <= 0.2) {
            return bad("beta", None, self.beta, "must be in [0, 0.2]");
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// An argument, option or state value outside its domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvalidInput {
    /// Name of the argument or option (e.g. `"t_max"`, `"atol"`, `"y"`).
    pub name: &'static str,
    /// Component index for array arguments.
    pub index: Option<usize>,
    /// The offending value.
    pub value: f64,
    /// What the value must satisfy.
    pub requirement: &'static str,
}

impl fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "invalid {}[{}] = {}: {}", self.name, i, self.value, self.requirement),
            None => write!(f, "invalid {} = {}: {}", self.name, self.value, self.requirement),
        }
    }
}

impl std::error::Error for InvalidInput {}

/// Why a call of [`Dopri5::step`] or [`Dopri5::integrate_to`] failed. In every case the
/// accepted state is the one after the last accepted step.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegratorError<E> {
    /// The right-hand side returned `Err(error)` when evaluated at time `t`.
    Rhs { t: f64, error: E },
    /// A right-hand-side output component (`quantity = "dy/dt"`), a component of the new
    /// solution (`"y"`, overflow), the error estimate (`"error estimate"`) or the automatic
    /// initial step (`"initial step"`) was NaN or infinite.
    NonFinite { t: f64, quantity: &'static str, index: Option<usize>, value: f64 },
    /// The step size fell below `h_min` or below the resolution `10 ε |t|` of `t`.
    StepSizeUnderflow { t: f64, h: f64 },
    /// `max_steps` step attempts in one call did not reach the target.
    TooManySteps { t: f64, max_steps: u64 },
    /// An argument, an option or the state is invalid.
    InvalidInput(InvalidInput),
}

impl<E: fmt::Display> fmt::Display for IntegratorError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntegratorError::Rhs { t, error } => {
                write!(f, "right-hand side failed at t = {t}: {error}")
            }
            IntegratorError::NonFinite { t, quantity, index: Some(i), value } => {
                write!(f, "non-finite {quantity}[{i}] = {value} at t = {t}")
            }
            IntegratorError::NonFinite { t, quantity, index: None, value } => {
                write!(f, "non-finite {quantity} = {value} at t = {t}")
            }
            IntegratorError::StepSizeUnderflow { t, h } => {
                write!(f, "step size underflow at t = {t}: h = {h}")
            }
            IntegratorError::TooManySteps { t, max_steps } => {
                write!(f, "more than max_steps_per_call = {max_steps} step attempts; stopped at t = {t}")
            }
            IntegratorError::InvalidInput(e) => e.fmt(f),
        }
    }
}

/// For any displayable `E` (also `String`, `&str`), so `?` into `Box<dyn Error>` works; the
/// right-hand side's error is part of the message, not a `source()`.
impl<E: fmt::Debug + fmt::Display> std::error::Error for IntegratorError<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            IntegratorError::InvalidInput(e) => Some(e),
            _ => None,
        }
    }
}

impl<E> From<InvalidInput> for IntegratorError<E> {
    fn from(e: InvalidInput) -> Self {
        IntegratorError::InvalidInput(e)
    }
}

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

/// The low-order embedded pair of [`Dopri5::step_short`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShortMethod {
    /// Heun's method (order 2) with explicit Euler embedded: 2 evaluations.
    Heun,
    /// Kutta's third-order method with the midpoint rule embedded: 3 evaluations.
    Kutta,
}

/// An event found by [`Dopri5::locate_event`] in the last accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// The located time: the upper end of the final bracket, the earliest time found at
    /// which the event function is positive (the event has certainly happened there).
    pub t: f64,
    /// Which event function (its index in the returned array).
    pub index: usize,
}

// ---------------------------------------------------------------------------------------------
// The integrator
// ---------------------------------------------------------------------------------------------

/// Adaptive Dormand–Prince 5(4) integrator for `N` equations. See the crate docs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Dopri5<const N: usize> {
    options: Options<N>,
    /// Current (last accepted) time and state.
    #[serde(with = "bits::scalar")]
    t: f64,
    #[serde(with = "bits::array")]
    y: [f64; N],
    /// Start of the last accepted step; `== t` after `new`/`restart`.
    #[serde(with = "bits::scalar")]
    t_prev: f64,
    #[serde(with = "bits::array")]
    y_prev: [f64; N],
    /// Proposed next step; 0 = unknown (HINIT runs at the next step).
    #[serde(with = "bits::scalar")]
    h: f64,
    /// Width of the step the dense coefficients belong to (`H` in `CONTD5`).
    #[serde(with = "bits::scalar")]
    h_dense: f64,
    /// Dense output coefficients `CONT(NRD+1..5 NRD)` of dopri5.f (the first block is `y_prev`).
    #[serde(with = "bits::matrix4")]
    dense: [[f64; N]; 4],
    /// FSAL stage f(t, y), valid if `fsal_valid`.
    #[serde(with = "bits::array")]
    k1: [f64; N],
    fsal_valid: bool,
    /// PI controller memory: error of the last accepted step (`FACOLD`).
    #[serde(with = "bits::scalar")]
    facold: f64,
    n_eval: u64,
    n_accept: u64,
    n_reject: u64,
}

/// Evaluates the right-hand side and checks its output for NaN/∞.
#[inline(always)]
fn eval<const N: usize, E>(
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
        self.y_prev = y;
        self.t_prev = t;
        self.y = y1;
        self.t = t_end;
        self.h_dense = h;
        self.fsal_valid = false;
        self.n_accept += 1;
        Ok(Some(StepInfo { t_prev: t, t: t_end, h, err, rejected: 0, reached_t_max: true }))
    }

    /// Cuts the last accepted step at `t_c ∈ [t_prev, t]`: the state becomes
    /// `(t_c, dense(t_c))`, the FSAL stage is dropped, and the dense output stays valid on
    /// `[t_prev, t_c]`. Meant for event location: [`locate_event`](Self::locate_event) on
    /// the dense output, `cut` at the event, then [`restart`](Self::restart) with the
    /// post-event state if the event changes it.
    pub fn cut(&mut self, t_c: f64) -> Result<(), InvalidInput> {
        if !(t_c >= self.t_prev && t_c <= self.t) {
            return Err(InvalidInput {
                name: "t_c",
                index: None,
                value: t_c,
                requirement: "must lie in [t_prev, t] of the last step",
            });
        }
        if t_c == self.t {
            return Ok(());
        }
        self.y = self.dense(t_c);
        self.t = t_c;
        self.fsal_valid = false;
        Ok(())
    }

    /// Locates the earliest event of the last accepted step `[t_prev, t]` on the dense output.
    ///
    /// `g(t, y)` returns `M` signed event functions at time `t` and state `y` (an event
    /// function may depend on time, e.g. through a time-varying environment, so each is
    /// evaluated at the dense output's own time); event `k` has happened when
    /// `g(t, y)[k] > 0` (the caller keeps every `g_k <= 0` at `t_prev`, e.g. by switching its
    /// mode at each event). If some `g_k(t, y(t)) > 0`, each such `k` is bracketed by bisection on
    /// [`dense`](Self::dense), keeping the upper end, for `max_bisections` halvings or until
    /// the bracket no longer halves in `f64`; the earliest of them (the lowest index on a tie)
    /// is returned. `None` when no event function is positive at `t`. Bisection rather than
    /// a secant or Illinois step needs only the sign, so an event function may be a
    /// discontinuous indicator (e.g. a force that exists only in one mode); each halving costs
    /// one `g` call. An `Err` from `g` is returned at once.
    pub fn locate_event<const M: usize, E>(
        &self,
        mut g: impl FnMut(f64, &[f64; N]) -> Result<[f64; M], E>,
        max_bisections: u32,
    ) -> Result<Option<Event>, E> {
        let at_end = g(self.t, &self.y)?;
        let (ta, tb) = (self.t_prev, self.t);
        let mut best: Option<Event> = None;
        for (k, &gk) in at_end.iter().enumerate() {
            if !(gk > 0.0) {
                continue;
            }
            let (mut lo, mut hi) = (ta, tb);
            for _ in 0..max_bisections {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid, &self.dense(mid))?[k] > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            if best.is_none_or(|e| hi < e.t) {
                best = Some(Event { t: hi, index: k });
            }
        }
        Ok(best)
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

    /// Hairer's dense output (`CONTD5`) on the last step `[t_prev, t]`. Exact (bit-identical
    /// to `y_prev()` / `y()`) at both ends; `t` outside the interval (or NaN) is clamped to it.
    pub fn dense(&self, t: f64) -> [f64; N] {
        if t >= self.t {
            return self.y;
        }
        if !(t > self.t_prev) {
            return self.y_prev;
        }
        let s = (t - self.t_prev) / self.h_dense;
        let s1 = 1.0 - s;
        let [r2, r3, r4, r5] = &self.dense;
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = self.y_prev[i] + s * (r2[i] + s1 * (r3[i] + s * (r4[i] + s1 * r5[i])));
        }
        out
    }

    /// Like [`dense`](Self::dense), but `t` outside `[t_prev, t]` is an error.
    pub fn try_dense(&self, t: f64) -> Result<[f64; N], InvalidInput> {
        if t >= self.t_prev && t <= self.t {
            Ok(self.dense(t))
        } else {
            Err(InvalidInput {
                name: "t",
                index: None,
                value: t,
                requirement: "dense output is defined on [t_prev, t] of the last step only",
            })
        }
    }

    /// Validates options, state and target before a step.
    fn check(&self, t_target: f64, name: &'static str) -> Result<(), InvalidInput> {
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
                self.y_prev = self.y;
                self.t_prev = t;
                self.y = y1;
                self.t = t_new;
                self.k1 = k7;
                self.h_dense = h;
                self.h = h_new;
                self.n_accept += 1;
                return Ok(StepInfo { t_prev: t, t: t_new, h, err, rejected, reached_t_max: clipped });
            }
            // Rejected: shrink (no PI memory) and retry; the accepted state is untouched.
            self.h = h / facc1.min(fac11 / o.safety);
            self.n_reject += 1;
            rejected += 1;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Bit-exact serde helpers: every f64 is stored as its IEEE-754 bit pattern.
//
// Written here rather than taken from serde-big-array or serde_with: serde-big-array writes
// each element as an f64, which JSON cannot hold for ±∞ (h_max defaults to ∞) and which a
// text format need not round-trip to the bit; serde_with could wrap the elements in a
// bit-pattern adapter, but for these three shapes (f64, [f64; N], [[f64; N]; 4]) that is a
// proc-macro dependency for the same ~60 lines, and the byte format of saved FMU states
// (tuples of u64) must not change under it.
// ---------------------------------------------------------------------------------------------
mod bits {
    use core::fmt;
    use core::marker::PhantomData;
    use serde::de::{self, SeqAccess, Visitor};
    use serde::ser::SerializeTuple;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub mod scalar {
        use super::*;
        pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
            s.serialize_u64(v.to_bits())
        }
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            u64::deserialize(d).map(f64::from_bits)
        }
    }

    /// `[f64; N]` as a fixed-length tuple of `u64` bit patterns.
    pub struct ArrRef<'a, const N: usize>(pub &'a [f64; N]);
    pub struct Arr<const N: usize>(pub [f64; N]);

    impl<const N: usize> Serialize for ArrRef<'_, N> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut t = s.serialize_tuple(N)?;
            for v in self.0 {
                t.serialize_element(&v.to_bits())?;
            }
            t.end()
        }
    }

    impl<'de, const N: usize> Deserialize<'de> for Arr<N> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V<const N: usize>;
            impl<'de, const N: usize> Visitor<'de> for V<N> {
                type Value = Arr<N>;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    write!(f, "a sequence of {N} f64 bit patterns (u64)")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Arr<N>, A::Error> {
                    let mut out = [0.0; N];
                    for (i, o) in out.iter_mut().enumerate() {
                        let b: u64 =
                            seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                        *o = f64::from_bits(b);
                    }
                    if seq.next_element::<de::IgnoredAny>()?.is_some() {
                        return Err(de::Error::invalid_length(N + 1, &self));
                    }
                    Ok(Arr(out))
                }
            }
            d.deserialize_tuple(N, V::<N>)
        }
    }

    pub mod array {
        use super::*;
        pub fn serialize<const N: usize, S: Serializer>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
            ArrRef(v).serialize(s)
        }
        pub fn deserialize<'de, const N: usize, D: Deserializer<'de>>(d: D) -> Result<[f64; N], D::Error> {
            Arr::<N>::deserialize(d).map(|a| a.0)
        }
    }

    pub mod matrix4 {
        use super::*;
        pub fn serialize<const N: usize, S: Serializer>(m: &[[f64; N]; 4], s: S) -> Result<S::Ok, S::Error> {
            let mut t = s.serialize_tuple(4)?;
            for row in m {
                t.serialize_element(&ArrRef(row))?;
            }
            t.end()
        }
        pub fn deserialize<'de, const N: usize, D: Deserializer<'de>>(
            d: D,
        ) -> Result<[[f64; N]; 4], D::Error> {
            struct V<const N: usize>(PhantomData<[f64; N]>);
            impl<'de, const N: usize> Visitor<'de> for V<N> {
                type Value = [[f64; N]; 4];
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    write!(f, "4 sequences of {N} f64 bit patterns (u64)")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                    let mut out = [[0.0; N]; 4];
                    for (i, o) in out.iter_mut().enumerate() {
                        let r: Arr<N> =
                            seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                        *o = r.0;
                    }
                    if seq.next_element::<de::IgnoredAny>()?.is_some() {
                        return Err(de::Error::invalid_length(5, &self));
                    }
                    Ok(out)
                }
            }
            d.deserialize_tuple(4, V::<N>(PhantomData))
        }
    }
}
