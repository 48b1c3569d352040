//! The layer through its exported C symbols, driven as an importer would.
//!
//! One test binary, one module per area; the importer-side helpers shared by all are here.

mod alloc;
#[path = "../common/mod.rs"]
mod common;
mod cosim;
mod fmu_state;
mod lifecycle;
mod logging;
mod machine;
mod threads;
mod values;

use std::ffi::{c_void, CStr};
use std::ptr::{null, null_mut};

use common::lag::{self, Lag};
use common::*;
use fmi2::ffi::*;

fmi2::export_fmi2!(Lag);

// alloc counts the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

/// An instance with its own log capture.
struct Fmu {
    c: fmi2Component,
    cap: Box<Capture>,
    name: String,
}

impl Fmu {
    fn with(name: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let cap = Box::<Capture>::default();
        let cb = callbacks(&*cap);
        let n = cstr(name);
        let g = cstr(lag::GUID);
        let u = uri.map(cstr);
        let c = unsafe {
            fmi2Instantiate(
                n.as_ptr(),
                fmi2CoSimulation,
                g.as_ptr(),
                u.as_ref().map_or(null(), |u| u.as_ptr()),
                &cb,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        assert!(!c.is_null(), "instantiate failed: {:?}", cap.messages());
        Fmu { c, cap, name: name.to_string() }
    }
    fn new() -> Fmu {
        Fmu::with("lag instance", Some(RES_URI), false)
    }
    fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            fmi2SetupExperiment(self.c, fmi2False, 0.0, start, stop.is_some() as i32, stop.unwrap_or(0.0))
        }
    }
    fn init(&self) {
        assert_eq!(self.setup(0.0, None), fmi2OK);
        assert_eq!(unsafe { fmi2EnterInitializationMode(self.c) }, fmi2OK);
        assert_eq!(unsafe { fmi2ExitInitializationMode(self.c) }, fmi2OK);
    }
    fn set_r(&self, vr: u32, v: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }
    fn get_r(&self, vr: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut v) };
        (s, v)
    }
    fn y(&self) -> f64 {
        let (s, v) = self.get_r(lag::Y);
        assert_eq!(s, fmi2OK, "{:?}", self.cap.messages());
        v
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2False) }
    }
    fn get_s(&self, vr: u32) -> String {
        let mut p: fmi2String = null();
        assert_eq!(unsafe { fmi2GetString(self.c, &vr, 1, &mut p) }, fmi2OK, "{:?}", self.cap.messages());
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
    fn last_error(&self) -> String {
        self.cap
            .recs
            .lock()
            .unwrap()
            .iter()
            .rev()
            .find(|r| r.status == fmi2Error || r.status == fmi2Fatal)
            .map(|r| r.message.clone())
            .unwrap_or_default()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// y(t) of the lag from y(0) = y0 with constant input: K u + (y0 - K u) exp(-t / tau).
fn exact(k: f64, u: f64, tau: f64, y0: f64, t: f64) -> f64 {
    k * u + (y0 - k * u) * (-t / tau).exp()
}

/// Bring an instance into a given state by legal calls.
fn in_state(s: &str) -> Fmu {
    let f = Fmu::new();
    match s {
        "instantiated" => {}
        "initializationMode" => {
            f.setup(0.0, None);
            assert_eq!(unsafe { fmi2EnterInitializationMode(f.c) }, fmi2OK);
        }
        "stepComplete" => f.init(),
        "stepFailed" => {
            f.init();
            f.set_r(lag::U, 1.0);
            f.set_r(lag::Y_LIMIT, 0.5);
            assert_eq!(f.step(0.0, 10.0), fmi2Discard);
        }
        "terminated" => {
            f.init();
            assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
        }
        "error" => {
            f.init();
            assert_eq!(f.step(0.0, -1.0), fmi2Error);
        }
        _ => unreachable!(),
    }
    f.cap.take();
    f
}

/// Run `n` steps of `h` from `t`, returning the bit patterns of y after each.
fn run(f: &Fmu, t0: f64, h: f64, n: usize) -> Vec<u64> {
    let mut t = t0;
    (0..n)
        .map(|_| {
            assert_eq!(f.step(t, h), fmi2OK, "{:?}", f.cap.messages());
            t += h;
            f.y().to_bits()
        })
        .collect()
}
