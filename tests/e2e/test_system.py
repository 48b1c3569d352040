"""The system (docs/system.md): the controller FMU and the SSP systems written by fmu-build.

Each SSP runs in fmpy's SSP master and in libcosimpy; the controller keeps the aerobot
within its deadband of the target after settling; and the SSP masters fly the same
altitude as the plain fmpy master loop (aerobot_fmu.fly_targets), to within the
difference of their coupling schemes (docs/system.md: Gauss-Seidel in the loop, Jacobi
with the controller's commands one step late in fmpy's SSP master and in libcosim).
"""

import numpy as np
import pytest
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver

from aerobot_fmu import experiment, fly_targets, fmpy_simulate_ssp, read_system, target_at
from aerobot_fmu.masters import CLOSED_LOOP_FLIGHTS as FLIGHTS
from conftest import FMU_DIR

log_output_level(CosimLogLevel.ERROR)

SSP_DIR = FMU_DIR.parent / "ssp"

# (flight, stop [s], step [s]): the SSP's default target held for this long from the SSD's
# start (Nevada: released at local noon, docs/system.md).
HOLD = {"nevada": (2 * 3600.0, 1.0), "venus": (12 * 3600.0, 60.0)}
SETTLE = 0.5  # the last half of each target's interval counts as settled


def ssp(flight, kind="hold"):
    path = SSP_DIR / f"{flight}-{kind}.ssp"
    if not path.is_file():
        pytest.fail(f"fmu-build did not write {path}")
    return path


def bindings(path):
    comps, _ = read_system(path)
    return {n: {"bindings": c.bindings} for n, c in comps.items()}


def fmpy_ssp(path, stop, step):
    # fmpy's master with the SSD's bindings and an initialization exchange
    # (aerobot_fmu.fmpy_simulate_ssp, docs/system.md). Each row holds the result of the step that
    # starts at its time.
    r = fmpy_simulate_ssp(path, stop, step)
    return r["time"] + step, r["aerobot.z"]


def cosim_ssp(path, stop, step, targets=None, controller=None, record_mode=False):
    """libcosim's fixed-step master over the SSP; targets [(t, z)] move the controller's
    z_target through an override manipulator; controller {name: value} sets controller
    parameters; record_mode also returns the controller's mode at each step."""
    ex = CosimExecution.from_ssp_file(str(path), step_size=int(round(step * 1e9)))
    a = ex.slave_index_from_instance_name("aerobot")
    c = ex.slave_index_from_instance_name("controller")
    vr_a = {v.name.decode(): v.reference for v in ex.slave_variables(a)}
    vr_c = {v.name.decode(): v.reference for v in ex.slave_variables(c)}
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(obs)
    man = CosimManipulator.create_override()
    assert ex.add_manipulator(man)
    if targets:
        # The sequence's first target is the start value (the SSD binds the hold target):
        # otherwise the controller initializes on the binding and, with the Jacobi delay,
        # acts on it for the first step (a 60 s vent on Venus that lifts the aerobot 500 m
        # towards 57 km when the sequence starts at 55 km). The plain loop sets it before its
        # first step, and the controller's outputs follow their inputs at once.
        assert ex.real_initial_value(c, vr_c["z_target"], targets[0][1])
    for name, value in (controller or {}).items():
        assert ex.real_initial_value(c, vr_c[name], value), name
    n = int(round(stop / step))
    t, z, mode = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        if targets:
            assert man.slave_real_values(c, [vr_c["z_target"]], [target_at(targets, i * step)])
        assert ex.step(), f"libcosim step {i + 1} failed"
        t[i] = (i + 1) * step
        z[i] = obs.last_real_values(a, [vr_a["z"]])[0]
        if record_mode:
            mode[i] = obs.last_integer_values(c, [vr_c["mode"]])[0]
    return (t, z, mode) if record_mode else (t, z)


def assert_held(t, z, targets, stop, deadband, what):
    ends = [t0 for t0, _ in targets[1:]] + [stop]
    for (t0, zt), t1 in zip(targets, ends):
        m = (t >= t0 + SETTLE * (t1 - t0)) & (t <= t1)
        assert m.any()
        worst = np.max(np.abs(z[m] - zt))
        assert worst <= deadband, (f"{what}: target {zt} m from t = {t0} s: |z - target| up to {worst:.0f} m "
                                   f"after settling, deadband {deadband} m")


def report(what, t, z, targets, stop):
    ends = [t0 for t0, _ in targets[1:]] + [stop]
    ranges = []
    for (t0, zt), t1 in zip(targets, ends):
        m = (t >= t0 + SETTLE * (t1 - t0)) & (t <= t1)
        ranges.append(f"{zt:.0f}: {z[m].min():.0f}..{z[m].max():.0f} m")
    print(f"{what}: last half of each target: {', '.join(ranges)}")


