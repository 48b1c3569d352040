//! FMU states: get/set/serialize round trips and corrupt, truncated or foreign states.

use super::*;

#[test]
fn fmu_state_get_set_serialize_continue_bit_identically() {
    let f = Fmu::new();
    f.set_r(lag::TAU, 0.7);
    f.init();
    f.set_r(lag::U, 0.3);
    let h = 0.1;
    run(&f, 0.0, h, 10);
    let t1 = (0..10).fold(0.0, |t, _| t + h); // the sum of ten 0.1s, as the master computes it
    let mut st: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, fmi2OK);
    let reference = run(&f, t1, h, 20);

    // fmi2SetFMUstate: back in time, including the FMU's time.
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    assert_eq!(run(&f, t1, h, 20), reference);

    // Serialize, deserialize into a new state, restore.
    let bytes = serialized(&f, st);
    let size = bytes.len();
    let mut st2 = deserialized(&f, &bytes);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st2) }, fmi2OK);
    assert_eq!(run(&f, t1, h, 20), reference);

    // Into another instance (of this FMU), in another state of the machine.
    let g = Fmu::new();
    let st3 = deserialized(&g, &bytes);
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, st3) }, fmi2OK);
    assert_eq!(run(&g, t1, h, 20), reference);
    // The restored layer state includes the call-sequence state and the experiment.
    assert_eq!(g.set_r(lag::K, 1.0), fmi2Error, "k is fixed: not settable in stepComplete");

    // Serialize the same bytes twice (a re-serialized state is identical).
    assert_eq!(serialized(&f, st2), bytes);

    // A buffer too small is an error.
    let mut small = vec![0u8; size - 1];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, st, small.as_mut_ptr() as *mut fmi2Byte, size - 1) },
        fmi2Error
    );
    assert!(f.last_error().contains(&format!("is smaller than the serialized state ({size} bytes")));

    for p in [&mut st, &mut st2] {
        assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
        assert_eq!(unsafe { fmi2FreeFMUstate(f.c, p) }, fmi2OK);
    }
    // g's state st3 is left for fmi2FreeInstance to free.
}

#[test]
fn get_fmu_state_into_an_existing_state_overwrites_it() {
    let f = Fmu::new();
    f.init();
    f.set_r(lag::U, 1.0);
    let mut st: fmi2FMUstate = null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut st) };
    let first = st;
    run(&f, 0.0, 0.5, 2);
    let y1 = f.y();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut st) }, fmi2OK);
    assert_eq!(st, first, "same handle, new content");
    run(&f, 1.0, 0.5, 2);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, st) }, fmi2OK);
    assert_eq!(f.y(), y1);
    assert_eq!(f.step(1.0, 0.5), fmi2OK);
}

#[test]
fn corrupt_truncated_and_foreign_states_are_errors() {
    let f = Fmu::new();
    f.init();
    let mut st: fmi2FMUstate = null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut st) };
    let bytes = serialized(&f, st);
    let size = bytes.len();

    let mut corrupt = bytes.clone();
    corrupt[size / 2] ^= 0x10;
    let cases: [(&[u8], &str); 4] = [
        (&corrupt, "checksum mismatch"),
        (&bytes[..size - 3], "checksum mismatch"),
        (&bytes[..5], "wrong magic"),
        (b"not an FMU state at all", "wrong magic"),
    ];
    for (b, msg) in cases {
        let g = Fmu::new();
        let mut out: fmi2FMUstate = null_mut();
        assert_eq!(
            unsafe { fmi2DeSerializeFMUstate(g.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut out) },
            fmi2Error
        );
        assert!(out.is_null());
        assert!(
            g.last_error().starts_with("fmi2DeSerializeFMUstate: ") && g.last_error().contains(msg),
            "{}",
            g.last_error()
        );
    }
    // A pointer that is not one of this instance's states is refused without being read.
    let g = Fmu::new();
    let mut foreign = 0x1234usize as *mut c_void;
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, st) }, fmi2Error, "a state of another instance");
    assert!(g.last_error().contains("is not an FMU state of this instance"));
    let g = Fmu::new();
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, foreign) }, fmi2Error);
    let g = Fmu::new();
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, &mut foreign) }, fmi2Error);
    let g = Fmu::new();
    assert_eq!(unsafe { fmi2GetFMUstate(g.c, &mut foreign) }, fmi2Error);
    let g = Fmu::new();
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, null_mut()) }, fmi2Error);
    assert!(g.last_error().contains("FMUstate is NULL"));
    // Freeing NULL is ignored.
    let mut n: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut n) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, null_mut()) }, fmi2OK);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut st) }, fmi2OK);
    // Freed twice: the second is refused.
    let mut stale = first_freed(&f);
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut stale) }, fmi2Error);
}

/// The bytes of `st` serialized by `f`, each call asserted fmi2OK.
fn serialized(f: &Fmu, st: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0usize;
    assert_eq!(unsafe { fmi2SerializedFMUstateSize(f.c, st, &mut size) }, fmi2OK);
    let mut bytes = vec![0u8; size];
    assert_eq!(unsafe { fmi2SerializeFMUstate(f.c, st, bytes.as_mut_ptr() as *mut fmi2Byte, size) }, fmi2OK);
    bytes
}

/// A new state of `f` deserialized from `bytes`, asserted fmi2OK.
fn deserialized(f: &Fmu, bytes: &[u8]) -> fmi2FMUstate {
    let mut st: fmi2FMUstate = null_mut();
    let status =
        unsafe { fmi2DeSerializeFMUstate(f.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut st) };
    assert_eq!(status, fmi2OK);
    st
}

/// A state handle that has been freed already.
fn first_freed(f: &Fmu) -> fmi2FMUstate {
    let mut st: fmi2FMUstate = null_mut();
    unsafe { fmi2GetFMUstate(f.c, &mut st) };
    let copy = st;
    unsafe { fmi2FreeFMUstate(f.c, &mut st) };
    copy
}
