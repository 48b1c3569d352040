"""Illegal call sequences and bad input (docs/requirements.md sections 5 and 6): each is an error
status with a log message naming the function (and the state, or the variable and its value),
never a crash or a NaN; the instance comes back through fmi2Reset or fmi2SetFMUstate."""

import math
import pathlib
from ctypes import byref

import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated, fmi2ModelExchange

from conftest import (Instance, flight, fmi2Discard, fmi2Error, fmi2OK, fmi2Warning, nonfinite_message_ok,
                      run, status_of)

DT = 1.0
STATE_WORDS = ("instantiated", "initialization", "stepcomplete", "step complete",
               "terminated", "error", "state")


def has_message(inst, *needles, min_status=fmi2Warning):
    needles = [n.lower() for n in needles]
    return any(all(n in m.lower() for n in needles) for m in inst.messages(min_status))


def log_dump(inst):
    return "\n".join(str(r) for r in inst.log) or "(no log messages)"


def expect_error(inst, call, function):
    s = status_of(call)
    assert s == fmi2Error, f"{function}: status {s}, expected fmi2Error\n{log_dump(inst)}"
    assert has_message(inst, function, min_status=fmi2Error), \
        f"no error message naming {function}\n{log_dump(inst)}"
    return [m for m in inst.messages(fmi2Error) if function.lower() in m.lower()]


def outputs_finite(inst):
    names = inst.fmu.outputs()
    values = inst.get_reals(names)
    bad = [n for n, v in zip(names, values) if not math.isfinite(v)]
    assert not bad, f"non-finite outputs: {bad}"


def reference(nevada, t_end=120.0):
    """The undisturbed default flight (kept for the session by conftest.flight)."""
    return flight(nevada, t_end=t_end, dt=DT)


def recover_with_reset_and_fly(inst, nevada):
    """fmi2Reset then a normal initialization and flight equal a fresh instance's."""
    inst.slave.reset()
    inst.initialize()
    got = run(inst, 120.0, DT, nevada.outputs())
    ref = reference(nevada)
    for n in ref:
        assert np.array_equal(got[n], ref[n]), f"after fmi2Reset, {n} differs"


def reset_works(inst):
    """fmi2Reset answers OK and the instance is back in the instantiated state (a parameter
    can be set again), without paying for another initialization."""
    assert status_of(inst.slave.reset) == fmi2OK, log_dump(inst)
    assert inst.set_status("free_lift0", 0.42) == fmi2OK, log_dump(inst)


# --- the call sequence -----------------------------------------------------------------------


def test_do_step_before_initialization(nevada):
    with Instance(nevada) as inst:
        msgs = expect_error(inst, lambda: inst.slave.doStep(0.0, DT), "fmi2DoStep")
        assert any("instantiated" in m.lower() for m in msgs), msgs
        recover_with_reset_and_fly(inst, nevada)


def test_get_real_in_instantiated_state(nevada):
    with Instance(nevada) as inst:
        msgs = expect_error(inst, lambda: inst.slave.getReal([nevada.vr("z")]), "fmi2GetReal")
        assert any("instantiated" in m.lower() for m in msgs), msgs
        reset_works(inst)


@pytest.fixture(scope="module")
def stepping(nevada):
    """One initialized instance for the tests that need the stepComplete state; each test
    starts from the saved state at t = 60 s (an initialization costs seconds)."""
    inst = Instance(nevada).initialize()
    run(inst, 60.0, DT, ["z"])
    state = inst.slave.getFMUstate()

    def restore():
        inst.slave.setFMUstate(state)
        inst.time = 60.0
        inst.log.clear()
        return inst

    yield restore
    inst.slave.freeFMUstate(state)
    inst.free()


def test_setting_fixed_parameter_after_initialization(nevada, stepping):
    fixed = [v.name for v in nevada.md.modelVariables
             if v.causality == "parameter" and v.variability == "fixed" and v.type == "Real"]
    assert "R_SP" in fixed, "R_SP (the SP radius, baked into the shape) should be fixed"
    inst = stepping()
    msgs = expect_error(inst, lambda: inst.set("R_SP", 2.0), "fmi2SetReal")
    assert any("r_sp" in m.lower() for m in msgs), msgs
    # the value did not change, and the run goes on after restoring the saved state
    inst = stepping()
    assert inst.get("R_SP") == nevada.start("R_SP")
    inst.step(DT)
    outputs_finite(inst)


