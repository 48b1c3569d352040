"""A Nevada Flight-2-like flight with the environment FMU and a vent and a pump period.

The Nevada prototype (target/fmu/aerobot.fmu) coupled to its environment
(target/fmu/environment.fmu: Black Rock, 16 July 2022 from sunrise, docs/environment.md) in
a plain fmpy master loop, with a schedule of helium transfers between the balloons:
venting SP -> ZP (paper Eq. 4) moves helium from the rigid SP into the slack ZP, where it
displaces more air, and raises the aerobot; pumping ZP -> SP (paper Eq. 3) does the
reverse and lowers it.

The two FMUs (the aerobot built with `environment = inputs` and `external_atmosphere =
true`), their parameter bindings (the environment's T_offset and z_ground from the
aerobot's preset) and the connections between them are those of the SSP system
target/ssp/nevada-closed-loop.ssp, read from its SSD (docs/system.md), from sunrise (the
system's own release, at noon, is left out): the controller of that system is left out and
the schedule gives the commands instead. The loop
(aerobot_fmu.Flight.coupled) is Gauss-Seidel: at each communication point the aerobot's
position goes to the environment, the environment's outputs and the scheduled commands go
to the aerobot, then both step.

Three flights: the schedule, the same schedule without the pump, and no action. Writes a
CSV of every aerobot output (and the environment's local solar time and geometric zenith)
and a PNG of altitude (vent green, pump red, as the paper's Figs. of Flights 1 and 2), SP
absolute pressure with the atmosphere, the node and gas temperatures, and the SP helium
mass. It fails (AssertionError naming the numbers) unless venting raises the aerobot above
the no-action flight, pumping lowers it below the vents-only flight, pumping adds helium
to the SP, and m_SP + m_ZP is conserved.

    python examples/nevada_vent_pump.py [--ssp target/ssp/nevada-closed-loop.ssp] [--out out/nevada-vent-pump]
"""

import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import flights as fl  # noqa: E402
from aerobot_fmu import plots  # noqa: E402
from aerobot_fmu.system import component_value  # noqa: E402

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default="target/ssp/nevada-closed-loop.ssp")
    ap.add_argument("--out", default="out/nevada-vent-pump")
    ap.add_argument("--stop", type=float, default=fl.STOP)
    ap.add_argument("--step", type=float, default=fl.STEP)
    args = ap.parse_args(argv)
    for name in ("stop", "step"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            ap.error(f"--{name} must be a positive number, got {v}")
    last = max(t1 for _, _, t1 in fl.SCHEDULE)
    if args.stop < last + 300.0:
        ap.error(f"--stop {args.stop:g} s ends before the schedule has acted (its last period ends at "
                 f"{last:g} s; the checks look 300 s after it)")

    res = fl.fly_schedule(args.ssp, fl.SCHEDULE, args.stop, args.step)
    none = fl.fly_schedule(args.ssp, [], args.stop, args.step)
    no_pump = fl.fly_schedule(args.ssp, [s for s in fl.SCHEDULE if s[0] != "pump"], args.stop, args.step)
    dz_vent, dz_pump, dm_vent, dm_pump = fl.check(res, none, no_pump, fl.SCHEDULE)

    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(out.with_suffix(".csv"), res, delimiter=",", header=",".join(res.dtype.names), comments="")
    plots.nevada_vent_pump(res, none, no_pump, fl.SCHEDULE, out.with_suffix(".png"), component_value(args.ssp, "aerobot", "dP_SP_max"))

    z = res["z"]
    print(f"wrote {out.with_suffix('.csv')} and {out.with_suffix('.png')}")
    print(f"altitude: release {z[0]:.0f} m, max {z.max():.0f} m, final {z[-1]:.0f} m "
          f"(no action: max {none['z'].max():.0f} m, final {none['z'][-1]:.0f} m; "
          f"vent only: final {no_pump['z'][-1]:.0f} m)")
    print(f"vent moved {dm_vent:.3f} kg SP -> ZP, {dz_vent:+.0f} m vs no action 5 min after it closed; "
          f"pump moved {dm_pump:.3f} kg ZP -> SP, {dz_pump:+.0f} m vs vent only 5 min after it stopped")
    over = [r["sp_overpressure"].sum() * args.step / 60.0 for r in (res, none)]
    print(f"SP gauge max {res['dP_SP'].max():.0f} Pa (no action {none['dP_SP'].max():.0f} Pa), "
          f"over its rating (sp_overpressure) for {over[0]:.0f} min (no action {over[1]:.0f} min); "
          f"pump energy {res['pump_energy'][-1]:.0f} J")
    return 0


if __name__ == "__main__":
    sys.exit(main())
