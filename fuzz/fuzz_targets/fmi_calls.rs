//! Random sequences of calls of all 34 exported FMI 2.0 functions, with random arguments:
//! up to three instances (of both presets) at once, NULL and foreign handles, NULL arrays
//! with any length, arrays of any length up to their true one, unknown value references,
//! every type on every variable, non-finite values, strings that are not UTF-8 or are very
//! long, FMU states of the wrong instance, freed twice or never.
//!
//! Every call must return one of the six fmi2Status values and never fmi2Fatal (the FMU's
//! panic catcher would report a bug as fmi2Fatal; libFuzzer's panic hook aborts on it
//! first). Reals read with fmi2OK must be finite.
//!
//! fmi2ExitInitializationMode costs about a second (the shape table), so the target calls
//! it for real only when the instance is not in initialization mode (every refusal path);
//! in initialization mode the same operation restores a state saved after a real
//! initialization (fmi2DeSerializeFMUstate + fmi2SetFMUstate), which puts the instance in
//! the stepping state through the FMU's own functions. The real initialization with random
//! parameters is the target init_params.
#![no_main]

use std::ffi::CString;
use std::ptr::{null, null_mut};

use aerobot_fuzz::*;
use libfuzzer_sys::fuzz_target;

#[path = "fmi_calls/harness.rs"]
mod harness;
#[path = "fmi_calls/input.rs"]
mod input;

use harness::*;
use input::*;

fuzz_target!(|input: Input| {
    let mut w = World {
        slots: Vec::new(),
        states: Vec::new(),
        foreign: Box::new([0u64; 64]),
    };
    match input.start {
        Start::Nothing => {}
        Start::Instantiated { venus } | Start::Stepping { venus } => {
            let preset = if venus { Preset::Venus } else { Preset::Nevada };
            let c = instantiate(preset, false);
            w.slots.push((c, preset));
            if matches!(input.start, Start::Stepping { .. }) {
                let bytes = snapshot(preset);
                let mut s: fmi2FMUstate = null_mut();
                unsafe {
                    let st = fmi2DeSerializeFMUstate(
                        c,
                        bytes.as_ptr() as *const fmi2Byte,
                        bytes.len(),
                        &mut s,
                    );
                    assert_eq!(
                        st, fmi2OK,
                        "the saved state of the {preset:?} FMU is refused"
                    );
                    assert_eq!(fmi2SetFMUstate(c, s), fmi2OK);
                    assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
                }
            }
        }
    }
    for op in input.ops.into_iter().take(64) {
        unsafe { run(&mut w, op) };
    }
    for s in (0..w.states.len()).rev() {
        let (mut p, owner) = w.states[s];
        let st = unsafe { fmi2FreeFMUstate(w.slots[owner].0, &mut p) };
        status_ok(st, "fmi2FreeFMUstate at the end");
    }
    w.states.clear();
    while !w.slots.is_empty() {
        w.free_slot(0);
    }
});

