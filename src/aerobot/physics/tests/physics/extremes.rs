//! Physical extremes a long mission or a stuck actuator reaches (docs/robustness.md,
//! section 1): the pump against the SP's pressure (its shut-off head), the SP burst as a
//! terminal event, helium exhausted on one side, and a flight through sunset and
//! sunrise, each with the preset's built-in environment as the FMU runs it.

use aerobot_physics::simulation::{Simulation, StepError, StepReport};
use aerobot_physics::{Inputs, Outputs, Params};

use crate::preset;

/// The simulation the FMU builds for `p`, which must initialize.
fn simulation(p: &Params, i: &Inputs) -> Simulation {
    crate::simulation(p, i).expect("the preset initializes")
}

fn finite(o: &Outputs) -> bool {
    o.reals().iter().all(|(_, v)| v.is_finite())
}

/// Steps of `dt` to `t_end` with `inputs` held, calling `each` after every step with its
/// report; panics on a failed step.
fn fly(
    sim: &mut Simulation,
    t_end: f64,
    dt: f64,
    inputs: &Inputs,
    mut each: impl FnMut(&Simulation, &StepReport),
) {
    while sim.time() < t_end {
        let t = (sim.time() + dt).min(t_end);
        let r = sim.do_step(t, inputs).unwrap_or_else(|e| panic!("do_step to {t}: {e}"));
        assert!(finite(sim.outputs()), "t = {t}: {:?}", sim.outputs());
        each(sim, &r);
    }
}

/// The Nevada FMU with `pump_cmd = 1` held for 10 h: the pump works its way up its curve
/// and the SP gauge levels off below the shut-off head (and far below the burst pressure)
/// instead of climbing at the full rated flow; the same flight on paper Eq. 3 alone (no
/// head) keeps its full flow and ends much higher.
#[test]
fn a_held_pump_saturates_the_sp_below_its_shut_off_head() {
    let (p, i) = preset("nevada");
    let pump = Inputs { pump_cmd: 1.0, ..i };
    let run = |p: &Params| {
        let mut sim = simulation(p, &i);
        let mut hourly = vec![sim.outputs().dp_sp];
        fly(&mut sim, 10.0 * 3600.0, 60.0, &pump, |s, _| {
            if (s.time() % 3600.0).abs() < 1e-6 {
                hourly.push(s.outputs().dp_sp);
            }
        });
        (hourly, *sim.outputs())
    };
    let (curve, o) = run(&p);
    // Paper Eq. 3 alone (no head): the SP keeps inflating until it bursts or the 10 h end.
    let (eq3, eq3_burst) = {
        let mut sim = simulation(&Params { dp_pump_shutoff: 1e12, ..p }, &i);
        let mut hourly = vec![sim.outputs().dp_sp];
        let mut burst = None;
        while sim.time() < 10.0 * 3600.0 {
            let t = sim.time() + 60.0;
            match sim.do_step(t, &pump) {
                Ok(_) if (sim.time() % 3600.0).abs() < 1e-6 => hourly.push(sim.outputs().dp_sp),
                Ok(_) => {}
                Err(e) if e.is_terminal() => {
                    burst = Some(sim.time());
                    break;
                }
                Err(e) => panic!("do_step to {t}: {e}"),
            }
        }
        hourly.push(sim.outputs().dp_sp);
        (hourly, burst)
    };
    let o3_dp_sp = eq3[eq3.len() - 1];
    println!(
        "SP gauge hourly on the curve [kPa]: {:?}",
        curve.iter().map(|x| (x / 100.0).round() / 10.0).collect::<Vec<_>>()
    );
    println!(
        "SP gauge hourly on Eq. 3 alone [kPa]: {:?}",
        eq3.iter().map(|x| (x / 100.0).round() / 10.0).collect::<Vec<_>>()
    );
    println!(
        "after 10 h: curve dP_SP {:.0} Pa mdot {:.3e}; Eq. 3 dP_SP {o3_dp_sp:.0} Pa (burst at {eq3_burst:?} s)",
        o.dp_sp, o.mdot_pump
    );
    let burst = p.sp_burst_factor * p.dp_sp_max;
    assert!(o.dp_sp < p.dp_pump_shutoff && o.dp_sp < burst, "dP_SP {} Pa", o.dp_sp);
    // Levelling off: the last hour's rise is a fraction of the second hour's (the first
    // includes the climb to float).
    let rise = |k: usize| curve[k + 1] - curve[k];
    assert!(rise(9) < 0.5 * rise(1), "hour 2 {} Pa, hour 10 {} Pa", rise(1), rise(9));
    // The flow falls along the pump curve.
    let rho_zp_flow =
        o.mdot_pump / aerobot_physics::transfer::pump_flow_fraction(o.dp_sp, p.dp_sp_max, p.dp_pump_shutoff);
    assert!(o.mdot_pump < 0.6 * rho_zp_flow, "mdot {} vs on Eq. 3 {rho_zp_flow}", o.mdot_pump);
    // Without the head the SP keeps inflating (to the burst, in the built-in environment's
    // warm afternoon).
    assert!(o3_dp_sp > o.dp_sp + 10_000.0, "Eq. 3 alone: {o3_dp_sp} Pa vs {} Pa", o.dp_sp);
}

