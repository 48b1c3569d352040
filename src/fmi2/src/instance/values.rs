//! Getting and setting values: fmi2Get/SetReal, Integer, Boolean and String, with the
//! value-reference, type and set-rule checks.

use std::ffi::CString;

use model_description::{VarType, Variable, VrIndex};

use super::{call, in_slice, instance_ref, opt_str, out_slice, Inner};
use crate::ffi::*;
use crate::log;
use crate::machine::{may_set, Func};
use crate::model::{Fmi2Model, SetOutcome};

/// The base type class an fmi2Get/SetXXX function works on.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    fn of(t: VarType) -> Kind {
        match t {
            VarType::Real => Kind::Real,
            VarType::Integer | VarType::Enumeration(_) => Kind::Integer,
            VarType::Boolean => Kind::Boolean,
            VarType::String => Kind::String,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

fn type_name(t: VarType) -> String {
    match t {
        VarType::Enumeration(e) => format!("Enumeration {e}"),
        t => Kind::of(t).name().to_string(),
    }
}

impl<M: Fmi2Model> Inner<M> {
    /// The variable with value reference `vr`, checked to be of kind `kind`.
    fn var(&self, vr: u32, kind: Kind) -> Result<&Variable, String> {
        let row = self.index.get(vr).ok_or_else(|| format!("unknown value reference {vr}"))?;
        let v = &self.model.variables()[row];
        if Kind::of(v.var_type) != kind {
            return Err(format!(
                "value reference {vr} ({}) is of type {}, not {}",
                v.name,
                type_name(v.var_type),
                kind.name()
            ));
        }
        Ok(v)
    }

    fn check_settable(&self, vr: u32, kind: Kind) -> Result<(), String> {
        let state = self.lay.state;
        let v = self.var(vr, kind)?;
        if !may_set(v, state) {
            return Err(format!(
                "value reference {vr} ({}, causality {}, variability {}) cannot be set in state {}",
                v.name,
                v.causality.as_str(),
                v.variability.as_str(),
                state.name()
            ));
        }
        Ok(())
    }
}

pub(super) fn build_index(vars: &[Variable]) -> Result<VrIndex, String> {
    // Of aliases (one value reference, several names) the first is used; they must agree
    // on the base type class, since one fmi2Get/Set function reads them all.
    for (i, j) in VrIndex::aliases(vars.iter().map(|v| v.value_reference)) {
        let (a, b) = (&vars[i], &vars[j]);
        if Kind::of(a.var_type) != Kind::of(b.var_type) {
            return Err(format!(
                "variables {} and {} share value reference {} but have different types",
                a.name, b.name, a.value_reference
            ));
        }
    }
    Ok(VrIndex::from_refs(vars.iter().map(|v| v.value_reference)))
}

/// The shared part of fmi2GetReal/Integer/Boolean: the raw arguments as references, the
/// type check of each value reference, `get` for its value.
///
/// # Safety
/// `c` NULL or a live handle of this model; `vr` and `value` arrays of `nvr` elements (or
/// anything with `nvr` = 0).
unsafe fn get_values<M: Fmi2Model, T>(
    (c, vr, nvr, value): (fmi2Component, *const fmi2ValueReference, usize, *mut T),
    func: Func,
    kind: Kind,
    get: impl Fn(&mut M, u32) -> Result<T, String>,
) -> fmi2Status {
    // SAFETY: `vr` holds `nvr` value references (the caller's contract).
    let vr = unsafe { in_slice("vr[]", "nvr", vr, nvr) };
    // SAFETY: `value` has room for `nvr` values (the caller's contract).
    let value = unsafe { out_slice("value[]", "nvr", value, nvr) };
    // SAFETY: `c` is NULL or a live handle of this model (the caller's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, func, format_args!("{}(nvr = {nvr})", func.name()), |_, inner| {
        let (vr, value) = (vr?, value?);
        for (&r, slot) in vr.iter().zip(value.iter_mut()) {
            inner.var(r, kind)?;
            slot.write(get(&mut inner.model, r)?);
        }
        Ok(fmi2OK)
    })
}

