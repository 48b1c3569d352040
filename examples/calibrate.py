"""Calibrate free lift, convection scale and drag of the Nevada flight to altitude telemetry.

Fits three numbers of target/fmu/aerobot.fmu to an altitude time series (and, with
--use-pressure, the SP absolute pressure) given as CSV with columns `time_s`, `z_m` and
optionally `P_SP_Pa` (lines starting with # are comments):

* free_lift0 [kg], the release free lift;
* convection_scale [1], which multiplies every convective coefficient;
* drag_scale [1], which multiplies both drag coefficients Cd_top and Cd_side (their ratio,
  from the paper's indoor calibration, is kept).

Method: first a scan of the free lift in 50 g steps at nominal convection and drag, as the
paper tailored it by hand (Section IV), then a bounded least-squares refinement of all three
(scipy.optimize.least_squares, trust region, soft-L1 loss so that a few telemetry outliers
do not dominate), residuals weighted by the noise levels --sigma-z and --sigma-p. Each
residual evaluation is one FMU run; the one instance is reused with fmi2Reset.

--make-synthetic writes a telemetry file made by the FMU with known values plus Gaussian
noise, and a sidecar JSON with those values (the shipped examples/data/synthetic_telemetry.csv
was made so). When the telemetry has such a sidecar, the fit is compared with the truth.

The telemetry's sidecar must name the FMU fitted (its GUID), and a fit on a bound of
the scan or of the least-squares box is reported as a warning.

Outputs under --out: fit.json (estimates, 1-sigma from the Jacobian, truth if known), fit.csv
(observed and fitted series) and fit.png.

    python examples/calibrate.py [--telemetry examples/data/synthetic_telemetry.csv] [--out out/calibrate]
    python examples/calibrate.py --make-synthetic examples/data/synthetic_telemetry.csv
"""

import argparse
import math
import pathlib
import sys
import warnings

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "src" / "python"))  # this checkout's package
from aerobot_fmu import calibration as cal  # noqa: E402
from aerobot_fmu import plots  # noqa: E402


def make_synthetic(args):
    meta = cal.make_synthetic(args.make_synthetic, args.fmu, hours=args.hours, telemetry_step=args.telemetry_step,
                              step=args.step, sigma_z=args.sigma_z, sigma_p=args.sigma_p, seed=args.seed)
    n = int(round(meta["flight_s"] / args.telemetry_step)) + 1
    path = pathlib.Path(args.make_synthetic)
    print(f"wrote {path} ({n} samples) and {cal.sidecar(path)}: truth {meta['truth']}")


def calibrate(args):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", cal.FitWarning)
        try:
            res = cal.calibrate(args.telemetry, args.fmu, step=args.step, use_pressure=args.use_pressure,
                                sigma_z=args.sigma_z, sigma_p=args.sigma_p, scan_min=args.scan_min,
                                scan_max=args.scan_max, max_nfev=args.max_nfev)
        except cal.TelemetryError as e:
            raise SystemExit(f"error: {e}")
    out = pathlib.Path(args.out)
    cal.write_fit(out, res)
    s = res["series"]
    plots.calibration(out / "fit.png", s["time_s"], s["z_obs"], s["z_fit"], s["z_scan"], s["p_obs"], s["p_fit"], res)
    est, sd = res["estimate"], res["sigma"]
    print(f"{res['fmu_runs']} FMU runs in {res['wall_s']:.1f} s; scan best free lift "
          f"{res['scan_best_free_lift0'] * 1000:.0f} g; rms altitude residual {res['rms_z_m']:.1f} m")
    for k in cal.FITTED:
        line = f"  {k:17s} = {est[k]:.4f} +- {sd[k]:.4f}"
        if "truth" in res:
            line += f"   (true {res['truth'][k]:g}, error {res['error'][k]:+.4f})"
        print(line)
    for w in caught:
        print(f"warning: {w.message}")
    print(f"wrote {out / 'fit.json'}, {out / 'fit.csv'}, {out / 'fit.png'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", default="target/fmu/aerobot.fmu")
    ap.add_argument("--telemetry", default="examples/data/synthetic_telemetry.csv")
    ap.add_argument("--out", default="out/calibrate")
    ap.add_argument("--use-pressure", action="store_true", help="fit the SP pressure too")
    ap.add_argument("--step", type=float, default=10.0, help="FMU communication step [s]")
    ap.add_argument("--sigma-z", type=float, default=3.0, help="altitude noise [m]")
    ap.add_argument("--sigma-p", type=float, default=30.0, help="SP pressure noise [Pa]")
    ap.add_argument("--scan-min", type=float, default=0.10, help="free-lift scan start [kg]")
    ap.add_argument("--scan-max", type=float, default=0.80, help="free-lift scan end [kg]")
    ap.add_argument("--max-nfev", type=int, default=60, help="least-squares evaluations")
    ap.add_argument("--make-synthetic", metavar="CSV", help="write synthetic telemetry and stop")
    ap.add_argument("--hours", type=float, default=2.0, help="synthetic flight duration [h]")
    ap.add_argument("--telemetry-step", type=float, default=10.0,
                    help="synthetic telemetry sample interval [s]")
    ap.add_argument("--seed", type=int, default=8)
    args = ap.parse_args()
    for name in ("step", "sigma_z", "sigma_p", "hours", "telemetry_step"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            ap.error(f"--{name.replace('_', '-')} must be a positive number, got {v}")
    if not args.scan_min < args.scan_max:
        ap.error(f"--scan-min {args.scan_min} must be below --scan-max {args.scan_max}")
    if not pathlib.Path(args.fmu).is_file():
        ap.error(f"--fmu {args.fmu}: no such file (build it: cargo run --release -p fmu-build)")
    if args.make_synthetic:
        make_synthetic(args)
    else:
        if not pathlib.Path(args.telemetry).is_file():
            ap.error(f"--telemetry {args.telemetry}: no such file")
        calibrate(args)


if __name__ == "__main__":
    main()
