//! The instance behind an `fmi2Component` handle, and the generic implementation of every
//! FMI function (the `export_fmi2!` macro forwards each C symbol here).
//!
//! An instance is one heap block (`Box<Instance<M>>`); nothing lives in statics, so any
//! number of instances run independently, each from whatever thread calls it. A
//! per-instance busy flag rejects overlapping calls on one instance (the standard forbids
//! them; a logger callback that calls back into the FMU is one way to make them).
//!
//! This module holds the instance and the glue every function goes through ([`call`]: busy
//! flag, state machine, panics; the argument conversions); the functions are in one
//! submodule per interface: `common` (instantiation, logging, experiment, initialization,
//! terminate, reset), `values` (get/set), `cosim` (doStep, status), `fmu_state` (FMU states
//! and their serialization) and `unsupported`.

#![allow(non_upper_case_globals)] // the C constant names of the standard

mod common;
mod cosim;
mod fmu_state;
mod unsupported;
mod values;

use std::cell::UnsafeCell;
use std::ffi::{c_char, CStr, CString};
use std::mem::MaybeUninit;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use model_description::VrIndex;

use crate::ffi::*;
use crate::log::{self, Env, LogState};
use crate::machine::{Func, State};
use crate::model::Fmi2Model;
use crate::serial::Layer;

pub use common::*;
pub use cosim::*;
pub use fmu_state::*;
pub use unsupported::*;
pub use values::*;

use fmu_state::FmuState;

const INSTANCE_MAGIC: u64 = 0x464d_4932_494e_5354; // "FMI2INST"

/// `repr(C)`: the magic is the first 8 bytes, so the check of a foreign or freed handle
/// reads no further than any pointer to a word of memory allows.
#[repr(C)]
pub(crate) struct Instance<M: Fmi2Model> {
    magic: AtomicU64,
    busy: AtomicBool,
    env: Env,
    inner: UnsafeCell<Inner<M>>,
}

pub(crate) struct Inner<M: Fmi2Model> {
    model: M,
    log: LogState,
    lay: Layer,
    /// Value reference -> index into `model.variables()`.
    index: VrIndex,
    /// This FMU's GUID (checked at instantiation, written into serialized states).
    guid: String,
    /// The strings handed out by the last `fmi2GetString`.
    strings: Vec<CString>,
    /// FMU states handed out and not yet freed. The `fmi2FMUstate` handle of a state is the
    /// address of its box, which does not move while the box lives here; handles are only
    /// compared with these addresses, never dereferenced.
    states: Vec<Box<FmuState<M::State>>>,
}

/// Access to the instance behind the handle: checked for NULL and (cheaply) for being ours.
///
/// # Safety
/// `c` NULL or a handle returned by `fmi2Instantiate` of this model and not yet freed.
unsafe fn instance_ref<'a, M: Fmi2Model>(c: fmi2Component) -> Option<&'a Instance<M>> {
    if c.is_null() || !(c as usize).is_multiple_of(std::mem::align_of::<Instance<M>>()) {
        return None;
    }
    // SAFETY: the importer passes a handle returned by fmi2Instantiate and not yet freed;
    // the magic check catches some misuse (double free, a foreign pointer) on top.
    let inst = unsafe { &*(c as *const Instance<M>) };
    (inst.magic.load(Ordering::Acquire) == INSTANCE_MAGIC).then_some(inst)
}

struct BusyGuard<'a>(&'a AtomicBool);
impl Drop for BusyGuard<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl<M: Fmi2Model> Instance<M> {
    fn enter(&self) -> Option<BusyGuard<'_>> {
        self.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .ok()
            .map(|_| BusyGuard(&self.busy))
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> &str {
    if let Some(s) = p.downcast_ref::<&str>() {
        s
    } else if let Some(s) = p.downcast_ref::<String>() {
        s
    } else {
        "non-string panic payload"
    }
}

fn hint(func: Func) -> &'static str {
    match func {
        Func::CancelStep => {
            " (fmi2DoStep of this FMU is synchronous, so there is never a step in progress to cancel)"
        }
        Func::DoStep => " (fmi2DoStep is allowed in stepComplete only)",
        _ => "",
    }
}

