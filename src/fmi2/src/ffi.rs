//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`),
//! spelled as a C compiler on a Linux/macOS/Windows x86-64 or AArch64 target lays them out.
//! The enumerations (`fmi2Status`, `fmi2Type`, `fmi2StatusKind`) are plain `c_uint`s, as C
//! compilers represent them: a Rust `enum` received from C with an unexpected value would be
//! undefined behaviour, an integer is merely checked. `tests/abi.rs` asserts at compile time
//! that every exported function has exactly the type the standard's header declares.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

/// A C enumeration of the headers: the `c_uint` type and its items, valued as the header
/// values them.
macro_rules! c_enum {
    ($ty:ident: $($item:ident = $value:literal),+) => {
        pub type $ty = c_uint;
        $(pub const $item: $ty = $value;)+
    };
}

c_enum!(fmi2Status: fmi2OK = 0, fmi2Warning = 1, fmi2Discard = 2, fmi2Error = 3, fmi2Fatal = 4,
    fmi2Pending = 5);
c_enum!(fmi2Type: fmi2ModelExchange = 0, fmi2CoSimulation = 1);
c_enum!(fmi2StatusKind: fmi2DoStepStatus = 0, fmi2PendingStatus = 1, fmi2LastSuccessfulTime = 2,
    fmi2Terminated = 3);

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2TypesPlatform` and `fmi2Version` of the headers, NUL-terminated.
pub const fmi2TypesPlatform: &std::ffi::CStr = c"default";
pub const fmi2Version: &std::ffi::CStr = c"2.0";

/// The importer's logger: C-variadic, `message` is a printf format.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status)>;

/// `fmi2CallbackFunctions` (FMI 2.0.1+: fields not `const`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
#[allow(non_snake_case)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}
