//! Starts the flight at the design range's edges: the shape table must build and
//! cover the initial fill for the Venus preset at 52 km neutrally buoyant, and for the
//! Nevada preset at sea level without payload or fittings (docs/model-shape.md,
//! "Convergence criteria"). Each start is the FMU's: the built-in environment of the
//! preset (Venus enters at local sunset) and the launch in thermal equilibrium with it.

use aerobot_physics::shape::{Regime, ShapeLoad};
use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

use crate::{preset, simulation};

/// The shape model's load at the simulation's present state, and its output there (the
/// shape the outputs' areas come from; g cancels out of the shape).
fn shape_now(sim: &Simulation) -> (ShapeLoad, aerobot_physics::shape::ShapeOutput) {
    let o = sim.outputs();
    let load = ShapeLoad {
        v_total: o.v_total,
        rho_atm: o.rho_atm,
        rho_zp_gas: o.m_zp / o.v_zp,
        m_sp_gas: o.m_sp,
        g: 9.80665,
    };
    (load, sim.shape().eval(&load).expect("the state's shape"))
}

/// The Venus preset `p` released neutrally buoyant at `km`, with its payload and fittings
/// scaled by the given factors.
fn venus_neutral(p: &Params, km: u32, payload: f64, fittings: f64) -> Params {
    Params {
        z0: 1e3 * km as f64,
        free_lift0: 0.0,
        m_payload: payload * p.m_payload,
        m_fittings: fittings * p.m_fittings,
        ..p.clone()
    }
}

fn start(p: &Params, i: &Inputs) {
    let sim = simulation(p, i).unwrap_or_else(|e| panic!("z0 = {} m: {e}", p.z0));
    let o = sim.outputs();
    assert!(o.z.is_finite() && (o.z - p.z0).abs() < 1e-6, "z {} vs z0 {}", o.z, p.z0);
}

#[test]
fn venus_starts_neutral_at_52_km() {
    let (mut p, i) = preset("venus");
    p.z0 = 52000.0;
    p.free_lift0 = 0.0;
    start(&p, &i);
}

#[test]
fn nevada_starts_at_sea_level_without_payload_or_fittings() {
    let (mut p, i) = preset("nevada");
    p.site.z_ground = 0.0;
    p.z0 = 0.0;
    p.m_payload = 0.0;
    p.m_fittings = 0.0;
    start(&p, &i);
}

/// The Venus preset starts neutrally buoyant at every kilometre of its design range.
#[test]
fn venus_starts_neutral_at_every_km_from_52_to_62() {
    let (p, i) = preset("venus");
    for km in 52..=62 {
        start(&Params { z0: 1e3 * km as f64, free_lift0: 0.0, ..p.clone() }, &i);
    }
}

/// The Nevada preset starts at every 250 m from its launch elevation up to where its ZP is
/// full (the initialization then reports the free lift as too large for the envelope).
#[test]
fn nevada_starts_every_250_m_from_launch_until_the_zp_is_full() {
    let (p, i) = preset("nevada");
    let mut started = 0;
    for k in 0.. {
        let q = Params { z0: p.site.z_ground + 250.0 * k as f64, ..p.clone() };
        match simulation(&q, &i) {
            Ok(_) => started += 1,
            Err(e) if e.to_string().contains("the envelope holds only") && started > 0 => break,
            Err(e) => panic!("z0 = {} m: {e}", q.z0),
        }
        assert!(k < 200, "the ZP never fills");
    }
    println!("Nevada started at {started} altitudes, 250 m apart, from {} m", p.site.z_ground);
    assert!(started >= 4, "started at {started} altitudes only");
}

/// A neutrally buoyant start on the ground with the pump on from the start: the aerobot
/// settles on the ground and stays there (its free lift falls below zero), every step
/// succeeds. Found at the Nevada design range's sea-level corner (payload and fittings
/// -10 %, SP at 2 kPa, at night): the lift at rest was zero to the integrator's resolution,
/// and the ground contact switched at every sign change of its noise, 200 times in the
/// first 0.1 ms, which failed the step; lift-off now needs `rtol` of the weight.
#[test]
fn a_neutral_start_on_the_ground_with_the_pump_on_rests_there() {
    let (p, i) = preset("nevada");
    let q = Params {
        z0: 0.0,
        site: aerobot_physics::Site {
            z_ground: 0.0,
            start_utc: "2022-07-16T04:00:00Z".to_string(),
            ..p.site.clone()
        },
        free_lift0: 0.0,
        m_payload: 0.9 * p.m_payload,
        m_fittings: 0.9 * p.m_fittings,
        dp_sp0: 2000.0,
        ..p.clone()
    };
    let inputs = Inputs { pump_cmd: 1.0, ..i };
    let mut sim = simulation(&q, &inputs).unwrap();
    for k in 1..=360 {
        sim.do_step(10.0 * k as f64, &inputs).unwrap_or_else(|e| panic!("step to {} s: {e}", 10 * k));
    }
    let o = sim.outputs();
    assert!(o.on_ground && o.z == 0.0 && o.free_lift < 0.0, "{o:?}");
}

