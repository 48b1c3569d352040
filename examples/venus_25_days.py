"""A 25-Earth-day Venus flight of the 12.5 m design, like the paper's Venus figure (Section V).

Entry at the preset's 55 km, 5 deg latitude, longitude 0, at local sunset (local solar
time 18 h); one circumnavigation passive, then a vent (SP -> ZP, raises the float) as soon
as the unwrapped longitude has gone once round the planet, then a pump (ZP -> SP, lowers
it) on the dayside after the third local noon, when solar power is abundant (paper
Section V).

The environment is by default the aerobot FMU's own built-in one (target/fmu/aerobot-venus.fmu,
`environment = builtin`: the VIRA atmosphere, the cloud-level diffuse solar and thermal
fluxes and the super-rotating winds of docs/environment.md, evaluated inside the FMU at
its own position and time). It is the same environment crate as
target/fmu/environment-venus.fmu, without the one-step delay of a coupling and with one
FMU to step. `--ssp target/ssp/venus-closed-loop.ssp` flies the aerobot coupled to
environment-venus.fmu instead (aerobot_fmu.Flight.coupled: the SSD's bindings and connections,
its controller left out).

The schedule reads only the outputs: the aerobot's `lon` (unwrapped: the westward drift
makes it decrease) and the local solar time at the aerobot (a local noon is its crossing
of 12 h; the environment FMU's `local_solar_time` when coupled).

Writes a CSV of every aerobot output at every communication point and a PNG of the
latitude/longitude track (coloured by day) and the altitude (vent green, pump red, night
grey, local noons marked), with the gas superheat. Prints the night-time float before and
after each transfer (night: local solar time 20-04 h, away from the daytime excursion).

    python examples/venus_25_days.py [--fmu target/fmu/aerobot-venus.fmu | --ssp SSP] [--out out/venus-25-days]
"""

import argparse
import math
import pathlib
import sys
import time as wallclock

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import Flight, plots  # noqa: E402
from aerobot_fmu import flights as fl  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--fmu", default="target/fmu/aerobot-venus.fmu", help="the aerobot, built-in environment")
    src.add_argument("--ssp", help="fly the aerobot and the environment FMU of this SSP instead")
    ap.add_argument("--out", default="out/venus-25-days")
    ap.add_argument("--days", type=float, default=25.0)
    ap.add_argument("--step", type=float, default=60.0, help="communication step [s]")
    ap.add_argument("--vent-hours", type=float, default=0.25)
    ap.add_argument("--pump-hours", type=float, default=2.0)
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="override an aerobot parameter, e.g. external_convection=2")
    args = ap.parse_args(argv)

    for name in ("days", "step", "vent_hours", "pump_hours"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            ap.error(f"--{name.replace('_', '-')} must be a positive number, got {v}")
    params = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--param {item!r}: expected NAME=VALUE")
        try:
            params[name] = value.lower() == "true" if value.lower() in ("true", "false") else float(value)
        except ValueError:
            ap.error(f"--param {name}={value!r}: not a number nor true/false")
    try:
        flight = Flight.coupled(args.ssp, params) if args.ssp else Flight.builtin(args.fmu, params)
    except ValueError as e:
        ap.error(f"--param: {e}")
    tic = wallclock.time()
    try:
        res, intervals, noon_times = fl.fly_venus(flight, args.days, args.step, args.vent_hours, args.pump_hours)
    finally:
        flight.free()
    run_s = wallclock.time() - tic

    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(out.with_suffix(".csv"), res, delimiter=",", header=",".join(res.dtype.names), comments="")
    source = f"{pathlib.Path(args.ssp).name}: aerobot + environment FMU" if args.ssp else \
        f"{pathlib.Path(args.fmu).name}, built-in environment"
    plots.venus(res, intervals, noon_times, f"Altitude over the Venus surface ({source})", out.with_suffix(".png"))

    z_km = res["z"] / 1000.0
    n = len(res) - 1
    print(f"wrote {out.with_suffix('.csv')} and {out.with_suffix('.png')} ({n} steps of {args.step:g} s in "
          f"{run_s:.1f} s)")
    print(f"circumnavigations: {(res['lon_unwrapped'][0] - res['lon_unwrapped'][-1]) / 360.0:.2f}, "
          f"local noons at day {', '.join(f'{t / fl.DAY:.2f}' for t in noon_times)}; "
          f"latitude {res['lat'][0]:.1f} -> {res['lat'][-1]:.1f} deg")
    print(f"altitude: min {z_km.min():.2f} km, max {z_km.max():.2f} km, final {z_km[-1]:.2f} km; "
          f"SP gauge {res['dP_SP'].min():.0f}..{res['dP_SP'].max():.0f} Pa "
          f"(sp_overpressure for {res['sp_overpressure'].sum() * args.step / 3600:.1f} h, "
          f"zp_full for {res['zp_full'].sum() * args.step / 3600:.1f} h)")
    for e in fl.transfer_effects(res, intervals):
        print(f"{e['kind']} at day {e['t0'] / fl.DAY:.2f} ({(e['t1'] - e['t0']) / 3600:.1f} h, m_SP "
              f"{e['dm_SP']:+.2f} kg): night float {e['before'] / 1000:.2f} km before, "
              f"{e['after'] / 1000:.2f} km after")
    assert any(k == "vent" for k, _, _ in intervals), "no circumnavigation within the flight: no vent"
    assert any(k == "pump" for k, _, _ in intervals), "no third local noon within the flight: no pump"
    return 0


if __name__ == "__main__":
    sys.exit(main())
