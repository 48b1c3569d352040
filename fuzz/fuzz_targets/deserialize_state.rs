//! fmi2DeSerializeFMUstate on arbitrary bytes, then (when accepted) fmi2SetFMUstate,
//! every getter, in some inputs a fmi2DoStep from the restored time and every getter again,
//! and the state serialized again.
//!
//! The first input byte chooses how the rest becomes the serialized state:
//! - 0: the bytes as they are (most stop at the magic or the checksum);
//! - 1: the bytes with their trailing CRC-32 recomputed (reaches the decoder behind it);
//! - otherwise: a real state (the preset after initialization and three steps) with the
//!   rest applied as patches of 3 bytes (offset high, offset low scaled over the state,
//!   new byte) and the CRC recomputed, so that the model's decoder sees plausible, almost
//!   valid states. Byte 0 bit 1 selects the Venus preset, bits 2.. the step size.
//!
//! The step that follows a restore is rare and bounded. A patched state can hold a legal
//! but extreme parameter (a heat capacity or `h_max` of 1e-8) that makes the integrator
//! crawl; any step of it, even 1 s, can end at the FMU's budget of 100 000 integrator steps
//! (`TooManyInternalSteps`, fmi2Discard), seconds of integration, and the fuzzer keeps such
//! states (a long run averaged 1489/s at 16 384 executions, 296/s at 572 834; fuzz/README.md). So one
//! input in `STEP_ONE_IN` steps (by the CRC-32 of the whole input, so that the mutants of a
//! stepping input step only by chance), at most `SHORT` and at most `REACH` times the
//! restored `h_max`; one in `LONG_ONE_IN` steps the full length byte 0 chose, up to 600 s,
//! whatever `h_max` is. The others stop at the getters after fmi2SetFMUstate.
#![no_main]

use aerobot_fuzz::*;
use libfuzzer_sys::fuzz_target;
use std::ptr::null_mut;

/// One input in this many steps after the restore.
const STEP_ONE_IN: u32 = 16;
/// One input in this many steps the full length (a multiple of `STEP_ONE_IN`).
const LONG_ONE_IN: u32 = 256;
/// The longest step otherwise [s].
const SHORT: f64 = 1.0;
/// Most `h_max` lengths the step reaches otherwise (a restored `h_max` of 1e-8 costs about
/// this many integrator steps, not the FMU's budget).
const REACH: f64 = 100.0;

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
        let crc = crc32fast::hash(data);
        if crc % STEP_ONE_IN == 0 {
            let h: f64 = [1e-3, 1.0, 60.0, 600.0][(mode >> 2 & 3) as usize];
            let h = if crc % LONG_ONE_IN == 0 {
                h
            } else {
                static H_MAX: std::sync::OnceLock<fmi2ValueReference> = std::sync::OnceLock::new();
                let vr = *H_MAX.get_or_init(|| vr_of("h_max"));
                let mut h_max = 0.0;
                assert_eq!(fmi2GetReal(c, &vr, 1, &mut h_max), fmi2OK, "h_max of a restored state");
                h.min(SHORT).min(REACH * h_max)
            };
            let st = fmi2DoStep(c, t, h, fmi2True);
            assert!(st != fmi2Fatal, "fmi2DoStep of a restored state returned fmi2Fatal");
            get_all(c, "after fmi2DoStep");
        }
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
