//! The optional functions this layer does not provide: each is logged and answered with
//! fmi2Error, saying which modelDescription.xml capability flag rules it out. They take
//! the standard's arguments; only the counts are read (for the trace).

use super::{call, instance_ref};
use crate::ffi::*;
use crate::machine::Func;
use crate::model::Fmi2Model;

/// The refusal of `func` (traced as `args`): "not supported by this FMU" and `why`, which
/// names the capability flag.
///
/// # Safety
/// `c` NULL or a live handle of this model.
unsafe fn unsupported<M: Fmi2Model>(
    c: fmi2Component,
    func: Func,
    args: std::fmt::Arguments<'_>,
    why: &str,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the caller's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, func, args, |_, _| Err(format!("not supported by this FMU {why}")))
}

/// Each refused function: its arguments (only the counts are read), the trace of a call,
/// and why (the capability flag that rules it out).
macro_rules! refused {
    ($($(#[$doc:meta])* $f:ident($($arg:ident: $ty:ty),*) = $func:ident, $trace:literal, $why:expr;)*) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` NULL or a live handle of this model; the arrays are not read.
        pub unsafe fn $f<M: Fmi2Model>(c: fmi2Component, $($arg: $ty),*) -> fmi2Status {
            // SAFETY: the function's contract.
            unsafe { unsupported::<M>(c, Func::$func, format_args!($trace), $why) }
        }
    )*};
}

refused! {
    /// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative = false).
    get_directional_derivative(_unknowns: *const fmi2ValueReference, n_unknown: usize,
        _knowns: *const fmi2ValueReference, n_known: usize, _dv_known: *const fmi2Real,
        _dv_unknown: *mut fmi2Real) = GetDirectionalDerivative,
        "fmi2GetDirectionalDerivative(nUnknown = {n_unknown}, nKnown = {n_known})",
        "(providesDirectionalDerivative is false in modelDescription.xml)";

    /// `fmi2SetRealInputDerivatives`: not supported (canInterpolateInputs = false).
    set_real_input_derivatives(_vr: *const fmi2ValueReference, nvr: usize,
        _order: *const fmi2Integer, _value: *const fmi2Real) = SetRealInputDerivatives,
        "fmi2SetRealInputDerivatives(nvr = {nvr})",
        "(canInterpolateInputs is false in modelDescription.xml): inputs are held constant over a \
         communication step";

    /// `fmi2GetRealOutputDerivatives`: not supported (maxOutputDerivativeOrder = 0).
    get_real_output_derivatives(_vr: *const fmi2ValueReference, nvr: usize,
        _order: *const fmi2Integer, _value: *mut fmi2Real) = GetRealOutputDerivatives,
        "fmi2GetRealOutputDerivatives(nvr = {nvr})",
        "(maxOutputDerivativeOrder is 0 in modelDescription.xml)";
}
