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
//! use ode::{Dopri5, IntegratorError};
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

mod bits;
mod dense;
mod dopri5;
mod error;
mod events;
mod options;
mod short;
mod tableau;

pub use dopri5::{Dopri5, StepInfo};
pub use error::{IntegratorError, InvalidInput};
pub use events::Event;
pub use options::Options;
pub use short::ShortMethod;