@pytest.mark.parametrize("kind", ["hold", "closed-loop"])
@pytest.mark.parametrize("flight", sorted(HOLD))
def test_libcosim_takes_the_ssds_step(flight, kind):
    """SSP 1.0 has no step in its DefaultExperiment; fmu-build writes it as libcosim's
    annotation, so `from_ssp_file(path)` without a step runs at the step the tests and
    examples/closed_loop.py use (without the annotation it crashed)."""
    import xml.etree.ElementTree as ET
    import zipfile
    path = ssp(flight, kind)
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    steps = [float(e.get("baseStepSize")) for e in root.iter() if e.tag.endswith("}FixedStepAlgorithm")]
    assert steps == [HOLD[flight][1]] == [FLIGHTS[flight]["step"]], steps
    ex = CosimExecution.from_ssp_file(str(path))
    assert ex.step()
    # libcosim also starts at the SSD's DefaultExperiment start.
    start = experiment(path)[0]
    assert ex.status().current_time == int(round((start + steps[0]) * 1e9))


@pytest.mark.parametrize("kind", ["hold", "closed-loop"])
@pytest.mark.parametrize("flight", sorted(HOLD))
def test_ssp_in_fmpy_libcosim_and_the_plain_loop(flight, kind):
    path = ssp(flight, kind)
    stop, step = HOLD[flight]
    b = bindings(path)["controller"]["bindings"]
    targets = [(0.0, b["z_target"][1])]
    deadband = b["deadband"][1]
    loop = fly_targets(path, targets, stop, step)
    t_loop = loop["time"] + step  # the loop records z at the start of each step
    z_loop = np.append(loop["aerobot.z"][1:], np.nan)
    t_f, z_f = fmpy_ssp(path, stop, step)
    t_c, z_c = cosim_ssp(path, stop, step)
    for t, z, what in ((t_loop[:-1], z_loop[:-1], "plain fmpy loop"), (t_f, z_f, "fmpy simulate_ssp"),
                       (t_c, z_c, "libcosim")):
        assert np.all(np.isfinite(z)), what
        assert_held(t, z, targets, stop, deadband, f"{flight}-{kind}, {what}")
    # The same altitude in all three masters, to within the coupling schemes' difference
    # (docs/system.md gives the measured numbers).
    m = min(len(z_f), len(z_c), len(z_loop) - 1)
    settled = t_f[:m] >= SETTLE * stop
    for other, name in ((z_c, "libcosim"), (z_loop, "plain loop")):
        d = np.abs(z_f[:m] - other[:m])
        print(f"{flight}-{kind}: |z(fmpy SSP) - z({name})| max {d.max():.2f} m, settled {d[settled].max():.2f} m")
        # The masters differ in when the controller first sees the altitude (fmpy's SSP
        # master steps first and exchanges after: the commands arrive a step late) and so
        # when each transfer starts and stops: up to a step of a transfer's transient, which
        # with 60 s Venus steps is some 350 m (docs/system.md), inside the deadband.
        assert d.max() <= deadband, f"{flight}-{kind}: fmpy SSP vs {name}: {d.max():.1f} m"


@pytest.mark.parametrize("kind", ["hold", "closed-loop"])
@pytest.mark.parametrize("flight", sorted(HOLD))
def test_target_sequence_plain_loop_and_libcosim(flight, kind):
    """The flight's target sequence (CLOSED_LOOP_FLIGHTS, examples/closed_loop.py) in both systems,
    plain loop and libcosim, both at the flight's communication step: Venus 55 -> 57 ->
    54 km at 60 s, Nevada 1.8 -> 2.3 km from local noon at 1 s (the SP gauge inside the
    controller's limits, both transfers used). libcosim (Jacobi) delivers the controller's
    commands, and on the closed loops the environment's outputs, a step late; the
    controller's filtered rate estimate (rate_time_constant) keeps that from becoming a
    pump/vent limit cycle (docs/controller.md, "Step size and coupling": with the one-step
    difference libcosim started 45 transfers in the last 3 h of Venus's 54 km target, up to
    444 m off at 60 s, 616 m at 120 s)."""
    path = ssp(flight, kind)
    f = FLIGHTS[flight]
    deadband = bindings(path)["controller"]["bindings"]["deadband"][1]
    r = fly_targets(path, f["targets"], f["stop"], f["step"])
    assert_held(r["time"], r["aerobot.z"], f["targets"], f["stop"], deadband, f"{flight}-{kind}, plain loop")
    report(f"{flight}-{kind}, plain loop {f['step']:g} s", r["time"], r["aerobot.z"], f["targets"], f["stop"])
    limits = bindings(path)["controller"]["bindings"]
    assert r["aerobot.dP_SP"].max() <= limits["dP_SP_max"][1] * 1.05
    assert r["controller.vent_cmd"].max() > 0.0 and r["controller.pump_cmd"].max() > 0.0
    t, z = cosim_ssp(path, f["stop"], f["step"], targets=f["targets"])
    report(f"{flight}-{kind}, libcosim {f['step']:g} s", t, z, f["targets"], f["stop"])
    assert_held(t, z, f["targets"], f["stop"], deadband, f"{flight}-{kind}, libcosim")

