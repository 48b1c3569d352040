//! The common functions of the instance's life: fmi2Instantiate and fmi2FreeInstance,
//! fmi2SetDebugLogging, fmi2SetupExperiment, the initialization mode, fmi2Terminate, fmi2Reset.

use std::cell::UnsafeCell;
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use model_description::VrIndex;

use super::values::build_index;
use super::{call, in_slice, instance_ref, opt_str, panic_message, trace, warned_status};
use super::{Inner, Instance, INSTANCE_MAGIC};
use crate::ffi::*;
use crate::log::{self, Env, LogState, Logger};
use crate::machine::{Func, State};
use crate::model::{Experiment, Fmi2Model, InstantiateContext};
use crate::serial::Layer;
use crate::uri::resource_path;

// ---------------------------------------------------------------------------------------
// Instantiation
// ---------------------------------------------------------------------------------------

/// What instantiation builds before the instance is assembled: the model, its logging
/// state, the value-reference index and the GUID.
type Built<M> = (M, LogState, VrIndex, String);

/// `fmi2Instantiate`.
///
/// # Safety
/// The arguments must be as the FMI 2.0 standard describes (strings NUL-terminated or NULL,
/// `functions` NULL or pointing to a callback struct).
pub unsafe fn instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // The callback struct is copied: the importer may free or reuse it after this call.
    // SAFETY: non-NULL, points to the importer's struct (read unaligned to be tolerant).
    let cb: fmi2CallbackFunctions = unsafe { std::ptr::read_unaligned(functions) };
    let Some(logger) = cb.logger else {
        return std::ptr::null_mut();
    };
    // SAFETY: the standard's string arguments are NULL or NUL-terminated, and live for
    // the call.
    let name_c = unsafe { opt_str(instance_name) }.map(CStr::to_owned);
    // SAFETY: as above.
    let guid_arg = unsafe { opt_str(fmu_guid) };
    // SAFETY: as above.
    let location_arg = unsafe { opt_str(fmu_resource_location) };
    let env = match Env::new(
        logger,
        cb.componentEnvironment,
        name_c.clone().unwrap_or_default(),
        M::log_categories(),
    ) {
        Ok(e) => e,
        Err(msg) => {
            // Log with the layer's categories only.
            if let Ok(e) = Env::new(logger, cb.componentEnvironment, name_c.unwrap_or_default(), &[]) {
                e.log_unbuffered(fmi2Error, log::CAT_ERROR, &format!("fmi2Instantiate: {msg}"));
            }
            return std::ptr::null_mut();
        }
    };
    let r = catch_unwind(AssertUnwindSafe(|| -> Result<Built<M>, String> {
        let Some(name_c) = name_c else {
            return Err("instanceName is NULL".into());
        };
        let name = name_c.to_string_lossy();
        match fmu_type {
            fmi2CoSimulation => {}
            fmi2ModelExchange => {
                return Err("fmuType = fmi2ModelExchange, but this FMU implements Co-Simulation only".into())
            }
            t => {
                return Err(format!(
                    "fmuType = {t} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ))
            }
        }
        let guid = guid_arg.ok_or("fmuGUID is NULL")?.to_string_lossy();
        let location = location_arg.map(|s| s.to_string_lossy());
        let resources = location.as_deref().and_then(resource_path);
        let mut log_state = LogState::new(&env, logging_on != 0);
        if let (Some(loc), None) = (&location, &resources) {
            log_state.emit(
                &env,
                fmi2Warning,
                log::CAT_WARNING,
                format_args!(
                    "fmi2Instantiate: fmuResourceLocation = \"{loc}\" is not a local file URI; \
                     the model gets no resource directory"
                ),
            );
        }
        let expected = M::guid(resources.as_deref())
            .map_err(|e| format!("cannot determine the GUID of this FMU: {e}"))?;
        if *guid != *expected {
            return Err(format!(
                "fmuGUID = \"{guid}\" does not match the GUID of this FMU, \"{expected}\" (is the \
                 modelDescription.xml from another build of this FMU?)"
            ));
        }
        let location_text = location.as_deref().map_or_else(|| "NULL".to_string(), |l| format!("\"{l}\""));
        trace(
            &env,
            &mut log_state,
            format_args!(
                "fmi2Instantiate(instanceName = \"{name}\", fmuGUID = \"{guid}\", fmuResourceLocation = \
                 {location_text}, visible = {visible}, loggingOn = {logging_on})"
            ),
        );
        let ctx = InstantiateContext {
            instance_name: &name,
            resource_location: location.as_deref(),
            resources: resources.clone(),
            logging_on: logging_on != 0,
            visible: visible != 0,
        };
        let model = M::instantiate(&ctx, &mut Logger::new(&env, &mut log_state))?;
        let index = build_index(model.variables())?;
        Ok((model, log_state, index, expected))
    }));
    match r {
        Ok(Ok((model, log_state, index, guid))) => {
            let inst = Box::new(Instance {
                magic: AtomicU64::new(INSTANCE_MAGIC),
                busy: AtomicBool::new(false),
                env,
                inner: UnsafeCell::new(Inner {
                    model,
                    log: log_state,
                    lay: Layer::initial(),
                    index,
                    guid,
                    strings: Vec::new(),
                    states: Vec::new(),
                }),
            });
            Box::into_raw(inst) as fmi2Component
        }
        Ok(Err(msg)) => {
            env.log_unbuffered(fmi2Error, log::CAT_ERROR, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        }
        Err(p) => {
            env.log_unbuffered(
                fmi2Fatal,
                log::CAT_FATAL,
                &format!("fmi2Instantiate: internal error (panic: {})", panic_message(&*p)),
            );
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance`: also frees the FMU states the importer did not free.
///
/// # Safety
/// `c` must be NULL or a handle from `fmi2Instantiate` of this model, not yet freed.
pub unsafe fn free_instance<M: Fmi2Model>(c: fmi2Component) {
    // SAFETY: `c` is NULL or a handle from fmi2Instantiate (the function's contract).
    let Some(inst) = (unsafe { instance_ref::<M>(c) }) else {
        return;
    };
    let Some(guard) = inst.enter() else {
        inst.env.log_unbuffered(
            fmi2Error,
            log::CAT_ERROR,
            "fmi2FreeInstance: called while another call on this instance is in progress; not freed",
        );
        return;
    };
    {
        // SAFETY: exclusive through the busy flag.
        let inner = unsafe { &mut *inst.inner.get() };
        trace(&inst.env, &mut inner.log, format_args!("fmi2FreeInstance"));
    }
    inst.magic.store(0, Ordering::Release);
    // The memory goes away with the instance: do not release the flag afterwards.
    std::mem::forget(guard);
    // SAFETY: created by Box::into_raw in `instantiate`; the magic is cleared, so a second
    // free of the same handle is (most likely) detected instead of freeing twice.
    let boxed = unsafe { Box::from_raw(c as *mut Instance<M>) };
    // The instance's FMU states go with it (they are boxes in `states`).
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// `fmi2GetTypesPlatform` (generic like every function of the export list, though it
/// does not depend on the model).
///
/// # Safety
/// None: safe to call in any state, also without an instance.
pub unsafe fn types_platform<M: Fmi2Model>() -> *const fmi2Char {
    fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`; as [`types_platform`].
///
/// # Safety
/// None.
pub unsafe fn version<M: Fmi2Model>() -> *const fmi2Char {
    fmi2Version.as_ptr()
}

// ---------------------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------------------

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// As the standard: `categories` NULL or pointing to `n_categories` C strings.
pub unsafe fn set_debug_logging<M: Fmi2Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `categories` points to `n_categories` string pointers (the standard).
    let names = unsafe { in_slice("categories", "nCategories", categories, n_categories) }
        // SAFETY: each is NULL or a NUL-terminated string (the standard).
        .map(|ps| ps.iter().map(|&p| unsafe { opt_str(p) }).collect::<Vec<_>>());
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::SetDebugLogging,
        format_args!("fmi2SetDebugLogging(loggingOn = {logging_on}, nCategories = {n_categories})"),
        |env, inner| {
            let on = logging_on != 0;
            let names = names?;
            if names.is_empty() {
                inner.log.enabled = if on { env.all_mask() } else { 0 };
                return Ok(fmi2OK);
            }
            let mut mask = 0u64;
            for (i, name) in names.iter().enumerate() {
                let name = name.ok_or_else(|| format!("categories[{i}] is NULL"))?;
                let idx = env.category_index(name.to_str().unwrap_or("")).ok_or_else(|| {
                    format!(
                        "unknown log category \"{}\" (categories[{i}]); known: {}",
                        name.to_string_lossy(),
                        env.category_names().join(", ")
                    )
                })?;
                mask |= 1 << idx;
            }
            if mask & (1 << log::CAT_ALL) != 0 {
                mask = env.all_mask();
            }
            if on {
                inner.log.enabled = mask;
            } else {
                inner.log.enabled &= !mask;
            }
            Ok(fmi2OK)
        },
    )
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` as for every function: NULL or a live handle of this model.
pub unsafe fn setup_experiment<M: Fmi2Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::SetupExperiment,
        format_args!(
            "fmi2SetupExperiment(toleranceDefined = {tolerance_defined}, tolerance = {tolerance}, \
                 startTime = {start_time}, stopTimeDefined = {stop_time_defined}, stopTime = {stop_time})"
        ),
        |env, inner| {
            let tol = (tolerance_defined != 0).then_some(tolerance);
            if let Some(t) = tol {
                if !(t > 0.0 && t.is_finite()) {
                    return Err(format!("tolerance = {t} must be positive and finite"));
                }
            }
            if !start_time.is_finite() {
                return Err(format!("startTime = {start_time} is not finite"));
            }
            let stop = (stop_time_defined != 0).then_some(stop_time);
            if let Some(s) = stop {
                if !(s.is_finite() && s >= start_time) {
                    return Err(format!(
                        "stopTime = {s} must be finite and not before startTime = {start_time}"
                    ));
                }
            }
            let exp = Experiment { tolerance: tol, start_time, stop_time: stop };
            inner.model.setup_experiment(&exp, &mut Logger::new(env, &mut inner.log))?;
            inner.lay.time = start_time;
            inner.lay.start_time = start_time;
            inner.lay.stop_time = stop;
            inner.lay.tolerance = tol;
            inner.lay.setup_done = true;
            Ok(warned_status(&inner.log))
        },
    )
}

/// [`call`] for a function that takes only the handle, traced by its name: the model's
/// `run`, then `after` on the instance; fmi2OK, or fmi2Warning after a logged warning.
///
/// # Safety
/// `c` NULL or a live handle of this model.
unsafe fn transition<M: Fmi2Model>(
    c: fmi2Component,
    func: Func,
    run: fn(&mut M, &mut Logger<'_>) -> Result<(), String>,
    after: impl FnOnce(&mut Inner<M>),
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the caller's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(inst, func, format_args!("{}", func.name()), |env, inner| {
        run(&mut inner.model, &mut Logger::new(env, &mut inner.log))?;
        after(inner);
        Ok(warned_status(&inner.log))
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live handle of this model (the function's contract).
    let inst = unsafe { instance_ref::<M>(c) };
    call::<M>(
        inst,
        Func::EnterInitializationMode,
        format_args!("fmi2EnterInitializationMode"),
        |env, inner| {
            if !inner.lay.setup_done {
                // The standard requires fmi2SetupExperiment first; importers that skip it
                // get the defaults (start 0, no tolerance, no stop time).
                let exp = Experiment { tolerance: None, start_time: 0.0, stop_time: None };
                inner.model.setup_experiment(&exp, &mut Logger::new(env, &mut inner.log))?;
                inner.lay.time = 0.0;
                inner.lay.start_time = 0.0;
                inner.lay.setup_done = true;
            }
            inner.model.enter_initialization_mode(&mut Logger::new(env, &mut inner.log))?;
            inner.lay.state = State::InitializationMode;
            Ok(warned_status(&inner.log))
        },
    )
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let after = |inner: &mut Inner<M>| {
        inner.lay.state = State::StepComplete;
        inner.lay.last_successful_time = inner.lay.time;
        inner.lay.terminated = false;
    };
    // SAFETY: the function's contract.
    unsafe { transition::<M>(c, Func::ExitInitializationMode, M::exit_initialization_mode, after) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let after = |inner: &mut Inner<M>| inner.lay.state = State::Terminated;
    // SAFETY: the function's contract.
    unsafe { transition::<M>(c, Func::Terminate, M::terminate, after) }
}

/// `fmi2Reset`: back to the instantiated state with every variable at its start value.
///
/// # Safety
/// `c` NULL or a live handle of this model.
pub unsafe fn reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let after = |inner: &mut Inner<M>| {
        inner.lay = Layer::initial();
        inner.strings.clear();
    };
    // SAFETY: the function's contract.
    unsafe { transition::<M>(c, Func::Reset, M::reset, after) }
}
