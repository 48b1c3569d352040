"""The figures of the examples: titled, with units, the SP rating drawn where SP pressure
is plotted, and the landing and the SP burst marked. Every function writes a PNG.

Event markers read the aerobot's flags: a landing is `on_ground` rising after the
aerobot has flown, the burst is `sp_burst` rising (the last row of a burst flight).
"""

from __future__ import annotations

import math
import pathlib
from typing import Any, Mapping, Sequence

import numpy as np

from .fmpy_util import start_value

def _save(fig: Any, path: Any, dpi: int) -> None:
    """Lays out, writes and closes a figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def events(t: np.ndarray, on_ground: np.ndarray | None, sp_burst: np.ndarray | None) -> list[tuple[str, float]]:
    """[(kind, time)] of the landings (on_ground rising after a flight) and the burst."""
    out: list[tuple[str, float]] = []
    for kind, flag in (("landing", on_ground), ("burst", sp_burst)):
        if flag is None:
            continue
        f = np.asarray(flag) > 0.5
        rising = np.flatnonzero(f[1:] & ~f[:-1]) + 1
        out += [(kind, float(t[i])) for i in rising]
    return out


def mark_events(axes: Sequence[Any], x: np.ndarray, on_ground: np.ndarray | None = None,
                sp_burst: np.ndarray | None = None) -> None:
    """Vertical lines at every landing (brown) and the burst (black), labelled once on the
    first axis; x is the plotted time axis."""
    labelled: set[str] = set()
    for kind, xe in events(x, on_ground, sp_burst):
        for j, a in enumerate(axes):
            first = j == 0 and kind not in labelled
            a.axvline(xe, color="saddlebrown" if kind == "landing" else "k", ls="-.", lw=1.2,
                      label=kind if first else None)
        labelled.add(kind)


def sp_rating(ax: Any, rating: float | None, scale: float = 1.0, offset: np.ndarray | float = 0.0,
              x: np.ndarray | None = None) -> None:
    """The SP's rating dP_SP_max [Pa] as a red dashed line: on a gauge axis (offset 0) a
    constant, on an absolute one the atmosphere plus the rating (offset the P_atm series)."""
    if rating is None or not math.isfinite(rating):
        return
    if np.ndim(offset) == 0:
        ax.axhline((float(offset) + rating) / scale, color="r", ls="--", lw=1, label="SP rating dP_SP_max")
    else:
        ax.plot(x, (np.asarray(offset) + rating) / scale, "r--", lw=1, label="SP rating (P_atm + dP_SP_max)")


def fmu_rating(fmu: Any) -> float | None:
    """The aerobot FMU's dP_SP_max start value [Pa], None if it has none."""
    return start_value(fmu, "dP_SP_max")


def default_flight(res: np.ndarray, title: str, path: Any, rating: float | None = None) -> None:
    """Altitude, SP and atmospheric pressure, node temperatures of one aerobot run."""
    plt = _plt()
    t_min = res["time"] / 60.0
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(t_min, res["z"] / 1000.0, "k")
    ax[0].set_ylabel("altitude [km]")
    ax[0].set_title(title)
    ax[1].plot(t_min, res["P_SP"] / 1000.0, "b", label="SP absolute")
    ax[1].plot(t_min, res["P_atm"] / 1000.0, "g--", label="atmosphere")
    sp_rating(ax[1], rating, 1000.0, res["P_atm"], t_min)
    ax[1].set_ylabel("pressure [kPa]")
    for name in ["T1", "T2", "T3", "T4", "T_ZP", "T_SP", "T_atm"]:
        ax[2].plot(t_min, res[name] - 273.15, label=name)
    ax[2].set_ylabel("temperature [degC]")
    ax[2].set_xlabel("time [min]")
    mark_events(ax, t_min, _col(res, "on_ground"), _col(res, "sp_burst"))
    if ax[0].get_legend_handles_labels()[0]:
        ax[0].legend(loc="best", fontsize=8)
    ax[1].legend()
    ax[2].legend(ncol=4)
    for a in ax:
        a.grid(True, alpha=0.3)
    _save(fig, path, 110)


def _col(res: np.ndarray, name: str) -> np.ndarray | None:
    return res[name] if name in (res.dtype.names or ()) else None


