//! The exported symbols have exactly the types of the standard's `fmi2FunctionTypes.h`, as
//! bindgen translates the header shipped in the `fmi-sys` crate. These are compile-time
//! assertions: a mismatch in any argument or return type fails to compile.

mod common;

use common::lag::Lag;
use fmi_sys::fmi2 as h;

fmi2::export_fmi2!(Lag);

/// Each exported function against its type in the header, and `HEADER_TYPED`, the names
/// so checked.
macro_rules! header_typed {
    ($($f:ident: $t:ident,)*) => {
        $(const _: h::$t = Some($f);)*
        const HEADER_TYPED: &[&str] = &[$(stringify!($f)),*];
    };
}

header_typed! {
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
}

// fmi2Instantiate takes a pointer to fmi2CallbackFunctions, a struct and therefore a
// distinct Rust type on each side. Its signature is asserted with the layer's struct in
// place of the header's, and the two structs are asserted to be the same: same fields,
// each of the identical type (the conversion below names every field and moves each one
// without a cast), same size, alignment and offsets.
/// The type of fmi2Instantiate with `$cb` for the callback struct.
macro_rules! instantiate_type {
    ($cb:ty) => {
        unsafe extern "C" fn(
            h::fmi2String,
            h::fmi2Type,
            h::fmi2String,
            h::fmi2String,
            *const $cb,
            h::fmi2Boolean,
            h::fmi2Boolean,
        ) -> h::fmi2Component
    };
}
const _: Option<instantiate_type!(fmi2::ffi::fmi2CallbackFunctions)> = Some(fmi2Instantiate);
const _: h::fmi2InstantiateTYPE = None::<instantiate_type!(h::fmi2CallbackFunctions)>;

#[allow(dead_code)]
fn same_fields(c: fmi2::ffi::fmi2CallbackFunctions) -> h::fmi2CallbackFunctions {
    let fmi2::ffi::fmi2CallbackFunctions {
        logger,
        allocateMemory,
        freeMemory,
        stepFinished,
        componentEnvironment,
    } = c;
    h::fmi2CallbackFunctions { logger, allocateMemory, freeMemory, stepFinished, componentEnvironment }
}

const _: () = {
    use std::mem::{align_of, offset_of, size_of};
    type A = fmi2::ffi::fmi2CallbackFunctions;
    type B = h::fmi2CallbackFunctions;
    assert!(size_of::<A>() == size_of::<B>());
    assert!(align_of::<A>() == align_of::<B>());
    assert!(offset_of!(A, logger) == offset_of!(B, logger));
    assert!(offset_of!(A, allocateMemory) == offset_of!(B, allocateMemory));
    assert!(offset_of!(A, freeMemory) == offset_of!(B, freeMemory));
    assert!(offset_of!(A, stepFinished) == offset_of!(B, stepFinished));
    assert!(offset_of!(A, componentEnvironment) == offset_of!(B, componentEnvironment));
};

#[test]
fn constants_match_the_header() {
    use fmi2::ffi;
    assert_eq!(ffi::fmi2TypesPlatform.to_bytes_with_nul(), h::fmi2TypesPlatform);
    assert_eq!(ffi::fmi2Version.to_bytes_with_nul(), h::fmi2Version);
    assert_eq!(ffi::fmi2True as u32, h::fmi2True);
    assert_eq!(ffi::fmi2False as u32, h::fmi2False);
    // bindgen names an enumeration's item after its type: fmi2Status_fmi2OK.
    macro_rules! same_as_header {
        ($($ours:ident = $header:ident),+) => {
            $(assert_eq!(ffi::$ours, h::$header, stringify!($ours));)+
        };
    }
    same_as_header! {
        fmi2OK = fmi2Status_fmi2OK, fmi2Warning = fmi2Status_fmi2Warning,
        fmi2Discard = fmi2Status_fmi2Discard, fmi2Error = fmi2Status_fmi2Error,
        fmi2Fatal = fmi2Status_fmi2Fatal, fmi2Pending = fmi2Status_fmi2Pending,
        fmi2ModelExchange = fmi2Type_fmi2ModelExchange, fmi2CoSimulation = fmi2Type_fmi2CoSimulation,
        fmi2DoStepStatus = fmi2StatusKind_fmi2DoStepStatus, fmi2PendingStatus = fmi2StatusKind_fmi2PendingStatus,
        fmi2LastSuccessfulTime = fmi2StatusKind_fmi2LastSuccessfulTime,
        fmi2Terminated = fmi2StatusKind_fmi2Terminated
    }
}

