//! The aerobot FMU through its C ABI: one test binary, one module per area; the
//! instance they share is made here.

mod alloc;
mod outputs;

#[path = "../../../../fmi2/tests/common/mod.rs"]
mod common;

use std::ptr::null;

use aerobot::*;
use fmi2::ffi::*;
use fmi2::Fmi2Model;

// alloc counts the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

const ENVIRONMENT: fmi2ValueReference = 104;

/// An aerobot instance named `name`, initialized with `environment` (1 builtin, 2 inputs)
/// at time 0, logging through `cb` into `cap`.
///
/// # Safety
/// `cb` and `cap` outlive the instance.
unsafe fn initialized(
    name: &str,
    environment: i32,
    cb: &fmi2CallbackFunctions,
    cap: &common::Capture,
) -> fmi2Component {
    let guid = Aerobot::guid(None).expect("the library's GUID");
    let (n, g) = (common::cstr(name), common::cstr(&guid));
    unsafe {
        let c = fmi2Instantiate(n.as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), cb, 0, 0);
        assert!(!c.is_null(), "{:?}", cap.messages());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2SetInteger(c, &ENVIRONMENT, 1, &environment), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        c
    }
}