/// Run `f` on the instance `inst` (`None`: the handle was NULL or not ours, fmi2Error): the
/// busy check, the state-machine check, the trace of the call (`args`, under logFmiCalls),
/// panic catching, and the state transitions that follow from the result (fmi2Error ->
/// error, panic -> fatal). `f` returns the status, or `Err(message)` for fmi2Error. Each FMI function first turns its raw arguments into
/// references (the handle with [`instance_ref`], arrays with [`in_slice`] and
/// [`out_slice`]); `f` is safe code.
fn call<M: Fmi2Model>(
    inst: Option<&Instance<M>>,
    func: Func,
    args: std::fmt::Arguments<'_>,
    f: impl FnOnce(&Env, &mut Inner<M>) -> Result<fmi2Status, String>,
) -> fmi2Status {
    let Some(inst) = inst else {
        return fmi2Error;
    };
    let Some(_guard) = inst.enter() else {
        inst.env.log_unbuffered(
            fmi2Error,
            log::CAT_ERROR,
            &format!(
                "{}: called while another call on this instance is in progress (concurrent or \
                 reentrant use of one instance is not allowed)",
                func.name()
            ),
        );
        return fmi2Error;
    };
    let env = &inst.env;
    // SAFETY: the busy flag gives this call exclusive access to `inner`.
    let inner = unsafe { &mut *inst.inner.get() };
    let state = inner.lay.state;
    if !func.allowed_in(state) {
        inner.log.emit(
            env,
            fmi2Error,
            log::CAT_ERROR,
            format_args!("{}: illegal call sequence in state {}{}", func.name(), state.name(), hint(func)),
        );
        if state != State::Fatal {
            inner.lay.state = State::Error;
        }
        return fmi2Error;
    }
    inner.log.warned = false;
    let r = catch_unwind(AssertUnwindSafe(|| {
        trace(env, &mut inner.log, args);
        f(env, &mut *inner)
    }));
    // SAFETY: as above; the closure and its borrow are gone.
    let inner = unsafe { &mut *inst.inner.get() };
    match r {
        Ok(Ok(status)) => {
            if status == fmi2Error {
                inner.lay.state = State::Error;
            }
            status
        }
        Ok(Err(msg)) => {
            inner.log.emit(env, fmi2Error, log::CAT_ERROR, format_args!("{}: {}", func.name(), msg));
            inner.lay.state = State::Error;
            fmi2Error
        }
        Err(p) => {
            inner.lay.state = State::Fatal;
            inner.log.emit(
                env,
                fmi2Fatal,
                log::CAT_FATAL,
                format_args!(
                    "{}: internal error (panic: {}); the instance is unusable, only \
                     fmi2FreeInstance is allowed",
                    func.name(),
                    panic_message(&*p)
                ),
            );
            fmi2Fatal
        }
    }
}

fn trace(env: &Env, st: &mut LogState, args: std::fmt::Arguments<'_>) {
    if st.is_enabled(log::CAT_CALLS) {
        st.emit(env, fmi2OK, log::CAT_CALLS, args);
    }
}

fn warned_status(st: &LogState) -> fmi2Status {
    if st.warned {
        fmi2Warning
    } else {
        fmi2OK
    }
}

/// A C string argument: `None` for NULL.
///
/// # Safety
/// `p` NULL or a NUL-terminated string that outlives `'a` unchanged.
unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a CStr> {
    // SAFETY: non-NULL, and NUL-terminated and live by the caller's contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
}

/// An importer's (pointer, count) array argument as a slice, made once at the boundary so
/// that the rest of the function is safe code: empty for `n` = 0 (whatever the pointer),
/// an error naming the argument for NULL with `n` > 0.
///
/// # Safety
/// A non-NULL `p` with `n` > 0 points to `n` initialized, aligned `T`s, not written to by
/// anyone else for `'a` (the FMI 2.0 contract of every array argument).
unsafe fn in_slice<'a, T>(name: &str, count: &str, p: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{name} is NULL with {count} = {n}"));
    }
    // SAFETY: non-NULL, `n` elements, by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// An importer's output array as a slice of possibly uninitialized slots; as [`in_slice`].
///
/// # Safety
/// A non-NULL `p` with `n` > 0 points to `n` aligned, writable `T` slots that nobody else
/// reads or writes for `'a`.
unsafe fn out_slice<'a, T>(
    name: &str,
    count: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [MaybeUninit<T>], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{name} is NULL with {count} = {n}"));
    }
    // SAFETY: non-NULL, `n` writable slots, by the caller's contract; MaybeUninit asks
    // nothing of their contents.
    Ok(unsafe { std::slice::from_raw_parts_mut(p.cast::<MaybeUninit<T>>(), n) })
}
