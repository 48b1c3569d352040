//! The harness of fmi_calls: its view of the instances and states, the arguments of a
//! get/set call, and the checks of every returned status.

use std::ffi::{c_void, CString};
use std::ptr::{null, null_mut};

use aerobot_fuzz::*;

use crate::input::{Access, Array, Handle, Ref, StateRef, Vr};

/// The harness's view: instance slots with the states each handed out.
pub struct World {
    pub slots: Vec<(fmi2Component, Preset)>,
    /// FMU states and the slot index of the instance that owns them.
    pub states: Vec<(fmi2FMUstate, usize)>,
    pub foreign: Box<[u64; 64]>,
}

/// With FUZZ_REPORT set, the first success of each call is printed (to check that the
/// sequences reach the stepping states).
pub fn reached(what: &'static str) {
    use std::sync::Mutex;
    static SEEN: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if *ON.get_or_init(|| std::env::var_os("FUZZ_REPORT").is_some()) {
        let mut s = SEEN.lock().unwrap_or_else(|e| e.into_inner());
        if !s.contains(&what) {
            s.push(what);
            eprintln!("fmi_calls: first fmi2OK of {what}");
        }
    }
}

/// The arguments of one fmi2Get*/fmi2Set* call: the instance, the value references and the
/// array passed for them (NULL, or `vr`'s buffer, which stays where it is when `vr` moves),
/// the length of the values array (0 when it is NULL) and the count `nvr` passed (with a
/// NULL reference array, the fuzzed length, so that a dangling length reaches the FMU).
pub struct Call {
    pub c: fmi2Component,
    pub vr: Vec<u32>,
    pub vrp: *const u32,
    pub n: usize,
    pub nvr: usize,
    pub given: bool,
}

impl Call {
    pub fn of(w: &World, a: &Access) -> Self {
        let vr: Vec<u32> = a.vrs.iter().map(|&v| World::vr(v)).collect();
        let (n, len) = match a.values {
            Array::Given { n, len } => (n.min(64) as usize, (len as usize).min(n.min(64) as usize)),
            Array::Null(l) => (0, l as usize),
        };
        let nvr = if a.vr_null { len } else { len.min(vr.len()) };
        let vrp = if a.vr_null { null() } else { vr.as_ptr() };
        Call { c: w.handle(a.h), vr, vrp, n, nvr, given: matches!(a.values, Array::Given { .. }) }
    }
}

pub fn status_ok(st: fmi2Status, what: &'static str) {
    if st == fmi2OK {
        reached(what);
    }
    assert!(st <= fmi2Pending, "{what}: not an fmi2Status: {st}");
    assert_ne!(
        st, fmi2Fatal,
        "{what}: fmi2Fatal (an internal error of the FMU)"
    );
}

/// A C string of arbitrary bytes (cut at the first NUL).
pub fn cstring(b: &[u8]) -> CString {
    let end = b.iter().position(|&x| x == 0).unwrap_or(b.len());
    CString::new(&b[..end]).expect("no NUL before end")
}

impl World {
    /// The pointer a fuzzed reference stands for among `held` (the slots or the states).
    fn pick<T>(&self, r: Ref, held: &[(*mut c_void, T)]) -> *mut c_void {
        match r {
            Ref::Slot(i) if !held.is_empty() => held[i as usize % held.len()].0,
            Ref::Slot(_) | Ref::Null => null_mut(),
            Ref::Foreign => self.foreign.as_ptr() as *mut c_void,
        }
    }
    pub fn handle(&self, h: Handle) -> fmi2Component {
        self.pick(h, &self.slots)
    }
    pub fn slot_of(&self, c: fmi2Component) -> Option<usize> {
        self.slots.iter().position(|s| s.0 == c)
    }
    pub fn state(&self, s: StateRef) -> fmi2FMUstate {
        self.pick(s, &self.states)
    }
    /// fmi2GetFMUstate or fmi2FreeFMUstate, with NULL for the state pointer (`s` None) or
    /// with a pointer to the fuzzed state; the state before and after a call that returned
    /// fmi2OK. `names`: the call with NULL and with a state, for status_ok.
    pub unsafe fn state_call(
        &self,
        c: fmi2Component,
        s: Option<StateRef>,
        call: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
        names: [&'static str; 2],
    ) -> Option<(fmi2FMUstate, fmi2FMUstate)> {
        let Some(s) = s else {
            status_ok(unsafe { call(c, null_mut()) }, names[0]);
            return None;
        };
        let before = self.state(s);
        let mut after = before;
        let st = unsafe { call(c, &mut after) };
        status_ok(st, names[1]);
        (st == fmi2OK).then_some((before, after))
    }
    pub fn vr(v: Vr) -> u32 {
        match v {
            Vr::Known(i) => variables()[i as usize % variables().len()].vr,
            Vr::Raw(r) => r,
        }
    }
    pub fn free_slot(&mut self, i: usize) {
        let (c, _) = self.slots.swap_remove(i);
        // The instance frees the states it handed out; forget them (and renumber).
        self.states.retain(|s| s.1 != i);
        let last = self.slots.len();
        for s in &mut self.states {
            if s.1 == last {
                s.1 = i;
            }
        }
        unsafe { fmi2FreeInstance(c) };
    }
}

/// Whether the instance is in initialization mode, read from its own saved state: the
/// call-sequence state byte of the serialized layer (src/fmi2/src/serial.rs), after the
/// magic, the version and the GUID.
pub unsafe fn mode_is_init(c: fmi2Component) -> bool {
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        if fmi2GetFMUstate(c, &mut s) != fmi2OK {
            return false;
        }
        let mut n = 0usize;
        let mut bytes = Vec::new();
        if fmi2SerializedFMUstateSize(c, s, &mut n) == fmi2OK {
            bytes = vec![0u8; n];
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr() as *mut fmi2Byte, n);
        }
        fmi2FreeFMUstate(c, &mut s);
        let glen = bytes.get(12..16).map_or(0, |b| {
            u32::from_le_bytes(b.try_into().unwrap_or([0; 4])) as usize
        });
        bytes.get(16 + glen).copied() == Some(fmi2::machine::State::InitializationMode as u8)
    }
}