def closed_loop(r: np.ndarray, deadband: float, rating: float | None, title: str, path: Any) -> None:
    """Altitude with the target and the deadband, SP gauge with its rating, commands."""
    plt = _plt()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 8))
    h = r["time"] / 3600
    ax[0].plot(h, r["aerobot.z"] / 1000, label="z")
    ax[0].plot(h, r["z_target"] / 1000, "k--", label="target")
    ax[0].fill_between(h, (r["z_target"] - deadband) / 1000, (r["z_target"] + deadband) / 1000, color="k",
                       alpha=0.1, label="deadband")
    ax[0].set_ylabel("altitude [km]")
    ax[0].set_title(title)
    ax[1].plot(h, r["aerobot.dP_SP"] / 1000, label="SP gauge dP_SP")
    sp_rating(ax[1], rating, 1000.0)
    ax[1].set_ylabel("SP gauge [kPa]")
    ax[2].plot(h, r["controller.vent_cmd"], "g", label="vent_cmd")
    ax[2].plot(h, r["controller.pump_cmd"], "r", label="pump_cmd")
    ax[2].set_ylabel("command [1]")
    ax[2].set_xlabel("time [h]")
    mark_events(ax, h, _col(r, "aerobot.on_ground"), _col(r, "aerobot.sp_burst"))
    for a in ax:
        a.legend(fontsize=8, loc="best")
    _save(fig, path, 100)


# Units of the Monte Carlo panels.
UNITS = {"free_lift0": "kg", "Cd_top": "1", "Cd_side": "1", "convection_scale": "1", "alpha_ZP": "1",
         "eps_ZP": "1", "ceiling_m": "m", "float_alt_m": "m", "max_dP_SP_Pa": "Pa"}