/// Nevada flights from the design range's corners stay on the paper's slack shapes (no
/// necked, bridged or below-BVP state): launches neutrally buoyant at sea level, at the
/// 1300 m launch elevation and at 3 km (ground at sea level for the first), payload and
/// fittings at their span ends, the SP launched slack or at 2 kPa; started at night and
/// flown 9 h through it (the gas coldest), with the pump off or held on throughout (to 2-3
/// times the SP's rating), and started at noon (the gas warmest, so the least helium for
/// neutral buoyancy) and flown 18 h through the night, with the pump off or on until the SP
/// reaches its rating `dP_SP_max`. The lowest fill met lies 0.022 V_max above the table's
/// floor; the Nevada band without a shape (docs/model-shape.md, "Necked regime", 0.34-0.66
/// V_max) is out of their reach. (Noon starts pumped on past the rating through the
/// night do reach below the floor: `shape_regime` stand_in.)
#[test]
fn nevada_design_range_flights_through_the_night_stay_on_the_papers_shapes() {
    let (p, i) = preset("nevada");
    let mut closest = f64::INFINITY;
    // start (UTC; local solar time 20.1 h and 12.1 h), hours, pump held past the rating
    for (start_utc, hours, past_rating) in
        [("2022-07-16T04:00:00Z", 9, true), ("2022-07-16T20:00:00Z", 18, false)]
    {
        for z0 in [0.0, 1300.0, 3000.0] {
            for (scale, dp_sp0) in [(0.9, 0.0), (1.1, 2000.0), (0.9, 2000.0), (1.1, 0.0)] {
                for pump in [false, true] {
                    let q = Params {
                        z0,
                        site: aerobot_physics::Site {
                            z_ground: p.site.z_ground.min(z0),
                            start_utc: start_utc.to_string(),
                            ..p.site.clone()
                        },
                        free_lift0: 0.0,
                        m_payload: scale * p.m_payload,
                        m_fittings: scale * p.m_fittings,
                        dp_sp0,
                        ..p.clone()
                    };
                    let mut inputs = Inputs { pump_cmd: if pump { 1.0 } else { 0.0 }, ..i };
                    let mut sim = simulation(&q, &inputs).unwrap_or_else(|e| panic!("z0 {z0}: {e}"));
                    let what = |t: f64| {
                        format!("{start_utc}, z0 {z0}, x{scale}, dP_SP0 {dp_sp0}, pump {pump}, t {t} s")
                    };
                    for k in 1..=(hours * 360) {
                        if !past_rating && sim.outputs().dp_sp >= q.dp_sp_max {
                            inputs.pump_cmd = 0.0;
                        }
                        sim.do_step(10.0 * k as f64, &inputs)
                            .unwrap_or_else(|e| panic!("{}: {e}", what(sim.time())));
                        let o = sim.outputs();
                        let (load, s) = shape_now(&sim);
                        let physical = [Regime::Full, Regime::Slack, Regime::Transition];
                        assert!(physical.contains(&s.regime), "{}: {s:?}", what(sim.time()));
                        let above = (o.v_total - sim.shape().v_min(&load).unwrap()) / sim.shape().v_max();
                        closest = closest.min(above);
                    }
                }
            }
        }
    }
    println!("closest approach to the table's floor: {closest:.3} V_max");
    assert!(closest > 0.0);
}

