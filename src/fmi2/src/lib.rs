//! # fmi2: a generic FMI 2.0 Co-Simulation export layer
//!
//! A model implements the safe trait [`Fmi2Model`]; `fmi2::export_fmi2!(MyModel);` in its
//! cdylib crate exports the 34 common and co-simulation functions of FMI 2.0 under their
//! standard names. The layer owns everything the standard asks of the C side: the
//! call-sequence state machine (each illegal call logged and answered with fmi2Error),
//! argument checks (NULL pointers, unknown value references, type mismatches, variables not
//! settable in the current state), the FMI time and communication-point checks, fmi2Discard
//! bookkeeping (`fmi2LastSuccessfulTime`, `fmi2Terminated`), logging through the importer's
//! callback, FMU-state handles and their serialization, and catching panics (fmi2Fatal). No
//! state lives in statics: every instance is one heap block behind its handle.
//!
//! See `README.md` in this crate for a walk-through.

pub mod cache;
pub mod ffi;
mod instance;
mod log;
pub mod machine;
mod model;
mod serial;
pub mod start_values;
pub mod table;
pub mod uri;

pub use cache::{Design, DesignCache, ProcessCache};
pub use log::{Logger, LAYER_LOG_CATEGORIES};
pub use model::{Experiment, Fmi2Model, InstantiateContext, SetOutcome, Step, StepOutcome};
pub use model_description;
pub use table::{Table, TableModel};

/// The generic implementations the exported symbols forward to. Not for direct use.
#[doc(hidden)]
pub mod export {
    pub use crate::instance::*;
}

/// The names of the 34 functions `export_fmi2!` exports: the FMI 2.0 common and
/// co-simulation functions of `fmi2Functions.h`. Packaging tools check a library for them.
pub const EXPORTED_FUNCTIONS: [&str; 34] = crate::__fmi2_functions!(names);

/// Every log category an FMU built on this layer uses: the layer's own
/// ([`LAYER_LOG_CATEGORIES`]) followed by the model's, without duplicates. This is the list
/// for `<LogCategories>` of modelDescription.xml.
pub fn log_categories<M: Fmi2Model>() -> Vec<model_description::LogCategory> {
    model_description::with_layer_log_categories(M::log_categories())
}

/// Export the FMI 2.0 common and co-simulation functions for a model type.
///
/// Use once, in the crate that is built as the FMU's shared library (`crate-type =
/// ["cdylib"]`): `fmi2::export_fmi2!(my_crate::MyModel);`
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            fn assert_model<M: $crate::Fmi2Model>() {}
            let _ = assert_model::<$model>;
        };

        // The library's destructor (ELF .fini_array: run when the library is unloaded, or
        // at exit) releases the model's process-wide caches, so that a dlclose/dlopen
        // cycle loses nothing (tests/leak/run).
        #[cfg(target_os = "linux")]
        const _: () = {
            extern "C" fn release_process_caches() {
                <$model as $crate::Fmi2Model>::release_process_caches();
            }
            #[used]
            #[unsafe(link_section = ".fini_array")]
            static RELEASE: extern "C" fn() = release_process_caches;
        };

        /// The model the exported functions forward to (the functions are in a module,
        /// where this name reaches it wherever the macro is used).
        type __Fmi2ExportedModel = $model;

        $crate::__fmi2_functions!(export);
        pub use __fmi2_exports::*;
    };
}