/// A pump held until it stalls: `pump_stalled` rises once (one report, however many steps
/// it stays stalled), and above its head the pump delivers nothing (the SP gauge can still
/// rise past it as the sun heats the SP gas). A smaller head makes it quick.
#[test]
fn a_stalled_pump_is_flagged_once_and_delivers_nothing_above_its_head() {
    let (p, i) = preset("nevada");
    // Below the head the rating (the SP's 61 kPa survival stays its burst).
    let p = Params { dp_sp_max: 6_000.0, sp_burst_factor: 61.0 / 6.0, dp_pump_shutoff: 12_000.0, ..p };
    let pump = Inputs { pump_cmd: 1.0, ..i };
    let mut sim = simulation(&p, &i);
    let (mut began, mut stalled_steps, mut max_dp) = (0, 0, 0.0f64);
    fly(&mut sim, 12.0 * 3600.0, 60.0, &pump, |s, r| {
        let o = s.outputs();
        began += r.pump_stalled_began as u32;
        stalled_steps += o.pump_stalled as u32;
        max_dp = max_dp.max(o.dp_sp);
        assert_eq!(o.pump_stalled, o.dp_sp >= 0.9 * p.dp_pump_shutoff);
        if o.dp_sp >= p.dp_pump_shutoff {
            assert_eq!(o.mdot_pump, 0.0, "dP_SP {} Pa above the head", o.dp_sp);
        }
        if r.pump_stalled_began {
            assert!(r.to_string().contains("pump stalled"), "{r}");
        }
    });
    println!("stalled for {stalled_steps} steps, raised {began} times, max dP_SP {max_dp:.0} Pa");
    assert_eq!(began, 1, "the stall is reported once");
    assert!(stalled_steps > 60, "stalled for {stalled_steps} steps");
    assert!(max_dp > p.dp_pump_shutoff, "max dP_SP {max_dp}");
    // The command off: no longer stalled.
    sim.do_step(sim.time() + 60.0, &i).unwrap();
    assert!(!sim.outputs().pump_stalled);
}