unsafe fn run(w: &mut World, op: Op) {
    unsafe {
        match op {
            Op::GetTypesPlatform => {
                assert_eq!(std::ffi::CStr::from_ptr(fmi2GetTypesPlatform()), c"default")
            }
            Op::GetVersion => assert_eq!(std::ffi::CStr::from_ptr(fmi2GetVersion()), c"2.0"),
            Op::Instantiate {
                venus,
                name,
                fmu_type,
                guid,
                location,
                callbacks: cbarg,
                visible,
                logging,
            } => {
                if w.slots.len() >= 3 {
                    return;
                }
                let preset = if venus { Preset::Venus } else { Preset::Nevada };
                let r = resources(preset);
                let name = name.map(|n| cstring(&n));
                let guid_c = match &guid {
                    GuidArg::Right => Some(r.guid.clone()),
                    GuidArg::Null => None,
                    GuidArg::Other(b) => Some(cstring(b)),
                };
                let loc_c = match &location {
                    LocArg::Right => Some(r.uri.clone()),
                    LocArg::Null => None,
                    LocArg::Other(b) => Some(cstring(b)),
                };
                let mut cb = callbacks();
                if matches!(cbarg, CbArg::NullLogger) {
                    cb.logger = None;
                }
                let cbp: *const fmi2CallbackFunctions = if matches!(cbarg, CbArg::NullStruct) {
                    null()
                } else {
                    &cb
                };
                let c = fmi2Instantiate(
                    name.as_ref().map_or(null(), |s| s.as_ptr()),
                    fmu_type,
                    guid_c.as_ref().map_or(null(), |s| s.as_ptr()),
                    loc_c.as_ref().map_or(null(), |s| s.as_ptr()),
                    cbp,
                    visible,
                    logging,
                );
                let should = name.is_some()
                    && fmu_type == fmi2CoSimulation
                    && matches!(cbarg, CbArg::Logger)
                    && guid_c.as_deref() == Some(r.guid.as_c_str());
                if !c.is_null() {
                    w.slots.push((c, preset));
                } else {
                    // Only a wrong argument refuses; the right ones with the right resources
                    // always give an instance.
                    assert!(
                        !(should && matches!(location, LocArg::Right)),
                        "fmi2Instantiate refused right arguments"
                    );
                }
            }
            Op::FreeInstance(h) => {
                let c = w.handle(h);
                match w.slot_of(c) {
                    Some(i) => w.free_slot(i),
                    // NULL and foreign handles are ignored.
                    None => fmi2FreeInstance(c),
                }
            }
            Op::SetDebugLogging {
                h,
                on,
                categories,
                n_extra,
            } => {
                let c = w.handle(h);
                let st = match categories {
                    None => fmi2SetDebugLogging(c, on, n_extra as usize, null()),
                    Some(cats) => {
                        let cs: Vec<CString> = cats.iter().map(|b| cstring(b)).collect();
                        let mut ptrs: Vec<fmi2String> = cs.iter().map(|s| s.as_ptr()).collect();
                        if n_extra & 1 == 1 {
                            ptrs.push(null());
                        }
                        fmi2SetDebugLogging(c, on, ptrs.len(), ptrs.as_ptr())
                    }
                };
                status_ok(st, "fmi2SetDebugLogging");
            }
            Op::SetupExperiment {
                h,
                tol_defined,
                tol,
                start,
                stop_defined,
                stop,
            } => status_ok(
                fmi2SetupExperiment(w.handle(h), tol_defined, tol, start, stop_defined, stop),
                "fmi2SetupExperiment",
            ),
            Op::EnterInitializationMode(h) => status_ok(
                fmi2EnterInitializationMode(w.handle(h)),
                "fmi2EnterInitializationMode",
            ),
            Op::ExitInitializationMode(h) => {
                let c = w.handle(h);
                // In initialization mode: restore an initialized state instead (see above).
                if let Some(i) = w.slot_of(c) {
                    if mode_is_init(c) {
                        let bytes = snapshot(w.slots[i].1);
                        let mut s: fmi2FMUstate = null_mut();
                        let st = fmi2DeSerializeFMUstate(
                            c,
                            bytes.as_ptr() as *const fmi2Byte,
                            bytes.len(),
                            &mut s,
                        );
                        status_ok(st, "fmi2DeSerializeFMUstate (snapshot)");
                        if st == fmi2OK {
                            status_ok(fmi2SetFMUstate(c, s), "fmi2SetFMUstate (snapshot)");
                            status_ok(fmi2FreeFMUstate(c, &mut s), "fmi2FreeFMUstate (snapshot)");
                        }
                        return;
                    }
                }
                status_ok(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode");
            }
            Op::Terminate(h) => status_ok(fmi2Terminate(w.handle(h)), "fmi2Terminate"),
            Op::Reset(h) => status_ok(fmi2Reset(w.handle(h)), "fmi2Reset"),
            Op::Get(a) => {
                let Call { c, vrp, n, nvr, given, .. } = Call::of(w, &a);
                let st = match a.ty {
                    Ty::Real => {
                        let mut v = vec![0.0f64; n];
                        let st = fmi2GetReal(
                            c,
                            vrp,
                            nvr,
                            if given { v.as_mut_ptr() } else { null_mut() },
                        );
                        if st == fmi2OK {
                            for x in &v[..nvr.min(n)] {
                                assert!(x.is_finite(), "fmi2GetReal returned {x} with fmi2OK");
                            }
                        }
                        st
                    }
                    Ty::Integer => {
                        let mut v = vec![0i32; n];
                        fmi2GetInteger(c, vrp, nvr, if given { v.as_mut_ptr() } else { null_mut() })
                    }
                    Ty::Boolean => {
                        let mut v = vec![0i32; n];
                        fmi2GetBoolean(c, vrp, nvr, if given { v.as_mut_ptr() } else { null_mut() })
                    }
                    Ty::String => {
                        let mut v = vec![null(); n];
                        let st = fmi2GetString(
                            c,
                            vrp,
                            nvr,
                            if given { v.as_mut_ptr() } else { null_mut() },
                        );
                        if st == fmi2OK {
                            for &p in &v[..nvr.min(n)] {
                                assert!(!p.is_null(), "fmi2GetString returned NULL with fmi2OK");
                                std::hint::black_box(std::ffi::CStr::from_ptr(p).to_bytes().len());
                            }
                        }
                        st
                    }
                };
                status_ok(st, "fmi2Get*");
            }
            Op::Set { access, reals, ints, strings, long_string } => {
                let Call { c, vr, vrp, n, nvr, given } = Call::of(w, &access);
                let st = match access.ty {
                    Ty::Real => {
                        let mut v: Vec<f64> = (0..n)
                            .map(|k| reals.get(k).copied().unwrap_or(0.5))
                            .collect();
                        // Values in range are more interesting than the arbitrary f64s:
                        // map some of them to the variable's start (a set that succeeds).
                        for (k, x) in v.iter_mut().enumerate() {
                            if k < vr.len() && x.to_bits() & 7 == 0 {
                                if let Some(e) = aerobot_variables::table()
                                    .iter()
                                    .find(|e| e.value_reference == vr[k])
                                {
                                    if let Some(lo) = e.min {
                                        *x = lo + (e.max.unwrap_or(lo + 1.0) - lo) * 0.5;
                                    }
                                }
                            }
                        }
                        fmi2SetReal(c, vrp, nvr, if given { v.as_ptr() } else { null() })
                    }
                    Ty::Integer => {
                        let v: Vec<i32> =
                            (0..n).map(|k| ints.get(k).copied().unwrap_or(1)).collect();
                        fmi2SetInteger(c, vrp, nvr, if given { v.as_ptr() } else { null() })
                    }
                    Ty::Boolean => {
                        let v: Vec<i32> =
                            (0..n).map(|k| ints.get(k).copied().unwrap_or(0)).collect();
                        fmi2SetBoolean(c, vrp, nvr, if given { v.as_ptr() } else { null() })
                    }
                    Ty::String => {
                        let mut cs: Vec<CString> = (0..n)
                            .map(|k| {
                                strings.get(k).map_or_else(
                                    || CString::new("x").expect("no NUL"),
                                    |b| cstring(b),
                                )
                            })
                            .collect();
                        if let Some(first) = cs.first_mut() {
                            if long_string > 0 {
                                // Very long, and not UTF-8.
                                let mut b = vec![b'\xff'; long_string as usize * 16];
                                b[0] = b'a';
                                *first = CString::new(b).expect("no NUL");
                            }
                        }
                        let mut ptrs: Vec<fmi2String> = cs.iter().map(|s| s.as_ptr()).collect();
                        if strings.len() % 3 == 1 && !ptrs.is_empty() {
                            ptrs[0] = null();
                        }
                        fmi2SetString(c, vrp, nvr, if given { ptrs.as_ptr() } else { null() })
                    }
                };
                status_ok(st, "fmi2Set*");
            }
            Op::GetFmuState { h, into } => {
                let c = w.handle(h);
                let names = ["fmi2GetFMUstate(NULL)", "fmi2GetFMUstate"];
                if let Some((before, s)) = w.state_call(c, into, fmi2GetFMUstate, names) {
                    if before.is_null() {
                        let owner = w.slot_of(c).expect("only an instance hands out states");
                        w.states.push((s, owner));
                    }
                }
            }
            Op::SetFmuState { h, s } => {
                status_ok(fmi2SetFMUstate(w.handle(h), w.state(s)), "fmi2SetFMUstate")
            }
            Op::FreeFmuState { h, s } => {
                let c = w.handle(h);
                let names = ["fmi2FreeFMUstate(NULL)", "fmi2FreeFMUstate"];
                if let Some((before, p)) = w.state_call(c, s, fmi2FreeFMUstate, names) {
                    if !before.is_null() {
                        assert!(p.is_null(), "fmi2FreeFMUstate must set the handle to NULL");
                        w.states.retain(|x| x.0 != before);
                    }
                }
            }
            Op::SerializedSize { h, s, null_size } => {
                let mut n = 0usize;
                let np = if null_size {
                    null_mut()
                } else {
                    &mut n as *mut usize
                };
                status_ok(
                    fmi2SerializedFMUstateSize(w.handle(h), w.state(s), np),
                    "fmi2SerializedFMUstateSize",
                );
            }
            Op::Serialize {
                h,
                s,
                size_delta,
                null_buffer,
            } => {
                let c = w.handle(h);
                let p = w.state(s);
                let mut n = 0usize;
                let _ = fmi2SerializedFMUstateSize(c, p, &mut n);
                let size = (n as isize + size_delta as isize).max(0) as usize;
                let mut buf = vec![0u8; size];
                let bp = if null_buffer {
                    null_mut()
                } else {
                    buf.as_mut_ptr() as *mut fmi2Byte
                };
                status_ok(
                    fmi2SerializeFMUstate(c, p, bp, size),
                    "fmi2SerializeFMUstate",
                );
            }
            Op::Deserialize {
                h,
                bytes,
                from_snapshot,
                null_state,
            } => {
                let c = w.handle(h);
                let b: Vec<u8> = match (from_snapshot, w.slot_of(c)) {
                    (true, Some(i)) => snapshot(w.slots[i].1).to_vec(),
                    _ => bytes,
                };
                let mut s: fmi2FMUstate = null_mut();
                let sp = if null_state {
                    null_mut()
                } else {
                    &mut s as *mut fmi2FMUstate
                };
                let st = fmi2DeSerializeFMUstate(c, b.as_ptr() as *const fmi2Byte, b.len(), sp);
                status_ok(st, "fmi2DeSerializeFMUstate");
                if st == fmi2OK && !s.is_null() {
                    let owner = w.slot_of(c).expect("only an instance hands out states");
                    w.states.push((s, owner));
                }
            }
            Op::GetDirectionalDerivative {
                h,
                n_unknown,
                n_known,
            } => {
                let vr = vec![0u32; 256];
                let mut dv = vec![0.0f64; 256];
                let st = fmi2GetDirectionalDerivative(
                    w.handle(h),
                    vr.as_ptr(),
                    n_unknown as usize,
                    vr.as_ptr(),
                    n_known as usize,
                    dv.as_ptr(),
                    dv.as_mut_ptr(),
                );
                status_ok(st, "fmi2GetDirectionalDerivative");
            }
            Op::SetRealInputDerivatives { h, n } => {
                let vr = vec![0u32; 256];
                let order = vec![1i32; 256];
                let v = vec![0.0f64; 256];
                status_ok(
                    fmi2SetRealInputDerivatives(
                        w.handle(h),
                        vr.as_ptr(),
                        n as usize,
                        order.as_ptr(),
                        v.as_ptr(),
                    ),
                    "fmi2SetRealInputDerivatives",
                );
            }
            Op::GetRealOutputDerivatives { h, n } => {
                let vr = vec![0u32; 256];
                let order = vec![1i32; 256];
                let mut v = vec![0.0f64; 256];
                status_ok(
                    fmi2GetRealOutputDerivatives(
                        w.handle(h),
                        vr.as_ptr(),
                        n as usize,
                        order.as_ptr(),
                        v.as_mut_ptr(),
                    ),
                    "fmi2GetRealOutputDerivatives",
                );
            }
            Op::DoStep {
                h,
                at_time,
                t,
                step,
                no_set_prior,
            } => {
                let c = w.handle(h);
                let mut now = t;
                if at_time && w.slot_of(c).is_some() {
                    let _ = fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut now);
                }
                let hh = match step {
                    // 0.25 s .. 64 s: steps that the integrator finishes quickly.
                    StepArg::Small(k) => 0.25 * (k as f64 + 1.0),
                    StepArg::Raw(x) => {
                        // A long valid step costs many integrator steps: bound it.
                        if x.is_finite() && x > 600.0 {
                            600.0
                        } else {
                            x
                        }
                    }
                };
                let st = fmi2DoStep(c, now, hh, no_set_prior);
                status_ok(st, "fmi2DoStep");
                if st <= fmi2Warning && w.slot_of(c).is_some() {
                    get_all(c, "after fmi2DoStep");
                }
            }
            Op::CancelStep(h) => status_ok(fmi2CancelStep(w.handle(h)), "fmi2CancelStep"),
            Op::GetStatus {
                h,
                kind,
                null_value,
                ty,
            } => {
                let c = w.handle(h);
                let st = match ty % 5 {
                    0 => {
                        let mut v = 0u32;
                        fmi2GetStatus(c, kind, if null_value { null_mut() } else { &mut v })
                    }
                    1 => {
                        let mut v = 0.0;
                        fmi2GetRealStatus(c, kind, if null_value { null_mut() } else { &mut v })
                    }
                    2 => {
                        let mut v = 0;
                        fmi2GetIntegerStatus(c, kind, if null_value { null_mut() } else { &mut v })
                    }
                    3 => {
                        let mut v = 0;
                        fmi2GetBooleanStatus(c, kind, if null_value { null_mut() } else { &mut v })
                    }
                    _ => {
                        let mut v: fmi2String = null();
                        fmi2GetStringStatus(c, kind, if null_value { null_mut() } else { &mut v })
                    }
                };
                status_ok(st, "fmi2Get*Status");
            }
        }
    }
}
