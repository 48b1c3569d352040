//! Co-simulation: fmi2DoStep (time and communication-point checks, fmi2Discard bookkeeping),
//! the fmi2GetXXXStatus functions and fmi2CancelStep.

use super::{call, instance_ref, warned_status};
use crate::ffi::*;
use crate::log::{self, Logger};
use crate::machine::{Func, State};
use crate::model::{Fmi2Model, Step, StepOutcome};
use crate::serial::Layer;

/// `fmi2DoStep`.
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn do_step<M: Fmi2Model>(
    c: fmi2Component,
    tc: fmi2Real,
    h: fmi2Real,
    no_set_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    let args = format_args!(
        "fmi2DoStep(currentCommunicationPoint = {tc}, communicationStepSize = {h}, \
         noSetFMUStatePriorToCurrentPoint = {no_set_prior})"
    );
    call::<M>(inst, Func::DoStep, args, |env, inner| {
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communicationStepSize = {h} must be positive and finite"));
        }
        let t = inner.lay.time;
        let tol = M::COMMUNICATION_POINT_TOLERANCE * t.abs().max(1.0);
        if !tc.is_finite() || (tc - t).abs() > tol {
            return Err(format!(
                "currentCommunicationPoint = {tc:?} does not match the time of the FMU, {t:?} \
                 (tolerance {tol:e}); to go back in time use fmi2SetFMUstate"
            ));
        }
        let t_end = tc + h;
        if t_end <= t {
            // Only possible when h is below the accepted mismatch of the communication point.
            return Err(format!(
                "the step from {tc:?} by {h:?} ends at {t_end:?}, not after the time of the FMU, {t:?}"
            ));
        }
        if let Some(stop) = inner.lay.stop_time {
            let stop_tol = M::COMMUNICATION_POINT_TOLERANCE * stop.abs().max(1.0);
            if t_end > stop + stop_tol {
                return Err(format!(
                    "the step from {tc:?} by {h:?} ends at {t_end:?}, after stopTime = {stop:?}"
                ));
            }
        }
        let step = Step { t, t_end, h, no_set_fmu_state_prior: no_set_prior != 0 };
        match inner.model.do_step(&step, &mut Logger::new(env, &mut inner.log)) {
            StepOutcome::Ok => {
                inner.lay.time = t_end;
                inner.lay.last_successful_time = t_end;
                Ok(warned_status(&inner.log))
            }
            StepOutcome::Discard { reason, terminate, reached } => {
                let at = reached.filter(|r| *r >= t && *r <= t_end).unwrap_or(t);
                inner.lay.time = at;
                inner.lay.last_successful_time = at;
                inner.lay.terminated = terminate;
                inner.lay.state = State::StepFailed;
                inner.log.emit(
                    env,
                    fmi2Discard,
                    log::CAT_DISCARD,
                    format_args!(
                        "fmi2DoStep: step from {t:?} to {t_end:?} discarded: {reason} (last successful time \
                         {at:?}{})",
                        if terminate { "; the FMU requests termination" } else { "" }
                    ),
                );
                Ok(fmi2Discard)
            }
            StepOutcome::Error(msg) => Err(msg),
        }
    })
}

fn kind_name(s: fmi2StatusKind) -> &'static str {
    match s {
        fmi2DoStepStatus => "fmi2DoStepStatus",
        fmi2PendingStatus => "fmi2PendingStatus",
        fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        fmi2Terminated => "fmi2Terminated",
        _ => "?",
    }
}

/// Shared part of the fmi2GetXXXStatus functions: `answer` gives the status of kind `s`
/// this function can report. "If a status is required which cannot be retrieved by the
/// slave it returns fmi2Discard" (standard section 4.2.3).
///
/// # Safety
/// `c` NULL or a live handle of this model; `value` NULL (refused) or writable.
unsafe fn get_status_of<M: Fmi2Model, T>(
    (c, s, value): (fmi2Component, fmi2StatusKind, *mut T),
    func: Func,
    type_name: &'static str,
    answer: fn(fmi2StatusKind, &Layer) -> Option<T>,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the caller's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    // SAFETY: `value` is NULL or writable (the caller's contract).
    let value = unsafe { value.as_mut() };
    call::<M>(inst, func, format_args!("{}({})", func.name(), kind_name(s)), |env, inner| {
        if s > fmi2Terminated {
            return Err(format!("s = {s} is not an fmi2StatusKind"));
        }
        let value = value.ok_or("value is NULL")?;
        if let Some(v) = answer(s, &inner.lay) {
            *value = v;
            return Ok(fmi2OK);
        }
        let why = match s {
            fmi2DoStepStatus | fmi2PendingStatus => {
                "this FMU never returns fmi2Pending (fmi2DoStep is synchronous), so there is no \
                 asynchronous step to report on"
            }
            _ => "no such status of this type",
        };
        inner.log.emit(
            env,
            fmi2Discard,
            log::CAT_DISCARD,
            format_args!("{}: {} is not available as {type_name}: {why}", func.name(), kind_name(s)),
        );
        Ok(fmi2Discard)
    })
}

/// The fmi2GetXXXStatus functions, from one row each: the function, its `Func`, the C type
/// of the value, and which status it answers.
macro_rules! status_functions {
    ($($(#[$doc:meta])* $name:ident($func:ident, $t:ident) $answer:expr;)*) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` NULL or a live handle of this model; `value` NULL (refused) or writable.
        pub unsafe fn $name<M: Fmi2Model>(c: fmi2Component, s: fmi2StatusKind, value: *mut $t) -> fmi2Status {
            let answer: fn(fmi2StatusKind, &Layer) -> Option<$t> = $answer;
            // SAFETY: the function's contract.
            unsafe { get_status_of::<M, $t>((c, s, value), Func::$func, stringify!($t), answer) }
        }
    )*};
}

status_functions! {
    /// `fmi2GetStatus`: always fmi2Discard (no asynchronous steps).
    get_status(GetStatus, fmi2Status) |_, _| None;
    /// `fmi2GetRealStatus`: fmi2LastSuccessfulTime.
    get_real_status(GetRealStatus, fmi2Real)
        |s, lay| (s == fmi2LastSuccessfulTime).then_some(lay.last_successful_time);
    /// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status.
    get_integer_status(GetIntegerStatus, fmi2Integer) |_, _| None;
    /// `fmi2GetBooleanStatus`: fmi2Terminated.
    get_boolean_status(GetBooleanStatus, fmi2Boolean)
        |s, lay| (s == fmi2Terminated).then_some(if lay.terminated { fmi2True } else { fmi2False });
    /// `fmi2GetStringStatus`: fmi2PendingStatus is never available.
    get_string_status(GetStringStatus, fmi2String) |_, _| None;
}

/// `fmi2CancelStep`: never legal here (no step is ever in progress).
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn cancel_step<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // The state check in `call` rejects it in every state this layer can be in.
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, Func::CancelStep, format_args!("fmi2CancelStep"), |_, _| {
        Err("no asynchronous step is in progress".into())
    })
}