/// The SP burst is a terminal event: with the pump on paper Eq. 3 (no head) and a low
/// burst factor, the step that reaches `sp_burst_factor * dP_SP_max` fails with
/// `SpBurst` at the located time, the simulation stays there with finite outputs and
/// `sp_burst` raised, and every later step is refused the same way.
#[test]
fn the_sp_burst_ends_the_flight_at_the_burst_time() {
    let (p, i) = preset("nevada");
    let p = Params { dp_pump_shutoff: 1e12, sp_burst_factor: 1.2, ..p };
    let burst = 1.2 * p.dp_sp_max;
    let pump = Inputs { pump_cmd: 1.0, ..i };
    let mut sim = simulation(&p, &i);
    let (err, t_before) = loop {
        let t_before = sim.time();
        match sim.do_step(t_before + 600.0, &pump) {
            Ok(_) => assert!(!sim.outputs().sp_burst && sim.outputs().dp_sp < burst),
            Err(e) => break (e, t_before),
        }
        assert!(sim.time() < 48.0 * 3600.0, "no burst in 48 h: dP_SP {}", sim.outputs().dp_sp);
    };
    let StepError::SpBurst { t, burst_pressure } = err else { panic!("expected SpBurst, got {err}") };
    assert!(err.is_terminal());
    println!("burst at t = {t} s: {err}; dP_SP {} Pa", sim.outputs().dp_sp);
    assert_eq!(burst_pressure, burst);
    assert!(t > t_before && t < t_before + 600.0, "burst at {t} within the step from {t_before}");
    assert_eq!(sim.time(), t);
    let o = *sim.outputs();
    assert!(o.sp_burst && finite(&o));
    assert!((o.dp_sp - burst).abs() < 1e-3 * burst, "dP_SP at the burst {} vs {burst}", o.dp_sp);
    // Terminal: refused again, the state unchanged.
    assert!(matches!(sim.do_step(t + 60.0, &i), Err(StepError::SpBurst { .. })));
    assert_eq!(sim.time(), t);
    assert_eq!(*sim.outputs(), o);
    // A launch above the burst pressure is refused, naming dP_SP0.
    let bad = Params { dp_sp0: 1.3 * p.dp_sp_max, ..p.clone() };
    let e = Simulation::with_environment(&bad, &i, 0.0, None).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("dP_SP0"), "{e}");
    // So are a head at or below the SP's rating and a burst below the rating, each named
    // with its value.
    for (bad, name) in [
        (Params { dp_pump_shutoff: 0.0, ..p.clone() }, "dP_pump_shutoff"),
        (Params { dp_pump_shutoff: p.dp_sp_max, ..p.clone() }, "dP_pump_shutoff"),
        (Params { sp_burst_factor: 0.5, ..p.clone() }, "sp_burst_factor"),
    ] {
        let e = Simulation::with_environment(&bad, &i, 0.0, None).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
}

/// A pump held with no head (paper Eq. 3 alone) and no burst draws the ZP's helium until
/// only the reserve the collapsed ZP keeps is left: `zp_exhausted` rises once, the ZP gas
/// decays onto the reserve instead of going negative, the aerobot has landed, helium is
/// conserved and the flight goes on (200 h; without the limit the step failed at 106 h).
#[test]
fn a_held_pump_exhausts_the_zp_and_the_flight_goes_on() {
    let (p, i) = preset("nevada");
    let p = Params { dp_pump_shutoff: 1e12, sp_burst_factor: 1e3, ..p };
    let pump = Inputs { pump_cmd: 1.0, ..i };
    let mut sim = simulation(&p, &i);
    let m0 = sim.outputs().m_zp + sim.outputs().m_sp;
    let (mut began, mut first) = (0, None);
    fly(&mut sim, 200.0 * 3600.0, 600.0, &pump, |s, r| {
        began += r.zp_exhausted_began as u32;
        if r.zp_exhausted_began {
            first = Some(s.time());
        }
        let o = s.outputs();
        assert!(o.m_zp > 0.0 && o.mdot_pump >= 0.0, "{o:?}");
        let m = o.m_zp + o.m_sp;
        assert!((m - m0).abs() <= 1e-9 * m0, "helium {m} vs {m0} kg");
    });
    let o = sim.outputs();
    println!(
        "ZP exhausted at {first:?} s; at 200 h m_ZP {:.4} kg, m_SP {:.4} kg, dP_SP {:.0} Pa",
        o.m_zp, o.m_sp, o.dp_sp
    );
    assert_eq!(began, 1);
    assert!(o.zp_exhausted && o.on_ground);
    assert!(o.m_zp < 0.02 * m0, "m_ZP {} of {m0} kg", o.m_zp);
}

