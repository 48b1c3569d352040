"""Concurrency of the environment and controller FMUs (docs/robustness.md, section 4), as the aerobot's is tested
in test_physics.py (test_many_instances_in_threads_equal_sequential_runs,
test_instance_moved_between_threads_mid_run) and the layer's in src/fmi2/tests/fmi/threads.rs
(instances_run_concurrently_and_move_between_threads): instances stepped at the same time
in threads give the sequential runs' numbers bit for bit, and an instance continued on
another thread mid-run gives the run of one thread."""
import numpy as np
import pytest

from conftest import Instance, in_threads, on_a_new_thread

DT = 60.0
T_END = 3600.0


def drive(fmu, k):
    """The inputs of run `k` at time t (each run a different trajectory)."""
    if fmu.model_identifier == "controller":
        # an aerobot 1.5 km off its target, closing in at 1 m/s, the SP at 5 kPa
        return lambda t: {"z": 2500.0 + 200.0 * k + t, "dP_SP": 5000.0, "z_target": 4000.0}
    # the environment along a drifting track (z, lat, lon), by planet
    z0 = 55_000.0 if "venus" in fmu.path.stem else 2000.0 + 500.0 * k
    return lambda t: {"z": z0 + 0.1 * t, "lat": 10.0 * k + 1e-4 * t, "lon": -119.0 + 1e-3 * t}


def fly(inst, u, t0=0.0, t_end=T_END):
    names = inst.fmu.outputs()
    rows = []
    t = t0
    while t < t0 + t_end - 1e-9:
        inst.set_many(u(t))
        inst.slave.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
        t += DT
        rows.append(inst.get_reals(names))
    return np.array(rows)


def sequential(fmu, k):
    with Instance(fmu, name=f"seq-{k}") as inst:
        inst.initialize(inputs=drive(fmu, k)(0.0))
        return fly(inst, drive(fmu, k))


@pytest.mark.parametrize("which", ["environment", "environment_venus", "controller"])
def test_instances_in_threads_equal_sequential_runs(which, request):
    fmu = request.getfixturevalue(which)
    runs = range(4)
    seq = [sequential(fmu, k) for k in runs]

    def go(inst, k):
        inst.initialize(inputs=drive(fmu, k)(0.0))
        return fly(inst, drive(fmu, k))

    par = in_threads(fmu, go, list(runs))
    for k, a, b in zip(runs, seq, par):
        assert a.shape == b.shape and np.array_equal(a, b), f"{which} run {k} differs in a thread"


@pytest.mark.parametrize("which", ["environment", "controller"])
def test_an_instance_moved_between_threads_mid_run(which, request):
    fmu = request.getfixturevalue(which)
    ref = sequential(fmu, 1)
    inst = Instance(fmu, name="moving")
    chunks = []
    try:
        u = drive(fmu, 1)
        inst.initialize(inputs=u(0.0))
        chunk = T_END / 6
        for j in range(6):  # each chunk on a new thread
            chunks.append(on_a_new_thread(lambda: fly(inst, u, j * chunk, chunk)))
    finally:
        inst.free()
    assert np.array_equal(np.concatenate(chunks), ref)
