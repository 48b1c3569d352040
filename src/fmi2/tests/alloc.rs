//! The doStep path, and setting inputs and reading outputs, allocate nothing in the layer
//! (with logging of the categories involved off, the default). Measured with a counting
//! global allocator around the calls.

mod common;
#[path = "common/counting.rs"]
mod counting;

use std::ptr::null;

use common::lag::{self, Lag};
use counting::allocations;
use fmi2::ffi::*;

fmi2::export_fmi2!(Lag);

#[test]
fn do_step_set_and_get_do_not_allocate() {
    let cap = Box::<common::Capture>::default();
    let cb = common::callbacks(&*cap);
    let (n, g) = (common::cstr("alloc"), common::cstr(lag::GUID));
    unsafe {
        let c = fmi2Instantiate(n.as_ptr(), fmi2CoSimulation, g.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null());
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        let (count, ok) = allocations(|| {
            let mut t = 0.0;
            let mut ok = true;
            for i in 0..1000 {
                let u = (i % 7) as f64;
                ok &= fmi2SetReal(c, &lag::U, 1, &u) == fmi2OK;
                ok &= fmi2DoStep(c, t, 0.01, fmi2False) == fmi2OK;
                t += 0.01;
                let mut y = [0.0; 2];
                ok &= fmi2GetReal(c, [lag::Y, lag::K].as_ptr(), 2, y.as_mut_ptr()) == fmi2OK;
                let mut last = 0.0;
                ok &= fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut last) == fmi2OK;
            }
            ok
        });
        assert!(ok, "{:?}", cap.messages());
        assert_eq!(count, 0, "allocations in 1000 x (fmi2SetReal, fmi2DoStep, fmi2GetReal)");

        // With a debug category on, messages are formatted into the instance's buffer,
        // which stops growing after the first message.
        let all = common::cstr("logFmiCalls");
        let p = all.as_ptr();
        assert_eq!(fmi2SetDebugLogging(c, fmi2True, 1, &p), fmi2OK);
        let mut t = 10.0;
        for _ in 0..3 {
            fmi2DoStep(c, t, 0.01, fmi2False);
            t += 0.01;
        }
        cap.take();
        let (count, _) = allocations(|| {
            for _ in 0..100 {
                fmi2DoStep(c, t, 0.01, fmi2False);
                t += 0.01;
            }
        });
        // The C logger of the test allocates nothing; the test's sink stores each record
        // (4 Strings, and the Vec of records grows a few times): that is all there is.
        let logged = cap.take().len();
        assert_eq!(logged, 100);
        let vec_growth = (logged as f64).log2().ceil() as usize + 1;
        assert!(count <= 4 * logged + vec_growth, "{count} allocations for {logged} logged steps");
        fmi2FreeInstance(c);
    }
}