/// A vent held for a day empties the SP into the ZP until the SP is slack: `sp_slack`
/// rises, the vent flow stops with no pressure left to drive it, the SP keeps its helium
/// at the ZP's pressure (it cannot be vented below that), helium is conserved and the
/// outputs stay finite.
#[test]
fn a_vent_held_for_a_day_leaves_the_sp_slack() {
    let (p, i) = preset("nevada");
    let vent = Inputs { vent_cmd: 1.0, ..i };
    let mut sim = simulation(&p, &i);
    let m0 = sim.outputs().m_zp + sim.outputs().m_sp;
    let mut slack_steps = 0;
    fly(&mut sim, 24.0 * 3600.0, 60.0, &vent, |s, _| {
        let o = s.outputs();
        slack_steps += o.sp_slack as u32;
        if o.sp_slack {
            assert_eq!(o.mdot_vent, 0.0, "no vent flow from a slack SP");
            assert!(o.dp_sp <= 0.0);
        }
        assert!(o.m_sp > 0.0);
        let m = o.m_zp + o.m_sp;
        assert!((m - m0).abs() <= 1e-9 * m0, "helium {m} vs {m0} kg");
    });
    println!("SP slack for {slack_steps} of 1440 steps; m_SP at 24 h {:.4} kg", sim.outputs().m_sp);
    assert!(slack_steps > 60, "the SP went slack for {slack_steps} steps");
}

/// A day (26 h) of the Nevada flight with its built-in environment: the sun sets and rises once
/// each, `sun_up` follows the sun's zenith (off below the horizon, and the direct sun with
/// it), each change is reported once, and the gases cool at night.
#[test]
fn sunset_and_sunrise_are_flagged_once_each() {
    let (p, i) = preset("nevada");
    let mut sim = simulation(&p, &i);
    assert!(sim.outputs().sun_up, "Flight 2 launched at sunrise");
    let (mut sets, mut rises, mut t_set, mut t_rise) = (0, 0, 0.0, 0.0);
    let (mut t_zp_day, mut t_zp_night) = (0.0f64, f64::INFINITY);
    fly(&mut sim, 26.0 * 3600.0, 60.0, &i, |s, r| {
        let o = s.outputs();
        let e = s.evaluation().unwrap();
        assert_eq!(o.sun_up, e.inputs.sun_zenith < std::f64::consts::FRAC_PI_2);
        if r.sunset {
            sets += 1;
            t_set = s.time();
            assert!(r.to_string().contains("sunset"), "{r}");
        }
        if r.sunrise {
            rises += 1;
            t_rise = s.time();
        }
        if o.sun_up {
            t_zp_day = t_zp_day.max(o.t_zp);
        } else {
            t_zp_night = t_zp_night.min(o.t_zp);
        }
    });
    println!("sunset at {:.2} h, sunrise at {:.2} h; T_ZP max by day {t_zp_day:.1} K, min at night {t_zp_night:.1} K", t_set / 3600.0, t_rise / 3600.0);
    assert_eq!((sets, rises), (1, 1));
    assert!(t_set < t_rise);
    assert!(t_zp_night < t_zp_day - 5.0);
}

/// One Venus solar day (116.75 Earth days, the built-in environment's `venus::SOLAR_DAY`)
/// of the Venus FMU's preset with its built-in environment at 60 s communication steps, no
/// command: no NaN, helium conserved to 1e-9 relative, the float inside the 52-62 km band.
/// The sun rises and sets at the aerobot many times: it drifts around the planet with the
/// winds in days, not months.
#[test]
fn a_venus_solar_day_at_60_s_steps_stays_in_the_band_and_conserves_helium() {
    let (p, i) = preset("venus");
    let mut sim = simulation(&p, &i);
    let m0 = sim.outputs().m_zp + sim.outputs().m_sp;
    let days = 116.75;
    let (mut z_lo, mut z_hi, mut drift, mut sun_changes) = (f64::INFINITY, 0.0f64, 0.0f64, 0u32);
    fly(&mut sim, days * 86400.0, 60.0, &i, |s, r| {
        let o = s.outputs();
        z_lo = z_lo.min(o.z);
        z_hi = z_hi.max(o.z);
        drift = drift.max(((o.m_zp + o.m_sp) - m0).abs() / m0);
        sun_changes += (r.sunrise || r.sunset) as u32;
    });
    println!(
        "{days} d: z {:.0}..{:.0} m, helium drift {drift:.2e}, {sun_changes} sunrises and sunsets",
        z_lo, z_hi
    );
    assert!(drift <= 1e-9, "helium drift {drift:e}");
    assert!(z_lo >= 52_000.0 && z_hi <= 62_000.0, "z {z_lo}..{z_hi} m");
    assert!(sun_changes >= 2, "{sun_changes} sunrises and sunsets");
}