/// The shared part of fmi2SetReal/Integer/Boolean/String: the raw arguments as references,
/// the set rules of each value reference, `set` for the value; a clamped value is a logged
/// warning.
///
/// # Safety
/// As [`get_values`], `value` read-only.
unsafe fn set_values<M: Fmi2Model, T: Copy>(
    (c, vr, nvr, value): (fmi2Component, *const fmi2ValueReference, usize, *const T),
    func: Func,
    kind: Kind,
    set: impl Fn(&mut M, u32, T) -> Result<SetOutcome, String>,
) -> fmi2Status {
    // SAFETY: `value` holds `nvr` values (the caller's contract).
    let value = unsafe { in_slice("value[]", "nvr", value, nvr) };
    // SAFETY: `c` is NULL or a live handle of this model (the caller's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    // SAFETY: `vr` holds `nvr` value references (the caller's contract).
    let vr = unsafe { in_slice("vr[]", "nvr", vr, nvr) };
    call::<M>(inst, func, format_args!("{}(nvr = {nvr})", func.name()), |env, inner| {
        let (vr, value) = (vr?, value?);
        let mut status = fmi2OK;
        for (&r, &v) in vr.iter().zip(value) {
            inner.check_settable(r, kind)?;
            match set(&mut inner.model, r, v)? {
                SetOutcome::Ok => {}
                SetOutcome::Clamped(msg) => {
                    inner.log.emit(
                        env,
                        fmi2Warning,
                        log::CAT_WARNING,
                        format_args!("{}: {}", func.name(), msg),
                    );
                    status = fmi2Warning;
                }
            }
        }
        Ok(status)
    })
}
/// `fmi2GetString`: the strings stay valid until the next `fmi2GetString` or `fmi2Reset` or
/// `fmi2FreeInstance` of this instance.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn get_string<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` holds `nvr` value references (the function's contract).
    let vr = unsafe { in_slice("vr[]", "nvr", vr, nvr) };
    // SAFETY: `value` has room for `nvr` string pointers (the function's contract).
    let value = unsafe { out_slice("value[]", "nvr", value, nvr) };
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, Func::GetString, format_args!("fmi2GetString(nvr = {nvr})"), |_, inner| {
        let (vr, value) = (vr?, value?);
        if vr.is_empty() {
            return Ok(fmi2OK);
        }
        inner.strings.clear();
        for &r in vr {
            inner.var(r, Kind::String)?;
            let s = inner.model.get_string(r)?;
            let s = CString::new(s.replace('\0', "?")).unwrap_or_default();
            inner.strings.push(s);
        }
        for (slot, s) in value.iter_mut().zip(&inner.strings) {
            slot.write(s.as_ptr());
        }
        Ok(fmi2OK)
    })
}

fn var_name<M: Fmi2Model>(m: &M, vr: u32) -> &'static str {
    m.variables().iter().find(|x| x.value_reference == vr).map_or("?", |x| x.name)
}

/// fmi2GetReal, fmi2SetReal and the others of Integer and Boolean, from one row each: the
/// function, its `Func` and `Kind`, the value slot's C type, and how a value is got or set.
macro_rules! value_functions {
    ($($(#[$doc:meta])* $name:ident: $shared:ident($func:ident, $kind:ident, $slot:ty) $how:expr;)*) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// As the standard: `vr` and `value` arrays of `nvr` elements (or NULL with `nvr` = 0).
        pub unsafe fn $name<M: Fmi2Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: $slot,
        ) -> fmi2Status {
            let how = $how;
            // SAFETY: the function's contract.
            unsafe { $shared::<M, _>((c, vr, nvr, value), Func::$func, Kind::$kind, how) }
        }
    )*};
}

value_functions! {
    /// `fmi2GetReal`. A NaN from the model is an error, never handed to the importer.
    get_real: get_values(GetReal, Real, *mut fmi2Real) |m: &mut M, r| {
        let v = m.get_real(r)?;
        if v.is_nan() {
            return Err(format!("the model computed NaN for value reference {r} ({})", var_name(m, r)));
        }
        Ok(v)
    };
    /// `fmi2GetInteger` (Integer and Enumeration variables).
    get_integer: get_values(GetInteger, Integer, *mut fmi2Integer) |m: &mut M, r| m.get_integer(r);
    /// `fmi2GetBoolean`.
    get_boolean: get_values(GetBoolean, Boolean, *mut fmi2Boolean)
        |m: &mut M, r| Ok(if m.get_boolean(r)? { fmi2True } else { fmi2False });
    /// `fmi2SetReal`. NaN is refused here for every model (no FMI variable can mean it).
    set_real: set_values(SetReal, Real, *const fmi2Real) |m: &mut M, r, v: f64| {
        if v.is_nan() {
            return Err(format!("value reference {r} ({}) = NaN is not a number", var_name(m, r)));
        }
        m.set_real(r, v)
    };
    /// `fmi2SetInteger` (Integer and Enumeration variables).
    set_integer: set_values(SetInteger, Integer, *const fmi2Integer) |m: &mut M, r, v| m.set_integer(r, v);
    /// `fmi2SetBoolean` (any non-zero value is true).
    set_boolean: set_values(SetBoolean, Boolean, *const fmi2Boolean) |m: &mut M, r, v| m.set_boolean(r, v != 0);
    /// `fmi2SetString`; each string NUL-terminated.
    set_string: set_values(SetString, String, *const fmi2String) |m: &mut M, r, p: fmi2String| {
            // SAFETY: NULL or NUL-terminated, and live for the call (the function's contract).
            let s = unsafe { opt_str(p) };
            let s =
                s.ok_or_else(|| format!("value reference {r} ({}): the string is NULL", var_name(m, r)))?;
            let s = s
                .to_str()
                .map_err(|_| format!("value reference {r} ({}): the string is not UTF-8", var_name(m, r)))?;
            m.set_string(r, s)
        };
}
