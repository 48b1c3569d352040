"""FMU state (docs/requirements.md section 5): save, serialize, deserialize and restore continue
bit-identically, also in a fresh instance and in another copy of the library; corrupt bytes
are an error, never a crash."""

import numpy as np
import pytest

from conftest import Instance, fmi2Error, run, status_of

NAMES = None  # all outputs
DT = 1.0
T1, T2 = 900.0, 1500.0


def pump_and_vent(t, inst):
    """Inputs that change during the run, so the state must carry more than the ODE states."""
    return {"pump_cmd": 1.0 if 1000.0 <= t < 1200.0 else 0.0,
            "vent_cmd": 0.5 if 1300.0 <= t < 1350.0 else 0.0}


@pytest.fixture(scope="module")
def uninterrupted(nevada):
    with Instance(nevada).initialize() as inst:
        return run(inst, T2, DT, nevada.outputs(), pump_and_vent)


def tail(res, t_from):
    k = int(np.searchsorted(res["time"], t_from))
    return {n: v[k:] for n, v in res.items()}


def assert_bit_identical(a, b, what):
    assert a.keys() == b.keys()
    for n in a:
        x, y = np.asarray(a[n]), np.asarray(b[n])
        assert x.shape == y.shape, (what, n)
        bad = np.nonzero(x.view(np.uint64) != y.view(np.uint64))[0]
        assert bad.size == 0, f"{what}: {n} differs first at t={a['time'][bad[0]]}: {x[bad[0]]!r} vs {y[bad[0]]!r}"


def test_get_set_state_continues_bit_identically(nevada, uninterrupted):
    with Instance(nevada).initialize() as inst:
        run(inst, T1, DT, ["z"], pump_and_vent)
        state = inst.slave.getFMUstate()
        first = run(inst, T2 - T1, DT, nevada.outputs(), pump_and_vent)
        # change things after the save, then go back
        inst.set("vent_cmd", 1.0)
        inst.step(DT)
        inst.slave.setFMUstate(state)
        inst.time = T1
        again = run(inst, T2 - T1, DT, nevada.outputs(), pump_and_vent)
        inst.slave.freeFMUstate(state)
    assert_bit_identical(first, again, "after setFMUstate")
    assert_bit_identical(tail(uninterrupted, T1), first, "saving the state changed the run")


def test_serialized_state_continues_in_fresh_instance_and_library_copy(nevada, uninterrupted, tmp_path):
    with Instance(nevada).initialize() as inst:
        run(inst, T1, DT, ["z"], pump_and_vent)
        state = inst.slave.getFMUstate()
        blob = inst.slave.serializeFMUstate(state)
        inst.slave.freeFMUstate(state)
        # round trip in the same instance
        state2 = inst.slave.deSerializeFMUstate(blob)
        assert inst.slave.serializeFMUstate(state2) == blob, "serialize(deserialize(b)) != b"
        inst.slave.freeFMUstate(state2)
    assert len(blob) > 0
    expected = tail(uninterrupted, T1)
    # a fresh instance of the same library, and of another extracted copy (other addresses)
    # (the second one is only instantiated: the standard allows fmi2SetFMUstate there)
    for unzipdir, init in ((nevada.unzipdir, True), (nevada.extract_copy(tmp_path / "copy"), False)):
        fresh = Instance(nevada, name="fresh", unzipdir=unzipdir)
        try:
            if init:
                fresh.slave.setupExperiment(startTime=0.0)
                fresh.slave.enterInitializationMode()
                fresh.slave.exitInitializationMode()
            st = fresh.slave.deSerializeFMUstate(blob)
            fresh.slave.setFMUstate(st)
            fresh.slave.freeFMUstate(st)
            fresh.time = T1
            cont = run(fresh, T2 - T1, DT, nevada.outputs(), pump_and_vent)
        finally:
            fresh.free()
        assert_bit_identical(expected, cont, f"continued from serialized bytes ({unzipdir}, "
                                             f"{'initialized' if init else 'instantiated'})")


@pytest.fixture(scope="module")
def shared(nevada):
    """One initialized instance, flown to t = 300 s (an initialization costs seconds)."""
    inst = Instance(nevada).initialize()
    run(inst, 300.0, DT, ["z"])
    yield inst
    inst.free()