def monte_carlo(path: Any, rows: Sequence[Mapping[str, Any]], env: Mapping[str, np.ndarray] | None,
                t_keep: np.ndarray, timing: Mapping[str, Any], params: Sequence[str],
                rating: float | None = None) -> None:
    """Histograms (with units) of the samples and results of the runs that flew, the
    SP rating on the pressure histogram, and the altitude envelopes."""
    plt = _plt()
    good = [r for r in rows if r["status"] == "ok"]
    panels = list(params) + ["ceiling_m", "float_alt_m", "max_dP_SP_Pa"]
    fig = plt.figure(figsize=(14, 11))
    gs = fig.add_gridspec(4, 3)
    for i, name in enumerate(panels):
        ax = fig.add_subplot(gs[i // 3, i % 3])
        vals = np.array([r[name] for r in good])
        ax.hist(vals, bins=20, color="C0" if i < len(params) else "C1")
        if name == "max_dP_SP_Pa" and rating is not None:
            ax.axvline(rating, color="r", ls="--", label="SP rating dP_SP_max")
            ax.legend(fontsize=8)
        base = name[:-2] if name.endswith(("_m",)) else name[:-3] if name.endswith("_Pa") else name
        ax.set_xlabel(f"{base} [{UNITS.get(name, '1')}]")
        ax.set_ylabel("runs")
        ax.grid(True, alpha=0.3)
    ax = fig.add_subplot(gs[3, :])
    if env is not None:
        tm = t_keep / 60.0
        ax.fill_between(tm, env["min"], env["max"], color="C0", alpha=0.15, label="min-max")
        ax.fill_between(tm, env["p5"], env["p95"], color="C0", alpha=0.35, label="5-95 %")
        ax.plot(tm, env["p50"], "k", label="median")
    ax.set_xlabel("time [min]")
    ax.set_ylabel("altitude [m]")
    ax.legend(loc="lower right")
    ax.grid(True, alpha=0.3)
    failed = sum(1 for r in rows if r["status"].startswith("failed"))
    burst = sum(1 for r in rows if r["status"].startswith("burst"))
    # without a rate (the docs' figure): a rerun must draw the same picture
    rate = f", {timing['runs_per_second']:.2f} runs/s" if "runs_per_second" in timing else ""
    fig.suptitle(f"Nevada flight Monte Carlo: {len(rows)} runs ({failed} failed, {burst} burst), "
                 f"{timing['mode']}{rate}")
    _save(fig, path, 100)


def tornado(path: Any, rows: Sequence[Mapping[str, Any]], base: Mapping[str, float], hours: float) -> None:
    """The sensitivity study's bars sorted by total swing."""
    from .campaigns import swing

    plt = _plt()
    ok = sorted([r for r in rows if r["status"] == "ok"], key=swing)
    fig, ax = plt.subplots(figsize=(9, 0.6 * len(ok) + 1.8))
    y = range(len(ok))
    ax.barh(y, [r["dz_float_low_m"] for r in ok], color="C0", label="low value")
    ax.barh(y, [r["dz_float_high_m"] for r in ok], color="C3", alpha=0.7, label="high value")
    ax.set_yticks(list(y))
    ax.set_yticklabels([f"{r['parameter']}\n{r['low']:.3g} / {r['high']:.3g} {r['unit']}" for r in ok], fontsize=8)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel(f"float altitude change [m] (nominal {base['float_alt_m']:.0f} m, "
                  f"mean of the last 30 min of {hours:g} h)")
    ax.set_title("Nevada flight: one-at-a-time sensitivity (+-1 sd; T_offset +-3 K)")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(True, axis="x", alpha=0.3)
    _save(fig, path, 100)


def calibration(path: Any, t: np.ndarray, z_obs: np.ndarray, z_fit: np.ndarray, z_scan: np.ndarray,
                p_obs: np.ndarray | None, p_fit: np.ndarray, res: Mapping[str, Any]) -> None:
    """Telemetry against the scan's best and the fit, the residual, the SP pressure."""
    plt = _plt()
    est = res["estimate"]
    tm = t / 60.0
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True, gridspec_kw={"height_ratios": [3, 1, 2]})
    ax[0].plot(tm, z_obs, ".", ms=2, color="0.5", label="telemetry")
    ax[0].plot(tm, z_scan, "b--", label=f"50 g scan best ({res['scan_best_free_lift0'] * 1000:.0f} g)")
    ax[0].plot(tm, z_fit, "r", label="least-squares fit: " + ", ".join(f"{k} {v:.3f}" for k, v in est.items()))
    ax[0].set_ylabel("altitude [m]")
    title = "Calibration to " + pathlib.Path(res["telemetry"]).name
    if "truth" in res:
        title += " (truth: " + ", ".join(f"{k} {v:g}" for k, v in res["truth"].items()) + ")"
    ax[0].set_title(title, fontsize=9)
    ax[0].legend(fontsize=8)
    ax[1].plot(tm, z_obs - z_fit, ".", ms=2, color="r")
    ax[1].set_ylabel("residual [m]")
    if p_obs is not None:
        ax[2].plot(tm, p_obs / 1000.0, ".", ms=2, color="0.5", label="telemetry")
    ax[2].plot(tm, p_fit / 1000.0, "r", label="fit")
    ax[2].set_ylabel("SP absolute [kPa]")
    ax[2].set_xlabel("time [min]")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    _save(fig, path, 100)


def venus(res: np.ndarray, intervals: Sequence[tuple[str, float, float]], noon_times: Sequence[float], title: str,
          path: Any) -> None:
    """The Venus flight: the latitude/longitude track coloured by day (entry, transfers,
    local noons), the altitude (night grey, vent green, pump red, noons, landing and burst)
    and the gas superheat."""
    from .flights import DAY, wrap180

    plt = _plt()
    days = res["time"] / DAY
    fig = plt.figure(figsize=(14, 8))
    gs = fig.add_gridspec(2, 2, height_ratios=[3, 1.4])
    ax_map = fig.add_subplot(gs[:, 0])
    ax_z = fig.add_subplot(gs[0, 1])
    ax_t = fig.add_subplot(gs[1, 1], sharex=ax_z)
    sc = ax_map.scatter(wrap180(res["lon"]), res["lat"], c=days, s=2, cmap="viridis")
    ax_map.plot(res["lon"][0], res["lat"][0], "k*", ms=12, label="entry (local sunset)")
    for kind, t0, t1 in intervals:
        m = (res["time"] >= t0) & (res["time"] <= t1)
        ax_map.plot(wrap180(res["lon"][m]), res["lat"][m], "o", ms=4, color="g" if kind == "vent" else "r",
                    label=kind)
    for i, tn in enumerate(noon_times):
        k = int(np.searchsorted(res["time"], tn))
        ax_map.plot(wrap180(res["lon"][k]), res["lat"][k], "y^", ms=8, mec="k",
                    label="local noon" if i == 0 else None)
    fig.colorbar(sc, ax=ax_map, label="time [Earth days]")
    ax_map.set_xlim(-180, 180)
    ax_map.set_xlabel("longitude [deg]")
    ax_map.set_ylabel("latitude [deg]")
    ax_map.set_title("Aerobot latitude and longitude")
    # below the map: a legend inside it covers the track's markers
    ax_map.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=4, fontsize=8)

    night = (res["local_solar_time"] >= 18.0) | (res["local_solar_time"] < 6.0)
    for a in (ax_z, ax_t):
        a.fill_between(days, 0, 1, where=night, transform=a.get_xaxis_transform(), color="0.88", lw=0,
                       label="night")
        for kind, t0, t1 in intervals:
            w = max(t1 - t0, 0.1 * DAY)  # at least a few hours wide, to show on a 25-day axis
            a.axvspan(t0 / DAY, (t0 + w) / DAY, color="g" if kind == "vent" else "r", alpha=0.5, lw=0, label=kind)
        for i, tn in enumerate(noon_times):
            a.axvline(tn / DAY, color="orange", ls="--", lw=1, label="local noon" if i == 0 else None)
        a.grid(True, alpha=0.3)
    ax_z.plot(days, res["z"] / 1000.0, "k", lw=0.9)
    mark_events([ax_z, ax_t], days, _col(res, "on_ground"), _col(res, "sp_burst"))
    ax_z.set_ylabel("altitude [km]")
    ax_z.set_title(title)
    ax_z.legend(loc="upper left", ncol=2, fontsize=8)
    ax_t.plot(days, res["T_ZP"] - res["T_atm"], label="T_ZP - T_atm")
    ax_t.plot(days, res["T_SP"] - res["T_atm"], label="T_SP - T_atm")
    ax_t.set_ylabel("gas superheat [K]")
    ax_t.set_xlabel("time [Earth days]")
    ax_t.legend(loc="upper left", ncol=2)
    _save(fig, path, 110)