/// The necked low-fill regime inside the Venus design range uses the families of its own
/// load columns: from a neutral start at every km of 52-62 km (payload and fittings at their
/// design-range ends), pumping ZP helium into the SP until its gauge reaches `dP_SP_max`
/// (at the start's temperatures and altitude: the lowest fill the pump reaches there) meets
/// no load that interpolates a borrowed family (docs/model-shape.md, "In the table": the
/// borrowing columns lie below ~49.6 km). The pump reaches below the necked family's lowest
/// fill by less than 1 % of V_max (measured 0.78 %, at 52 km with the lightest loads, whose
/// lowest necked fill is the zero-column fold), where the lowest shape is held and flagged.
#[test]
fn venus_design_range_necked_states_have_their_own_families() {
    const R_HE: f64 = 2077.1; // J/(kg K)
    let (p, i) = preset("venus");
    let mut necked = 0;
    let mut lowest = f64::INFINITY;
    let mut worst_below = f64::NEG_INFINITY;
    for km in 52..=62 {
        for (payload, fittings) in [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9), (1.0, 1.0)] {
            let q = venus_neutral(&p, km, payload, fittings);
            let sim = simulation(&q, &i).unwrap_or_else(|e| panic!("{km} km: {e}"));
            let (o, shape) = (sim.outputs(), sim.shape());
            let v_sp = 4.0 / 3.0 * std::f64::consts::PI * q.r_sp.powi(3);
            let rho_zp = o.m_zp / o.v_zp;
            // helium the SP takes up to its rating
            let dm = (q.dp_sp_max - o.dp_sp).max(0.0) * v_sp / (R_HE * o.t_sp);
            for k in 0..=40 {
                let f = k as f64 / 40.0;
                let load = ShapeLoad {
                    v_total: o.v_total - f * dm / rho_zp,
                    rho_atm: o.rho_atm,
                    rho_zp_gas: rho_zp,
                    m_sp_gas: o.m_sp + f * dm,
                    g: 8.87, // Venus; g cancels out of the shape (checked only)
                };
                lowest = lowest.min(load.v_total / shape.v_max());
                let out = shape.eval(&load).unwrap_or_else(|e| panic!("{km} km, {load:?}: {e}"));
                if !out.regime.is_necked() {
                    continue;
                }
                necked += 1;
                let [bottom, _] =
                    shape.necked_range(&load).expect("a load in range").expect("a necked section");
                let below = (bottom - load.v_total) / shape.v_max();
                worst_below = worst_below.max(below);
                // inside the family's range: its own columns' shapes, unflagged
                assert!(
                    below > 0.0 || out.regime == Regime::Necked,
                    "{km} km, payload x{payload}, fittings x{fittings}, {load:?}: a borrowed family"
                );
                // below it the lowest shape is held (flagged): the light loads' lowest necked
                // fill is their zero-column fold
                assert!(below < 0.01, "{km} km, {load:?}: {below} V_max below the necked family");
            }
        }
    }
    println!(
        "{necked} necked states, none on a borrowed family; lowest fill {lowest:.3} V_max, at most \
         {worst_below:.1e} V_max below the necked family"
    );
    assert!(necked > 100, "only {necked} necked states were met");
}

/// Flights across the Venus design band meet only the model's physical regimes: the paper's
/// slack shapes, the necked regime and the transition between them, never a flagged stand-in
/// (`Regime::StandIn`; docs/model-shape.md "Transition"). Neutral starts at 52 and 53 km
/// (necked) vent without stop up to the ceiling; starts at 58 and 62 km pump down to 52 km
/// and stop there. Payload and fittings at their design-range ends, 60 s steps, 12 h each.
#[test]
fn venus_design_band_vents_and_pumps_meet_no_flagged_shape() {
    let (p, i) = preset("venus");
    let (mut steps, mut necked, mut transition) = (0, 0, 0);
    for (km, vent) in [(52, true), (53, true), (58, false), (62, false)] {
        for (payload, fittings) in [(0.9, 0.9), (1.1, 1.1), (0.9, 1.1), (1.1, 0.9)] {
            let q = venus_neutral(&p, km, payload, fittings);
            let mut inputs = Inputs {
                vent_cmd: if vent { 1.0 } else { 0.0 },
                pump_cmd: if vent { 0.0 } else { 1.0 },
                ..i
            };
            let mut sim = simulation(&q, &inputs).unwrap_or_else(|e| panic!("{km} km: {e}"));
            for k in 1..=(12 * 60) {
                if !vent && sim.outputs().z < 52_000.0 {
                    inputs.pump_cmd = 0.0;
                }
                sim.do_step(60.0 * k as f64, &inputs).unwrap_or_else(|e| panic!("{km} km: {e}"));
                let o = sim.outputs();
                let (_, s) = shape_now(&sim);
                let what = format!("{km} km, x{payload}/x{fittings}, t {} s, z {:.0} m", sim.time(), o.z);
                assert!(!matches!(s.regime, Regime::StandIn(_)), "{what}: {s:?}");
                assert!(o.z > 51_500.0, "{what}: below the band");
                steps += 1;
                necked += s.regime.is_necked() as usize;
                transition += (s.regime == Regime::Transition) as usize;
            }
        }
    }
    println!("{steps} steps: {necked} necked, {transition} in the transition, none flagged");
    assert!(necked > 100 && transition > 0, "{necked} necked, {transition} transition steps");
}