/// The FMU shared library built from `examples/lag_fmu.rs` (cargo test builds examples).
fn example_library() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap().join("examples");
    let so = dir.join(format!("{}lag_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX));
    assert!(so.exists(), "{} missing: run `cargo test -p fmi2` (which builds the examples)", so.display());
    so
}

/// The 34 functions, each by the name `fmi2Functions.h` gives it, in the dynamic symbol
/// table of the shared library, and nothing else exported; then a short run through the
/// library loaded with dlopen, as an importer does.
#[test]
fn the_shared_library_exports_the_34_functions_and_runs() {
    // The standard's names: those the header gives a type for (checked above at compile
    // time), and fmi2Instantiate.
    let names: Vec<&str> = HEADER_TYPED.iter().copied().chain(["fmi2Instantiate"]).collect();
    assert_eq!(names.len(), 34, "{names:?}");
    let mut published = fmi2::EXPORTED_FUNCTIONS.to_vec();
    let mut standard = names.clone();
    published.sort_unstable();
    standard.sort_unstable();
    assert_eq!(published, standard, "fmi2::EXPORTED_FUNCTIONS must be the standard's 34 names");
    let so = example_library();
    let lib = unsafe { libloading::Library::new(&so) }.unwrap();
    for n in &names {
        let sym: Result<libloading::Symbol<*const ()>, _> = unsafe { lib.get(n.as_bytes()) };
        assert!(sym.is_ok(), "{n} is not exported by {}", so.display());
    }
    if let Ok(out) = std::process::Command::new("nm").args(["-D", "--defined-only"]).arg(&so).output() {
        if out.status.success() {
            let text = String::from_utf8_lossy(&out.stdout);
            let exported: Vec<&str> = text.lines().filter_map(|l| l.split_whitespace().nth(2)).collect();
            assert_eq!(exported.len(), 34, "{exported:?}");
            assert!(exported.iter().all(|e| names.contains(e)), "{exported:?}");
        }
    }

    use fmi2::ffi::*;
    use std::ptr::null;
    unsafe {
        let inst: libloading::Symbol<instantiate_type!(fmi2CallbackFunctions)> =
            lib.get(b"fmi2Instantiate").unwrap();
        let setup: libloading::Symbol<
            unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
        > = lib.get(b"fmi2SetupExperiment").unwrap();
        let enter: libloading::Symbol<unsafe extern "C" fn(fmi2Component) -> fmi2Status> =
            lib.get(b"fmi2EnterInitializationMode").unwrap();
        let exit: libloading::Symbol<unsafe extern "C" fn(fmi2Component) -> fmi2Status> =
            lib.get(b"fmi2ExitInitializationMode").unwrap();
        let set_real: libloading::Symbol<
            unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
        > = lib.get(b"fmi2SetReal").unwrap();
        let get_real: libloading::Symbol<
            unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
        > = lib.get(b"fmi2GetReal").unwrap();
        let do_step: libloading::Symbol<
            unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
        > = lib.get(b"fmi2DoStep").unwrap();
        let free: libloading::Symbol<unsafe extern "C" fn(fmi2Component)> =
            lib.get(b"fmi2FreeInstance").unwrap();

        let cap = Box::<common::Capture>::default();
        let cb = common::callbacks(&*cap);
        let (n, g) = (common::cstr("dlopened lag"), common::cstr(common::lag::GUID));
        let c = inst(n.as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null(), "{:?}", cap.messages());
        assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(enter(c), fmi2OK);
        assert_eq!(exit(c), fmi2OK);
        assert_eq!(set_real(c, &common::lag::U, 1, &1.0), fmi2OK);
        assert_eq!(do_step(c, 0.0, 1.0, 0), fmi2OK);
        let mut y = 0.0;
        assert_eq!(get_real(c, &common::lag::Y, 1, &mut y), fmi2OK);
        assert!((y - 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12, "y = {y}");
        assert_eq!(do_step(c, 0.5, 1.0, 0), fmi2Error);
        assert!(cap
            .contains("fmi2DoStep: currentCommunicationPoint = 0.5 does not match the time of the FMU, 1.0"));
        free(c);
    }
}