def test_restored_parameters_and_inputs_come_with_the_state(nevada, shared):
    """A state saved with one input set and restored after the input changed continues with
    the saved input (the state is the whole instance, not only the ODE states)."""
    names = ["z", "mdot_pump", "m_SP"]
    inst = shared
    t0 = inst.time
    inst.set("pump_cmd", 1.0)
    state = inst.slave.getFMUstate()
    a = run(inst, 100.0, DT, names)
    inst.set("pump_cmd", 0.0)
    inst.slave.setFMUstate(state)
    inst.time = t0
    assert inst.get("pump_cmd") == 1.0
    b = run(inst, 100.0, DT, names)
    inst.slave.setFMUstate(state)
    inst.slave.freeFMUstate(state)
    inst.time = t0
    inst.set("pump_cmd", 0.0)
    assert_bit_identical(a, b, "restored with the pump on")
    assert np.all(a["mdot_pump"][1:] > 0.0)


@pytest.mark.parametrize("corruption", ["truncated", "flipped", "garbage", "empty-ish", "header"])
def test_corrupt_serialized_state_is_an_error(nevada, shared, corruption):
    inst = shared
    inst.log.clear()
    good = inst.slave.getFMUstate()
    try:
        blob = inst.slave.serializeFMUstate(good)
        z_before = inst.get("z")
        if corruption == "truncated":
            bad = blob[: len(blob) // 2]
        elif corruption == "flipped":
            b = bytearray(blob)
            for k in range(len(b) // 3, len(b), max(1, len(b) // 7)):
                b[k] ^= 0xA5
            bad = bytes(b)
        elif corruption == "garbage":
            bad = bytes((i * 37 + 11) % 256 for i in range(len(blob)))
        elif corruption == "empty-ish":
            bad = b"\x00"
        else:  # a different header (magic, format version) in front of otherwise valid bytes
            b = bytearray(blob)
            for k in range(min(12, len(b))):
                b[k] ^= 0xFF
            bad = bytes(b)
        s = status_of(lambda: inst.slave.deSerializeFMUstate(bad))
        assert s == fmi2Error, f"deserializing {corruption} bytes: status {s}"
        errors = inst.messages(min_status=fmi2Error)
        assert any("fmi2DeSerializeFMUstate" in m for m in errors), errors
        # the instance keeps its state, and a good state brings it back
        assert inst.get("z") == z_before
        inst.slave.setFMUstate(good)
        t = inst.time
        inst.step(DT)
        assert np.isfinite(inst.get("z"))
        inst.slave.setFMUstate(good)
        inst.time = t
    finally:
        inst.slave.freeFMUstate(good)


def test_state_of_one_instance_into_another(nevada):
    """A state taken from instance A (different parameters) and set into B makes B continue as A."""
    names = ["z", "T_ZP", "m_ZP", "free_lift"]
    a = Instance(nevada, name="a").initialize({"free_lift0": 0.9})
    b = Instance(nevada, name="b").initialize()
    try:
        run(a, 200.0, DT, names)
        run(b, 50.0, DT, names)
        blob = a.slave.serializeFMUstate(st := a.slave.getFMUstate())
        a.slave.freeFMUstate(st)
        st_b = b.slave.deSerializeFMUstate(blob)
        b.slave.setFMUstate(st_b)
        b.slave.freeFMUstate(st_b)
        b.time = 200.0
        ra = run(a, 100.0, DT, names)
        rb = run(b, 100.0, DT, names)
    finally:
        a.free()
        b.free()
    assert_bit_identical(ra, rb, "B continued from A's state")


def test_state_of_another_fmu_is_an_error(nevada, venus, shared):
    """The Venus FMU's state (another GUID, another design) is refused by the Nevada FMU."""
    v = Instance(venus, name="venus").initialize()
    try:
        v.step(10.0)
        st = v.slave.getFMUstate()
        blob = v.slave.serializeFMUstate(st)
        v.slave.freeFMUstate(st)
    finally:
        v.free()
    inst = shared
    inst.log.clear()
    good = inst.slave.getFMUstate()
    try:
        s = status_of(lambda: inst.slave.deSerializeFMUstate(blob))
        assert s == fmi2Error, f"status {s}"
        assert any("fmi2DeSerializeFMUstate" in m for m in inst.messages(fmi2Error)), inst.messages()
        inst.slave.setFMUstate(good)
    finally:
        inst.slave.freeFMUstate(good)