@pytest.mark.parametrize("sequence", [
    "exit-init-without-enter", "enter-init-twice", "setup-after-init",
    "terminate-in-instantiated", "do-step-after-terminate", "enter-init-after-init",
])
def test_other_illegal_sequences(nevada, stepping, sequence):
    if sequence in ("setup-after-init", "enter-init-after-init"):
        inst, own = stepping(), False
    else:
        inst, own = Instance(nevada), True
    s = inst.slave
    try:
        if sequence == "exit-init-without-enter":
            s.setupExperiment(startTime=0.0)
            expect_error(inst, s.exitInitializationMode, "fmi2ExitInitializationMode")
        elif sequence == "enter-init-twice":
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            expect_error(inst, s.enterInitializationMode, "fmi2EnterInitializationMode")
        elif sequence == "setup-after-init":
            expect_error(inst, lambda: s.setupExperiment(startTime=0.0), "fmi2SetupExperiment")
        elif sequence == "terminate-in-instantiated":
            expect_error(inst, s.terminate, "fmi2Terminate")
        elif sequence == "do-step-after-terminate":
            inst.initialize()
            inst.step(DT)
            s.terminate()
            msgs = expect_error(inst, lambda: s.doStep(DT, DT), "fmi2DoStep")
            assert any("terminated" in m.lower() for m in msgs), msgs
        elif sequence == "enter-init-after-init":
            expect_error(inst, s.enterInitializationMode, "fmi2EnterInitializationMode")
        msgs = inst.messages(fmi2Error)
        assert any(w in m.lower() for m in msgs for w in STATE_WORDS), msgs
        if own:
            reset_works(inst)
    finally:
        if own:
            inst.free()


def test_wrong_guid_instantiate_returns_null_with_message(nevada):
    inst = Instance(nevada, guid="{00000000-0000-0000-0000-000000000000}", instantiate=False)
    with pytest.raises(Exception, match="Failed to instantiate"):
        inst.slave.instantiate(callbacks=inst.callbacks, loggingOn=True)
    assert inst.slave.component is None
    assert has_message(inst, "guid", min_status=fmi2Error), log_dump(inst)
    inst.slave.freeLibrary()


def test_model_exchange_instantiate_returns_null_with_message(nevada):
    inst = Instance(nevada, instantiate=False)
    s = inst.slave
    comp = s.fmi2Instantiate(b"me", fmi2ModelExchange, nevada.guid.encode(),
                             pathlib.Path(nevada.unzipdir, "resources").as_uri().encode(),
                             byref(inst.callbacks), 0, 1)
    assert comp is None
    assert inst.messages(fmi2Error), "no message about the unsupported fmuType"
    s.freeLibrary()


@pytest.mark.parametrize("variant", ["trailing-slash", "four-slashes", "spaces-and-path-name",
                                     "null-environment"])
def test_what_real_importers_pass_to_instantiate(nevada, variant):
    """docs/requirements.md section 5: resource URIs with a trailing slash or four slashes, an instance name
    that is a path with spaces, componentEnvironment NULL or not: all work, and the logger gets
    the component environment and the instance name."""
    res = pathlib.Path(nevada.unzipdir, "resources")
    uri = res.as_uri()
    name = "aerobot"
    env = 0xC0FFEE
    if variant == "trailing-slash":
        uri += "/"
    elif variant == "four-slashes":
        uri = "file:////" + str(res).lstrip("/")
    elif variant == "spaces-and-path-name":
        name = "/system/sub system/aerobot 1"
    elif variant == "null-environment":
        env = None
    inst = Instance(nevada, name=name, instantiate=False, env=env)
    s = inst.slave
    s.callbacks = inst.callbacks
    s.component = s.fmi2Instantiate(name.encode(), 1, nevada.guid.encode(), uri.encode(),
                                    byref(inst.callbacks), 0, 1)
    assert s.component is not None, log_dump(inst)
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        assert inst.get("free_lift0") == nevada.start("free_lift0")
        # provoke a message and check what the logger received
        status_of(s.enterInitializationMode)
        assert inst.log, "nothing logged"
        rec = inst.log[-1]
        assert rec.instance == name
        assert rec.env == env
    finally:
        inst.free()


# --- bad input (docs/requirements.md section 6) -------------------------------------------------------------


@pytest.mark.parametrize("name,value,kind", [
    ("pump_cmd", float("nan"), "nan"),
    ("sun_zenith", float("nan"), "nan"),
    ("E_solar_direct", float("inf"), "inf"),
    ("wind_east", float("-inf"), "inf"),
])
def test_nonfinite_input_is_an_error_and_the_run_recovers(nevada, stepping, name, value, kind):
    ref = reference(nevada)
    inst = stepping()
    s = inst.set_status(name, value)
    assert s == fmi2Error, f"setting {name}={value}: status {s}"
    assert any(nonfinite_message_ok(m, name, kind) for m in inst.messages(fmi2Error)), log_dump(inst)
    outputs_finite(inst)
    # a step after the error either is refused or keeps the outputs finite
    status_of(lambda: inst.slave.doStep(60.0, DT))
    outputs_finite(inst)
    # back to the saved state, the run continues exactly as without the bad value
    inst = stepping()
    got = run(inst, 60.0, DT, nevada.outputs())
    for n in nevada.outputs():
        assert np.array_equal(got[n], ref[n][60:]), f"{n} differs after setFMUstate"


