//! fmi2DeSerializeFMUstate on arbitrary bytes, then (when accepted) fmi2SetFMUstate,
//! every getter, a fmi2DoStep from the restored time, every getter again.
//!
//! The first input byte chooses how the rest becomes the serialized state:
//! - 0: the bytes as they are (most stop at the magic or the checksum);
//! - 1: the bytes with their trailing CRC-32 recomputed (reaches the decoder behind it);
//! - otherwise: a real state (the preset after initialization and three steps) with the
//!   rest applied as patches of 3 bytes (offset high, offset low scaled over the state,
//!   new byte) and the CRC recomputed, so that the model's decoder sees plausible, almost
//!   valid states. Byte 0 bit 1 selects the Venus preset, bits 2.. the step size.
//!
//! The step that follows a restore is bounded. A patched state can hold a legal but extreme
//! parameter (a heat capacity or `h_max` of 1e-8) that makes the integrator crawl; its step
//! then ends at the FMU's budget of 100 000 integrator steps (`TooManyInternalSteps`,
//! fmi2Discard), seconds of integration, and a corpus of such inputs ran at tens of
//! executions per second (fuzz/README.md). So the step is at most `SHORT` and at most `REACH`
//! times the restored `h_max`, except in the long mode: one input in `LONG_ONE_IN` (by the
//! CRC-32 of the whole input, so that the mutants of a long-mode input are mostly short)
//! steps the full length byte 0 chose, up to 600 s, whatever `h_max` is.
#![no_main]

use aerobot_fuzz::*;
use libfuzzer_sys::fuzz_target;
use std::ptr::null_mut;

/// The longest step after a restore outside the long mode [s]: 1 s reaches the first
/// integrator steps, events and getters of a restored state in well under a millisecond.
const SHORT: f64 = 1.0;
/// Most `h_max` lengths the step reaches outside the long mode (a restored `h_max` of 1e-8
/// costs about this many integrator steps, not the FMU's budget).
const REACH: f64 = 100.0;
/// One input in this many takes the long mode.
const LONG_ONE_IN: u32 = 64;

struct Instances {
    nevada: fmi2Component,
    venus: fmi2Component,
}

// SAFETY: libFuzzer runs the target on one thread; the handles are used only there.
unsafe impl Send for Instances {}
unsafe impl Sync for Instances {}

fn instances() -> &'static Instances {
    static I: std::sync::OnceLock<Instances> = std::sync::OnceLock::new();
    I.get_or_init(|| {
        // Build the snapshots (and their shape tables) before the first input.
        snapshot(Preset::Nevada);
        snapshot(Preset::Venus);
        Instances {
            nevada: instantiate(Preset::Nevada, true),
            venus: instantiate(Preset::Venus, true),
        }
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let preset = if mode & 2 != 0 {
        Preset::Venus
    } else {
        Preset::Nevada
    };
    let inst = instances();
    let c = if preset == Preset::Venus {
        inst.venus
    } else {
        inst.nevada
    };
    let bytes: Vec<u8> = match mode {
        0 => rest.to_vec(),
        1 => {
            let mut b = rest.to_vec();
            fix_crc(&mut b);
            b
        }
        _ => {
            let mut b = snapshot(preset).to_vec();
            for p in rest.chunks_exact(3) {
                let off = ((p[0] as usize) << 8 | p[1] as usize) * b.len() / 65536;
                b[off] = p[2];
            }
            // A remainder of 1 or 2 bytes truncates or extends the state.
            match rest.len() % 3 {
                1 => b.truncate(b.len() * rest[rest.len() - 1] as usize / 256 + 4),
                2 => b.extend_from_slice(&rest[rest.len() - 2..]),
                _ => {}
            }
            fix_crc(&mut b);
            b
        }
    };
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        let st = fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s);
        assert!(
            st == fmi2OK || st == fmi2Error,
            "fmi2DeSerializeFMUstate returned {st}"
        );
        if st != fmi2OK {
            assert!(s.is_null(), "a refused state must not hand out a handle");
            return;
        }
        let st = fmi2SetFMUstate(c, s);
        assert_eq!(st, fmi2OK, "fmi2SetFMUstate of an accepted state");
        get_all(c, "after fmi2SetFMUstate");
        let mut t = 0.0;
        fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t);
        let h: f64 = [1e-3, 1.0, 60.0, 600.0][(mode >> 2 & 3) as usize];
        let h = if crc32fast::hash(data) % LONG_ONE_IN == 0 {
            h
        } else {
            static H_MAX: std::sync::OnceLock<fmi2ValueReference> = std::sync::OnceLock::new();
            let vr = *H_MAX.get_or_init(|| vr_of("h_max"));
            let mut h_max = 0.0;
            assert_eq!(fmi2GetReal(c, &vr, 1, &mut h_max), fmi2OK, "h_max of a restored state");
            h.min(SHORT).min(REACH * h_max)
        };
        let st = fmi2DoStep(c, t, h, fmi2True);
        assert!(
            st != fmi2Fatal,
            "fmi2DoStep of a restored state returned fmi2Fatal"
        );
        get_all(c, "after fmi2DoStep");
        // The restored state serializes again.
        let mut n = 0usize;
        if fmi2SerializedFMUstateSize(c, s, &mut n) == fmi2OK {
            let mut out = vec![0u8; n];
            assert_eq!(
                fmi2SerializeFMUstate(c, s, out.as_mut_ptr() as *mut fmi2Byte, n),
                fmi2OK
            );
        }
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
        assert!(s.is_null());
        // Leave the instance in a state that does not depend on this input.
        fmi2Reset(c);
    }
});