def _shade(ax: Any, schedule: Sequence[tuple[str, float, float]]) -> None:
    for kind, t0, t1 in schedule:
        ax.axvspan(t0 / 60.0, t1 / 60.0, color="g" if kind == "vent" else "r", alpha=0.15, lw=0)


def nevada_vent_pump(res: np.ndarray, none: np.ndarray, no_pump: np.ndarray,
                     schedule: Sequence[tuple[str, float, float]], path: Any, rating: float | None = None) -> None:
    """The Nevada vent-and-pump flights: altitude of the three, SP pressure with the
    atmosphere and the SP rating, temperatures, SP helium; periods shaded, landing and
    burst marked."""
    plt = _plt()
    t_min = res["time"] / 60.0
    fig, ax = plt.subplots(4, 1, figsize=(9, 12), sharex=True)
    ax[0].plot(t_min, res["z"] / 1000.0, "k", label="vent and pump")
    ax[0].plot(none["time"] / 60.0, none["z"] / 1000.0, "k:", label="no action")
    ax[0].plot(no_pump["time"] / 60.0, no_pump["z"] / 1000.0, "k--", lw=0.8, label="vent only")
    ax[0].set_ylabel("altitude [km]")
    ax[0].legend(loc="lower right")
    ax[0].set_title("Nevada Flight-2-like flight (aerobot.fmu + environment.fmu): vent green, pump red")
    ax[1].plot(t_min, res["P_SP"] / 1000.0, "b", label="SP absolute")
    ax[1].plot(t_min, res["P_atm"] / 1000.0, "g--", label="atmosphere")
    sp_rating(ax[1], rating, 1000.0, res["P_atm"], t_min)
    ax[1].set_ylabel("pressure [kPa]")
    ax[1].legend()
    for name in ["T1", "T2", "T3", "T4", "T_ZP", "T_SP", "T_atm"]:
        ax[2].plot(t_min, res[name] - 273.15, label=name, ls="--" if name == "T_atm" else "-")
    ax[2].set_ylabel("temperature [degC]")
    ax[2].legend(ncol=4)
    ax[3].plot(t_min, res["m_SP"], "m")
    ax[3].set_ylabel("SP helium m_SP [kg]")
    ax[3].set_xlabel("time after release at sunrise [min]")
    mark_events(ax, t_min, _col(res, "on_ground"), _col(res, "sp_burst"))
    for a in ax:
        _shade(a, schedule)
        a.grid(True, alpha=0.3)
    _save(fig, path, 110)


#: The FMU's `shape_regime` values and their names (docs/model-shape.md, "Regimes").
SHAPE_REGIMES = {1: "full", 2: "slack", 3: "transition", 4: "necked", 5: "stand-in"}


def shape_regimes(res: np.ndarray, title: str, path: Any) -> None:
    """The envelope's shape regimes met by a flight: the top drag area against the displaced
    volume, and the altitude over time, each sample coloured by its `shape_regime`."""
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    t_day = res["time"] / 86_400.0
    for value, name in SHAPE_REGIMES.items():
        m = res["shape_regime"] == value
        if m.any():
            ax[0].plot(res["V_total"][m], res["A_top"][m], ".", ms=2, color=f"C{value - 1}", label=name)
            ax[1].plot(t_day[m], res["z"][m] / 1000.0, ".", ms=1, color=f"C{value - 1}", label=name)
    ax[0].set_xlabel("displaced volume V_total [m3]")
    ax[0].set_ylabel("top drag area A_top [m2]")
    ax[1].set_xlabel("time [Earth days]")
    ax[1].set_ylabel("altitude [km]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, markerscale=6, loc="best")
    fig.suptitle(title)
    _save(fig, path, 100)