def test_nonfinite_parameter_is_an_error_and_reset_recovers(nevada):
    cases = [("m_payload", float("inf"), "inf"), ("R_SP", float("nan"), "nan"),
             ("free_lift0", float("nan"), "nan"), ("T_offset", float("-inf"), "inf")]
    with Instance(nevada) as inst:
        for name, value, kind in cases:
            inst.log.clear()
            inst.slave.setupExperiment(startTime=0.0)
            s = inst.set_status(name, value)
            assert s == fmi2Error, f"setting {name}={value}: status {s}"
            assert any(nonfinite_message_ok(m, name, kind) for m in inst.messages(fmi2Error)), \
                log_dump(inst)
            assert status_of(inst.slave.reset) == fmi2OK, log_dump(inst)
        recover_with_reset_and_fly(inst, nevada)


@pytest.mark.parametrize("name,value,clamped", [
    ("pump_cmd", 1.5, 1.0), ("vent_cmd", -0.5, 0.0), ("pump_cmd", -2.0, 0.0),
])
def test_command_out_of_range_is_a_warning_and_clamped(nevada, stepping, name, value, clamped):
    names = ["z", "mdot_pump", "mdot_vent", "m_SP", "m_ZP"]

    def fly(v):
        inst = stepping()
        status = inst.set_status(name, v)
        out = run(inst, 60.0, DT, names)
        return status, out, inst.messages(fmi2Warning)

    status, out, msgs = fly(value)
    assert status == fmi2Warning, f"{name}={value}: status {status}"
    shown = (repr(value), f"{value:g}")
    assert any(name.lower() in m.lower() and any(v in m for v in shown) for m in msgs), msgs
    _, ref, _ = fly(clamped)
    for n in names:
        assert np.array_equal(out[n], ref[n]), f"{name}={value} is not the same as {clamped}: {n}"


def test_a_command_held_out_of_range_is_reported_once_per_excursion(nevada):
    """pump_cmd = 2 set before every 1 s step for an hour: one warning when the excursion
    begins (not one a step); back inside the range and out again, one more."""
    with Instance(nevada).initialize() as inst:
        def held(value, seconds):
            return run(inst, seconds, 1.0, ["z"], lambda t, i: {"pump_cmd": value})
        held(2.0, 3600.0)
        clamps = [m for m in inst.messages(fmi2Warning) if "pump_cmd" in m and "clamped" in m]
        assert len(clamps) == 1, clamps
        held(0.5, 60.0)
        held(2.0, 600.0)
        clamps = [m for m in inst.messages(fmi2Warning) if "pump_cmd" in m and "clamped" in m]
        assert len(clamps) == 2, clamps


@pytest.mark.parametrize("dt", [0.0, -1.0])
def test_step_size_zero_or_negative_is_an_error(nevada, stepping, dt):
    inst = stepping()
    z = inst.get("z")
    msgs = expect_error(inst, lambda: inst.slave.doStep(60.0, dt), "fmi2DoStep")
    assert any("step" in m.lower() and (repr(dt) in m or f"{dt:g}" in m) for m in msgs), msgs
    outputs_finite(inst)
    assert inst.get("z") == z
    inst = stepping()
    inst.step(DT)
    outputs_finite(inst)


def test_communication_point_mismatch_is_an_error(nevada, stepping):
    inst = stepping()  # at t = 60
    msgs = expect_error(inst, lambda: inst.slave.doStep(65.0, DT), "fmi2DoStep")
    assert any("65" in m and "60" in m for m in msgs), msgs
    outputs_finite(inst)
    # (fmi2GetRealStatus is not allowed in the error state; the saved state brings it back)
    inst = stepping()
    inst.step(DT)
    outputs_finite(inst)


def test_free_lift_the_envelope_cannot_hold(nevada):
    with Instance(nevada) as inst:
        inst.slave.setupExperiment(startTime=0.0)
        assert inst.set_status("free_lift0", 50.0) in (fmi2OK, fmi2Warning)
        inst.slave.enterInitializationMode()
        expect_error(inst, inst.slave.exitInitializationMode, "fmi2ExitInitializationMode")
        assert has_message(inst, "free_lift0", "50", min_status=fmi2Error), log_dump(inst)
        recover_with_reset_and_fly(inst, nevada)


