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

/// `fmi2GetDirectionalDerivative`: not provided (providesDirectionalDerivative = false).
///
/// # Safety
/// `c` NULL or a live handle of this model; the arrays are not read.
pub unsafe fn get_directional_derivative<M: Fmi2Model>(
    c: fmi2Component,
    _unknowns: *const fmi2ValueReference,
    n_unknown: usize,
    _knowns: *const fmi2ValueReference,
    n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    let why = "(providesDirectionalDerivative is false in modelDescription.xml)";
    let args = format_args!("fmi2GetDirectionalDerivative(nUnknown = {n_unknown}, nKnown = {n_known})");
    // SAFETY: the function's contract.
    unsafe { unsupported::<M>(c, Func::GetDirectionalDerivative, args, why) }
}

/// `fmi2SetRealInputDerivatives`: not supported (canInterpolateInputs = false).
///
/// # Safety
/// `c` NULL or a live handle of this model; the arrays are not read.
pub unsafe fn set_real_input_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    let why = "(canInterpolateInputs is false in modelDescription.xml): inputs are held constant over a \
               communication step";
    let args = format_args!("fmi2SetRealInputDerivatives(nvr = {nvr})");
    // SAFETY: the function's contract.
    unsafe { unsupported::<M>(c, Func::SetRealInputDerivatives, args, why) }
}

/// `fmi2GetRealOutputDerivatives`: not supported (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// `c` NULL or a live handle of this model; the arrays are not read.
pub unsafe fn get_real_output_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    let why = "(maxOutputDerivativeOrder is 0 in modelDescription.xml)";
    let args = format_args!("fmi2GetRealOutputDerivatives(nvr = {nvr})");
    // SAFETY: the function's contract.
    unsafe { unsupported::<M>(c, Func::GetRealOutputDerivatives, args, why) }
}