/// The one list of the exported functions, each with its C signature (the types of
/// `crate::ffi`) and the generic implementation in `instance` it forwards to, in the order
/// of `fmi2Functions.h`; `values` and `status` rows name only the value argument of the
/// get/set and the status families. `(names)` expands to the array of their names,
/// `(export)` to the functions themselves.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_functions {
    ($mode:ident) => {
        $crate::__fmi2_rows! { $mode []
            fmi2GetTypesPlatform() -> *const fmi2Char = types_platform;
            fmi2GetVersion() -> *const fmi2Char = version;
            fmi2SetDebugLogging(c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize,
                categories: *const fmi2String) -> fmi2Status = set_debug_logging;
            fmi2Instantiate(instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component = instantiate;
            fmi2FreeInstance(c: fmi2Component) -> () = free_instance;
            fmi2SetupExperiment(c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real,
                startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status
                = setup_experiment;
            fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status = enter_initialization_mode;
            fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status = exit_initialization_mode;
            fmi2Terminate(c: fmi2Component) -> fmi2Status = terminate;
            fmi2Reset(c: fmi2Component) -> fmi2Status = reset;
            values fmi2GetReal(*mut fmi2Real) = get_real;
            values fmi2GetInteger(*mut fmi2Integer) = get_integer;
            values fmi2GetBoolean(*mut fmi2Boolean) = get_boolean;
            values fmi2GetString(*mut fmi2String) = get_string;
            values fmi2SetReal(*const fmi2Real) = set_real;
            values fmi2SetInteger(*const fmi2Integer) = set_integer;
            values fmi2SetBoolean(*const fmi2Boolean) = set_boolean;
            values fmi2SetString(*const fmi2String) = set_string;
            fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status = get_fmu_state;
            fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status = set_fmu_state;
            fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status = free_fmu_state;
            fmi2SerializedFMUstateSize(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize)
                -> fmi2Status = serialized_fmu_state_size;
            fmi2SerializeFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte,
                size: usize) -> fmi2Status = serialize_fmu_state;
            fmi2DeSerializeFMUstate(c: fmi2Component, serializedState: *const fmi2Byte, size: usize,
                FMUstate: *mut fmi2FMUstate) -> fmi2Status = deserialize_fmu_state;
            fmi2GetDirectionalDerivative(c: fmi2Component, vUnknown_ref: *const fmi2ValueReference,
                nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize,
                dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status
                = get_directional_derivative;
            fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize,
                order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status
                = set_real_input_derivatives;
            fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize,
                order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status
                = get_real_output_derivatives;
            fmi2DoStep(c: fmi2Component, currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real, noSetFMUStatePriorToCurrentPoint: fmi2Boolean)
                -> fmi2Status = do_step;
            fmi2CancelStep(c: fmi2Component) -> fmi2Status = cancel_step;
            status fmi2GetStatus(fmi2Status) = get_status;
            status fmi2GetRealStatus(fmi2Real) = get_real_status;
            status fmi2GetIntegerStatus(fmi2Integer) = get_integer_status;
            status fmi2GetBooleanStatus(fmi2Boolean) = get_boolean_status;
            status fmi2GetStringStatus(fmi2String) = get_string_status;
        }
    };
}

/// Turns the rows of [`__fmi2_functions`] into full signatures, then expands them.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_rows {
    ($mode:ident [$($done:tt)*]) => {
        $crate::__fmi2_expand! { $mode $($done)* }
    };
    ($mode:ident [$($done:tt)*] values $name:ident($t:ty) = $imp:ident; $($rest:tt)*) => {
        $crate::__fmi2_rows! { $mode [$($done)*
            $name(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: $t) -> fmi2Status = $imp;
        ] $($rest)* }
    };
    ($mode:ident [$($done:tt)*] status $name:ident($t:ty) = $imp:ident; $($rest:tt)*) => {
        $crate::__fmi2_rows! { $mode [$($done)*
            $name(c: fmi2Component, s: fmi2StatusKind, value: *mut $t) -> fmi2Status = $imp;
        ] $($rest)* }
    };
    ($mode:ident [$($done:tt)*] $name:ident $args:tt -> $ret:ty = $imp:ident; $($rest:tt)*) => {
        $crate::__fmi2_rows! { $mode [$($done)* $name $args -> $ret = $imp;] $($rest)* }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_expand {
    (names $($name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $imp:ident;)*) => {
        [$(stringify!($name)),*]
    };
    (export $($name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $imp:ident;)*) => {
        /// The exported functions, re-exported where `export_fmi2!` is used.
        #[doc(hidden)]
        pub mod __fmi2_exports {
            use $crate::ffi::*;
            $(
                #[unsafe(no_mangle)]
                #[allow(non_snake_case)]
                pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
                    unsafe { $crate::export::$imp::<super::__Fmi2ExportedModel>($($arg),*) }
                }
            )*
        }
    };
}