def test_negative_mass_parameter_is_an_error(nevada):
    with Instance(nevada) as inst:
        inst.slave.setupExperiment(startTime=0.0)
        s = inst.set_status("m_payload", -1.0)
        if s != fmi2Error:  # may be caught at initialization instead
            inst.slave.enterInitializationMode()
            s = status_of(inst.slave.exitInitializationMode)
        assert s == fmi2Error
        assert has_message(inst, "m_payload", "-1", min_status=fmi2Error), log_dump(inst)


def test_status_queries_answer(nevada, stepping):
    inst = stepping()
    run(inst, 10.0, DT, ["z"])
    assert inst.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(70.0)
    assert inst.slave.getBooleanStatus(fmi2Terminated) in (0, False)


def test_null_pointers_and_unknown_value_references(nevada, stepping):
    """docs/requirements.md section 6: a NULL pointer or a value reference the FMU does not have is an error
    with a message, never a crash."""
    from ctypes import c_double, c_uint
    inst = stepping()
    s = inst.slave
    one_vr = (c_uint * 1)(nevada.vr("z"))
    out = (c_double * 1)()
    # NULL value array / NULL value-reference array with nvr > 0
    for call, fn in ((lambda: s.fmi2GetReal(s.component, one_vr, 1, None), "fmi2GetReal"),
                     (lambda: s.fmi2GetReal(s.component, None, 1, out), "fmi2GetReal"),
                     (lambda: s.fmi2SetReal(s.component, one_vr, 1, None), "fmi2SetReal")):
        inst = stepping()
        expect_error(inst, call, fn)
    # nvr = 0 with NULL arrays is a legal no-op
    inst = stepping()
    assert status_of(lambda: s.fmi2GetReal(s.component, None, 0, None)) == fmi2OK
    # an unknown value reference
    inst = stepping()
    bad = (c_uint * 1)(999_999)
    msgs = expect_error(inst, lambda: s.fmi2GetReal(s.component, bad, 1, out), "fmi2GetReal")
    assert any("999999" in m for m in msgs), msgs
    # a NULL instance: nothing to log to, but no crash
    assert status_of(lambda: s.fmi2DoStep(None, 0.0, 1.0, 1)) >= fmi2Error
    assert status_of(lambda: s.fmi2GetReal(None, one_vr, 1, out)) >= fmi2Error
    inst = stepping()
    inst.step(DT)
    outputs_finite(inst)


def test_unsupported_functions_answer_with_a_message(nevada, stepping):
    """What the FMU does not offer (directional derivatives, input/output derivatives, an
    asynchronous step, String variables) is refused with a message naming the function."""
    from ctypes import c_char_p, c_double, c_int, c_uint
    s = stepping().slave
    vr = (c_uint * 1)(nevada.vr("z"))
    in_vr = (c_uint * 1)(nevada.vr("pump_cmd"))
    out, one, order, status = (c_double * 1)(), (c_double * 1)(1.0), (c_int * 1)(1), c_int()
    calls = {
        "fmi2GetDirectionalDerivative": lambda: s.fmi2GetDirectionalDerivative(s.component, vr, 1, in_vr, 1, one, out),
        "fmi2SetRealInputDerivatives": lambda: s.fmi2SetRealInputDerivatives(s.component, in_vr, 1, order, one),
        "fmi2GetRealOutputDerivatives": lambda: s.fmi2GetRealOutputDerivatives(s.component, vr, 1, order, out),
        "fmi2CancelStep": lambda: s.fmi2CancelStep(s.component),
        "fmi2GetStatus": lambda: s.fmi2GetStatus(s.component, 0, byref(status)),
        "fmi2GetStringStatus": lambda: s.fmi2GetStringStatus(s.component, 0, byref(c_char_p())),
        "fmi2GetString": lambda: s.fmi2GetString(s.component, vr, 1, (c_char_p * 1)()),
        "fmi2SetString": lambda: s.fmi2SetString(s.component, vr, 1, (c_char_p * 1)(b"x")),
        "fmi2GetInteger": lambda: s.fmi2GetInteger(s.component, vr, 1, (c_int * 1)()),
    }
    for function, call in calls.items():
        inst = stepping()
        st = status_of(call)
        assert st in (fmi2Discard, fmi2Error), f"{function}: status {st}"
        assert has_message(inst, function, min_status=fmi2Discard), f"{function}\n{log_dump(inst)}"
    inst = stepping()
    inst.step(DT)
    outputs_finite(inst)
