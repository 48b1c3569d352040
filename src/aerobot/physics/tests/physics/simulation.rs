//! The checked physics tests of the assembled model (docs/requirements.md sections 3 and 7),
//! with the real shape model and the built-in atmosphere.

use aerobot_physics::atmosphere::EARTH;
use aerobot_physics::gas::HELIUM;
use aerobot_physics::simulation::{ModelError, SavedSimulation, Simulation, StepError};
use aerobot_physics::{ExternalConvection, Inputs, Outputs, Params, ThermalInit};

fn run(sim: &mut Simulation, t_end: f64, dt: f64, inputs: &Inputs, mut each: impl FnMut(&Simulation)) {
    let n = ((t_end - sim.time()) / dt).round() as usize;
    let t0 = sim.time();
    for k in 1..=n {
        let t = if k == n { t_end } else { t0 + k as f64 * dt };
        sim.do_step(t, inputs).unwrap_or_else(|e| panic!("do_step to {t}: {e}"));
        each(sim);
    }
}

/// `p` launched at t = 0 with the default inputs, which it returns for the steps.
fn launch(p: &Params) -> (Simulation, Inputs) {
    let inputs = Inputs::default();
    (Simulation::new(p, &inputs, 0.0).expect("the aerobot initializes"), inputs)
}

fn finite(o: &Outputs) -> bool {
    o.reals().iter().all(|(_, v)| v.is_finite())
}

#[test]
fn default_flight_climbs_from_the_launch_site() {
    let p = Params::default();
    let (mut sim, inputs) = launch(&p);
    let o0 = *sim.outputs();
    assert_eq!(o0.z, 1300.0);
    assert!((o0.free_lift - 0.42).abs() < 1e-9, "free lift {}", o0.free_lift);
    let mut z_min = f64::INFINITY;
    run(&mut sim, 7200.0, 1.0, &inputs, |s| {
        let o = s.outputs();
        assert!(finite(o), "non-finite output at t = {}: {o:?}", s.time());
        assert!(!o.on_ground, "back on the ground at t = {}", s.time());
        assert_eq!(o.sp_overpressure, o.dp_sp > p.dp_sp_max);
        z_min = z_min.min(o.z);
    });
    let o = sim.outputs();
    println!(
        "default flight at 2 h: z = {:.1} m, v_z = {:.4} m/s, T_ZP - T_atm = {:.2} K, T4 - T_atm = {:.2} K, \
         dP_SP = {:.0} Pa, zp_full = {}, internal steps = {}, rhs evaluations = {}",
        o.z,
        o.v_z,
        o.t_zp - o.t_atm,
        o.t4 - o.t_atm,
        o.dp_sp,
        o.zp_full,
        sim.integrator().n_accept(),
        sim.integrator().n_eval()
    );
    assert!(z_min >= 1300.0);
    assert!(o.z > 2000.0, "the default flight did not climb: z = {}", o.z);
    assert!(o.dp_sp > 0.0);
}

#[test]
fn with_more_free_lift_the_zp_fills_and_the_aerobot_floats_on_superpressure() {
    let p = Params { free_lift0: 2.0, ..Params::default() };
    let (mut sim, inputs) = launch(&p);
    let mut t_full = None;
    let mut z_max: f64 = 0.0;
    run(&mut sim, 7200.0, 1.0, &inputs, |s| {
        let o = s.outputs();
        assert!(finite(o));
        z_max = z_max.max(o.z);
        if o.zp_full && t_full.is_none() {
            t_full = Some(s.time());
        }
    });
    let o = sim.outputs();
    let p_zp = o.p_sp - o.dp_sp;
    println!(
        "free lift 2 kg: ZP full at {t_full:?} s, z_max = {z_max:.1} m, z(2 h) = {:.1} m, v_z = {:.5} m/s, \
         ZP superpressure {:.1} Pa, V_total = {:.3} m3",
        o.z,
        o.v_z,
        p_zp - o.p_atm,
        o.v_total
    );
    assert!(t_full.is_some() && o.zp_full);
    assert!(p_zp > o.p_atm, "a full ZP floats on superpressure");
    assert!((o.v_total - sim.shape().v_max()).abs() < 1e-9);
    assert!(o.v_z.abs() < 0.05, "not floating: v_z = {}", o.v_z);
    assert!(z_max - o.z < 300.0);
}

#[test]
fn helium_is_conserved_by_pump_and_vent_and_they_follow_eq3_and_eq4() {
    let p = Params::default();
    let (mut sim, mut inputs) = launch(&p);
    let m0 = sim.outputs().m_zp + sim.outputs().m_sp;
    let r = HELIUM.r_specific;
    let area = p.cd_vent * std::f64::consts::FRAC_PI_4 * p.d_vent * p.d_vent;
    let mut vent_checks = 0;
    // Free flight, then alternate hours of pumping and venting.
    run(&mut sim, 1800.0, 1.0, &inputs, |_| {});
    let schedule = [(1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, 0.5)];
    for (pump, vent) in schedule {
        inputs.pump_cmd = pump;
        inputs.vent_cmd = vent;
        let t_end = sim.time() + 3600.0;
        run(&mut sim, t_end, 2.0, &inputs, |s| {
            let o = s.outputs();
            let m = o.m_zp + o.m_sp;
            assert!((m - m0).abs() <= 1e-12 * m0, "helium {m} vs {m0} at t = {}", s.time());
            if vent > 0.0 && o.dp_sp > p.dp_vent_linear {
                let rho_sp = o.p_sp / (r * o.t_sp);
                let eq4 = vent * area * (2.0 * rho_sp * o.dp_sp).sqrt();
                assert!((o.mdot_vent - eq4).abs() <= 1e-12 * eq4, "{} vs {eq4}", o.mdot_vent);
                vent_checks += 1;
            }
            if pump > 0.0 {
                let rho_zp = if o.zp_full { o.m_zp / o.v_zp } else { o.p_atm / (r * o.t_zp) };
                // Eq. 3 up to the SP's rating, on the stall curve above it
                // (transfer::pump_flow_fraction).
                let curve =
                    aerobot_physics::transfer::pump_flow_fraction(o.dp_sp, p.dp_sp_max, p.dp_pump_shutoff);
                let eq3 = pump * rho_zp * p.v_dot_pump * curve;
                assert!((o.mdot_pump - eq3).abs() <= 1e-12 * eq3, "{} vs {eq3}", o.mdot_pump);
                assert!(o.pump_power >= 0.0 && (o.dp_sp <= 0.0 || o.pump_power > 0.0));
            }
        });
    }
    assert!(vent_checks > 20, "{vent_checks}");
    let o = sim.outputs();
    println!(
        "after 4 h of pump/vent: m_ZP = {:.5} kg, m_SP = {:.5} kg, drift {:.3e} kg, pump energy {:.1} J",
        o.m_zp,
        o.m_sp,
        o.m_zp + o.m_sp - m0,
        o.pump_energy
    );
    assert!(o.pump_energy > 0.0);
}

/// The default aerobot with films that neither absorb sunlight nor exchange infrared.
fn without_radiation() -> Params {
    Params { alpha_zp: 0.0, eps_zp: 0.0, eps_sp: 0.0, ..Params::default() }
}

/// [`without_radiation`] with the larger of natural and forced convection outside: the
/// nodes follow the air.
fn thermally_neutral() -> Params {
    Params { external_convection: ExternalConvection::Max, ..without_radiation() }
}

fn adiabatic_params() -> Params {
    Params {
        convection_scale: 0.0,
        gas_ir_emissivity: 0.0,
        rtol: 1e-9,
        // Helium cools faster than the air as it climbs adiabatically: a larger free lift
        // keeps it climbing long enough.
        free_lift0: 3.0,
        ..without_radiation()
    }
}

#[test]
fn without_heat_transfer_the_zp_gas_follows_its_adiabat() {
    let p = adiabatic_params();
    let (mut sim, inputs) = launch(&p);
    let (t0, p0, tsp0) = (sim.outputs().t_zp, sim.outputs().p_atm, sim.outputs().t_sp);
    let k = HELIUM.gamma();
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    run(&mut sim, 1500.0, 5.0, &inputs, |s| {
        let o = s.outputs();
        if o.zp_full {
            return;
        }
        let expect = t0 * (o.p_atm / p0).powf((k - 1.0) / k);
        worst = worst.max(((o.t_zp - expect) / expect).abs());
        // The rigid SP, with no heat and no gas transfer, keeps its temperature.
        assert!((o.t_sp - tsp0).abs() < 1e-9 * tsp0);
        checked += 1;
    });
    println!("adiabat: worst relative error {worst:.2e} over {checked} points");
    assert!(checked > 20);
    assert!(sim.outputs().z > 1700.0, "the balloon did not climb: {}", sim.outputs().z);
    assert!(worst < 1e-7, "worst relative deviation from the adiabat {worst:e}");
}

#[test]
fn without_radiation_every_node_relaxes_to_the_air_temperature() {
    let p = Params { gas_ir_emissivity: 0.0, ..thermally_neutral() };
    let (mut sim, inputs) = launch(&p);
    let mut max_dev: f64 = 0.0;
    let dev = |o: &Outputs| {
        [o.t1, o.t2, o.t3, o.t4, o.t_zp, o.t_sp].iter().map(|t| (t - o.t_atm).abs()).fold(0.0, f64::max)
    };
    run(&mut sim, 3.0 * 3600.0, 10.0, &inputs, |s| max_dev = max_dev.max(dev(s.outputs())));
    let o = sim.outputs();
    println!("relaxation: max deviation during the climb {max_dev:.3} K, at 3 h {:.2e} K", dev(o));
    assert!(max_dev > 0.3, "the climb should have moved the gas off the air temperature");
    assert!(dev(o) < 0.05, "{o:?}");
}

#[test]
fn free_lift_release_accelerates_at_f_over_total_plus_virtual_mass() {
    let p = Params::default();
    let (sim, _) = launch(&p);
    let e = sim.evaluation().unwrap();
    let o = sim.outputs();
    let g = EARTH.gravity(p.z0);
    assert!((e.g - g).abs() < 1e-15);
    let f = p.free_lift0 * g;
    let m_virtual = p.cm * o.rho_atm * o.v_total;
    let a = f / (e.m_total + m_virtual);
    let a_model = e.dy[1];
    println!("first-instant acceleration {a_model:.6} m/s2 (F/(m+m_v) = {a:.6})");
    assert!((a_model - a).abs() <= 1e-12 * a, "{a_model} vs {a}");
    assert!((o.free_lift - p.free_lift0).abs() < 1e-12);
}

#[test]
fn steady_ascent_rate_matches_the_drag_balance_on_the_current_top_area() {
    // Thermally neutral (no radiation, strong convection): the free lift stays nearly
    // constant and the ascent is quasi-steady.
    let p = Params { convection_scale: 20.0, ..thermally_neutral() };
    let (mut sim, inputs) = launch(&p);
    let mut checked = 0;
    run(&mut sim, 400.0, 1.0, &inputs, |s| {
        let o = s.outputs();
        // Quasi-steady climb: after the release transient, before the ZP fills (near full
        // the free lift drops as the top area and volume stop growing).
        if s.time() < 60.0 || o.v_total > 0.97 * s.shape().v_max() {
            return;
        }
        let g = EARTH.gravity(o.z);
        let f_net = o.free_lift * g;
        let w = (2.0 * f_net / (o.rho_atm * p.cd_top * o.a_top)).sqrt();
        assert!((o.v_z - w).abs() < 0.02 * w, "t = {}: v_z = {}, drag balance {w}", s.time(), o.v_z);
        // The drag is what balances the net static force (the free lift falls slowly as the
        // rigid SP loses buoyancy with altitude, and the speed lags it by a few seconds).
        assert!(
            (o.f_drag_z + f_net).abs() < 0.04 * f_net,
            "t = {}: F_drag_z = {}, F_net = {f_net}",
            s.time(),
            o.f_drag_z
        );
        checked += 1;
    });
    assert!(checked > 100);
}

/// A flight through the ZP-full event (free lift 2 kg).
fn flight(rtol: f64, dt: f64, t_end: f64) -> Outputs {
    let p = Params { rtol, free_lift0: 2.0, ..Params::default() };
    let (mut sim, inputs) = launch(&p);
    run(&mut sim, t_end, dt, &inputs, |_| {});
    *sim.outputs()
}

#[test]
fn results_converge_as_the_tolerance_tightens() {
    let t_end = 2400.0;
    let reference = flight(1e-10, 30.0, t_end);
    let mut errors = vec![];
    for rtol in [1e-4, 1e-6, 1e-8] {
        let o = flight(rtol, 30.0, t_end);
        errors.push(((o.z - reference.z).abs(), (o.t_zp - reference.t_zp).abs()));
    }
    println!("convergence (|dz| m, |dT_ZP| K) for rtol 1e-4, 1e-6, 1e-8: {errors:?}");
    for k in 0..2 {
        assert!(errors[k + 1].0 < errors[k].0 && errors[k + 1].1 < errors[k].1, "{errors:?}");
    }
    assert!(errors[2].0 < 1e-3 && errors[2].1 < 1e-3, "{errors:?}");
}

#[test]
fn the_communication_step_does_not_change_the_result() {
    let t_end = 3600.0;
    let one = flight(1e-7, t_end, t_end);
    for dt in [1.0, 7.0, 60.0] {
        let o = flight(1e-7, dt, t_end);
        println!("dt = {dt}: dz = {:.2e} m, dT_ZP = {:.2e} K", o.z - one.z, o.t_zp - one.t_zp);
        assert!((o.z - one.z).abs() < 1e-2, "dt = {dt}: z {} vs {}", o.z, one.z);
        assert!((o.t_zp - one.t_zp).abs() < 5e-3);
        assert!((o.m_sp - one.m_sp).abs() < 1e-9);
        assert_eq!(o.zp_full, one.zp_full);
    }
}

#[test]
fn a_clone_continues_bit_identically() {
    let p = Params::default();
    let (mut a, inputs) = launch(&p);
    run(&mut a, 300.0, 1.0, &inputs, |_| {});
    let mut b = a.clone();
    run(&mut a, 900.0, 1.0, &inputs, |_| {});
    run(&mut b, 900.0, 1.0, &inputs, |_| {});
    assert_eq!(a.outputs(), b.outputs());
}

#[test]
fn too_much_free_lift_is_a_clear_error() {
    let p = Params { free_lift0: 30.0, ..Params::default() };
    match Simulation::new(&p, &Inputs::default(), 0.0) {
        Err(e @ ModelError::FreeLiftTooLarge { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("free_lift0 = 30 kg") && msg.contains("envelope holds only"), "{msg}");
        }
        other => panic!("expected FreeLiftTooLarge, got {other:?}"),
    }
    let p = Params { free_lift0: -100.0, ..Params::default() };
    assert!(matches!(Simulation::new(&p, &Inputs::default(), 0.0), Err(ModelError::FreeLiftTooSmall { .. })));
}

#[test]
fn bad_parameters_and_inputs_are_named() {
    // Single-parameter ranges are the variable table's (tested in aerobot-variables); the
    // model checks the rules between parameters and what its pieces cannot evaluate.
    let p = Params { z0: 1000.0, ..Params::default() };
    let e = Simulation::new(&p, &Inputs::default(), 0.0).unwrap_err();
    assert!(e.to_string().contains("z0 = 1000"), "{e}");
    assert!(e.to_string().contains("z_ground"), "{e}");
    let p = Params { r_sp: f64::NAN, ..Params::default() };
    let e = Simulation::new(&p, &Inputs::default(), 0.0).unwrap_err();
    assert!(e.to_string().contains("r_sp = NaN"), "{e}");

    let mut sim = Simulation::new(&Params::default(), &Inputs::default(), 0.0).unwrap();
    let before = *sim.outputs();
    let bad = Inputs { sun_zenith: f64::NAN, ..Inputs::default() };
    let e = sim.do_step(1.0, &bad).unwrap_err();
    assert!(e.to_string().contains("sun_zenith = NaN"), "{e}");
    assert_eq!(sim.time(), 0.0);
    assert_eq!(sim.outputs(), &before);
    assert!(matches!(sim.do_step(0.0, &Inputs::default()), Err(StepError::InvalidTime { .. })));
    // Out-of-range commands are clamped and reported.
    let r = sim.do_step(1.0, &Inputs { vent_cmd: 1.7, ..Inputs::default() }).unwrap();
    assert_eq!(r.warnings.vent_cmd, Some(1.7));
    assert_eq!(sim.inputs().vent_cmd, 1.0);
    assert!(r.to_string().contains("vent_cmd = 1.7"));
}

#[test]
fn a_heavy_balloon_rests_on_the_ground_and_lifts_off_when_vented() {
    // A balloon trimmed heavy at the launch site stays on the ground (no radiation: the
    // free lift stays what it was trimmed to). Its SP holds 6 kPa, enough helium for the
    // vent to lift it off.
    let p = Params { free_lift0: -0.2, dp_sp0: 6000.0, ..without_radiation() };
    let night = Inputs { e_solar_direct: 0.0, e_solar_up: 0.0, ..Inputs::default() };
    let mut sim = Simulation::new(&p, &night, 0.0).unwrap();
    run(&mut sim, 600.0, 1.0, &night, |s| {
        let o = s.outputs();
        assert!(o.z >= p.site.z_ground);
    });
    assert!(sim.outputs().on_ground);
    assert_eq!(sim.outputs().z, p.site.z_ground);
    assert_eq!(sim.outputs().v_z, 0.0);
    assert!(sim.outputs().free_lift < 0.0);
    // Venting SP helium into the ZP adds displaced volume: the balloon lifts off.
    let vent = Inputs { vent_cmd: 1.0, ..night };
    let mut lift_off = None;
    run(&mut sim, 4200.0, 1.0, &vent, |s| {
        if !s.outputs().on_ground && lift_off.is_none() {
            lift_off = Some(s.time());
        }
    });
    println!("lift-off at {lift_off:?} s, z = {:.1} m", sim.outputs().z);
    assert!(lift_off.is_some());
    assert!(sim.outputs().z > p.site.z_ground + 10.0);
}

#[test]
fn a_serialized_state_restores_bit_identically() {
    let p = Params::default();
    let (mut a, inputs) = launch(&p);
    run(&mut a, 450.0, 1.5, &inputs, |_| {});
    let bytes = postcard::to_stdvec(&a).unwrap();
    let mut b: Simulation = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(a.outputs(), b.outputs());
    assert_eq!(a.time().to_bits(), b.time().to_bits());
    let pump = Inputs { pump_cmd: 1.0, ..inputs };
    // The table is not in the bytes (it is rebuilt from the saved design and range, or
    // re-shared): the state is a few kB whatever the table's size.
    let table_bytes = postcard::to_stdvec(a.shape()).unwrap().len();
    assert!(bytes.len() < 8_000, "{} bytes (table alone: {table_bytes})", bytes.len());
    assert!(table_bytes > 10 * bytes.len(), "{table_bytes} vs {}", bytes.len());
    // The same state with the table re-shared instead of rebuilt.
    let saved: SavedSimulation = postcard::from_bytes(&bytes).unwrap();
    assert!(saved.fits(a.shape()));
    let mut c = saved.restore(Some(a.shared_shape())).unwrap();
    assert!(std::sync::Arc::ptr_eq(c.shared_shape(), a.shared_shape()));
    // A clone shares the table too.
    assert!(std::sync::Arc::ptr_eq(a.clone().shared_shape(), a.shared_shape()));
    run(&mut a, 1200.0, 1.5, &pump, |_| {});
    run(&mut b, 1200.0, 1.5, &pump, |_| {});
    run(&mut c, 1200.0, 1.5, &pump, |_| {});
    assert_eq!(a.outputs(), b.outputs());
    assert_eq!(a.outputs(), c.outputs());
    assert_eq!(a.state().map(f64::to_bits), b.state().map(f64::to_bits));
    assert_eq!(a.state().map(f64::to_bits), c.state().map(f64::to_bits));
    // Corrupt bytes are an error, not a crash.
    assert!(postcard::from_bytes::<Simulation>(&bytes[..bytes.len() / 2]).is_err());
    // Regression (fuzz/deserialize_state, 220 executions/s): a state whose saved shape
    // range was altered (one bit of rho_diff) rebuilt the table it named, seconds of work
    // per state. It no longer matches its seal and is refused before any table work.
    let needle = a.shape().range().rho_diff[0].to_le_bytes();
    let at = bytes.windows(8).position(|w| w == needle).expect("the range is in the state");
    let mut altered = bytes.clone();
    altered[at] ^= 1;
    let saved: SavedSimulation = postcard::from_bytes(&altered).unwrap();
    // No table work: the refusal allocates its message only, a table build its grids.
    let (restored, allocations) = testkit::count_allocations(|| saved.restore(None).map(|_| ()));
    let e = restored.unwrap_err().to_string();
    assert!(e.contains("seal"), "{e}");
    assert!(allocations < 10, "{allocations} allocations in the refused restore");
}

#[test]
fn a_vented_sp_goes_slack_when_the_aerobot_sinks_and_is_taut_again_when_it_climbs() {
    // Vent the SP to zero gauge pressure, then let the night cool the balloon: it sinks,
    // the ambient pressure rises above the SP's, and the SP goes slack instead of holding a
    // negative gauge pressure.
    let p = Params::default();
    let day = Inputs { vent_cmd: 1.0, ..Inputs::default() };
    let mut sim = Simulation::new(&p, &day, 0.0).unwrap();
    let m0 = sim.outputs().m_zp + sim.outputs().m_sp;
    run(&mut sim, 1200.0, 1.0, &day, |_| {});
    // The climb keeps raising the gauge pressure while the vent lets it down.
    assert!(sim.outputs().dp_sp < 200.0, "vented: dP_SP = {}", sim.outputs().dp_sp);
    let night = Inputs { e_solar_direct: 0.0, e_solar_up: 0.0, e_ir_up: 400.0, e_ir_down: 300.0, ..day };
    let mut slack_at = None;
    let v_sphere = 4.0 / 3.0 * std::f64::consts::PI * p.r_sp.powi(3);
    for k in 1..=3600 {
        let t = 1200.0 + k as f64;
        let r = sim.do_step(t, &night).unwrap();
        let o = sim.outputs();
        assert!(o.dp_sp >= 0.0, "negative gauge pressure {} at t = {t}", o.dp_sp);
        if o.sp_slack {
            assert_eq!(o.dp_sp, 0.0);
            assert!(o.v_total - o.v_zp < v_sphere);
            assert_eq!(o.mdot_vent, 0.0);
            if slack_at.is_none() {
                slack_at = Some(t);
                assert!(r.sp_went_slack.is_some() && r.to_string().contains("SP went slack"), "{r}");
            }
        }
        assert!((o.m_zp + o.m_sp - m0).abs() < 1e-12 * m0);
    }
    let o = *sim.outputs();
    println!(
        "SP slack at {slack_at:?} s; at {} s: z = {:.1} m, V_SP = {:.4} m3",
        sim.time(),
        o.z,
        o.v_total - o.v_zp
    );
    assert!(slack_at.is_some(), "the SP never went slack: {o:?}");
    // Morning again, vent closed: the aerobot warms, climbs, and the SP is taut again.
    let morning = Inputs { vent_cmd: 0.0, ..Inputs::default() };
    let mut taut_at = None;
    run(&mut sim, 4800.0 + 3600.0, 1.0, &morning, |s| {
        if !s.outputs().sp_slack && taut_at.is_none() {
            taut_at = Some(s.time());
        }
    });
    println!("SP taut again at {taut_at:?} s, z = {:.1} m", sim.outputs().z);
    assert!(taut_at.is_some());
    assert!(sim.outputs().dp_sp > 0.0);
}

#[test]
fn the_external_atmosphere_mode_follows_the_same_flight_as_the_built_in_one() {
    // Feed the external inputs from the standard atmosphere (no offset, hydrostatic) at the
    // aerobot's altitude at every communication point.
    use aerobot_physics::atmosphere::us1976;
    // Nodes at the air's temperature: the equilibrium launch solves on the shape table's
    // node areas, and the external mode has no design range, so its table (the run's own
    // range) interpolates differently in the last digits.
    let builtin = Params {
        site: aerobot_physics::Site { t_offset: 0.0, ..Params::default().site },
        thermal_init: ThermalInit::Air,
        ..Params::default()
    };
    let external = Params { external_atmosphere: true, ..builtin.clone() };
    let feed = |z: f64| {
        let a = us1976(z).unwrap();
        Inputs { p_atm_in: a.p, t_atm_in: a.t, lapse_rate_in: a.dtdz, ..Inputs::default() }
    };
    let mut a = Simulation::new(&builtin, &Inputs::default(), 0.0).unwrap();
    let mut b = Simulation::new(&external, &feed(external.z0), 0.0).unwrap();
    assert!((a.outputs().m_zp - b.outputs().m_zp).abs() < 1e-9 * a.outputs().m_zp);
    for k in 1..=1800 {
        let t = k as f64;
        a.do_step(t, &Inputs::default()).unwrap();
        let inputs = feed(b.outputs().z);
        b.do_step(t, &inputs).unwrap();
    }
    let (oa, ob) = (a.outputs(), b.outputs());
    println!(
        "external vs built-in after 30 min: dz = {:.3e} m, dT_ZP = {:.3e} K",
        ob.z - oa.z,
        ob.t_zp - oa.t_zp
    );
    assert!((ob.z - oa.z).abs() < 0.05, "{} vs {}", ob.z, oa.z);
    assert!((ob.t_zp - oa.t_zp).abs() < 1e-3);
    assert!((ob.p_atm - oa.p_atm).abs() < 1.0);
}

#[test]
fn a_venus_flight_drifts_around_the_planet_on_the_sphere() {
    let (params, inputs) = crate::preset("venus");
    // A 60 m/s east wind (the Venus superrotation at cloud level).
    let inputs = Inputs { wind_east: 60.0, ..inputs };
    let mut sim = Simulation::new(&params, &inputs, 0.0).unwrap();
    let radius = aerobot_physics::atmosphere::VENUS.radius;
    let lat0 = params.lat0.to_radians();
    let mut unwrapped = params.site.lon0;
    let mut prev = params.site.lon0;
    let days = 9.0;
    run(&mut sim, days * 86400.0, 600.0, &inputs, |s| {
        let o = s.outputs();
        assert!(o.lon > -180.0 && o.lon <= 180.0, "lon {}", o.lon);
        let mut d = o.lon - prev;
        if d < -180.0 {
            d += 360.0;
        }
        unwrapped += d;
        prev = o.lon;
    });
    let o = sim.outputs();
    // Drifting with the wind after the first minutes: dlon/dt = u / ((R + z) cos lat).
    let expect = (60.0 * days * 86400.0 / ((radius + o.z) * lat0.cos())).to_degrees();
    println!(
        "Venus: {:.3} circumnavigations in {days} days at z = {:.0} m (expected {:.3}), lat {:.4} deg, v_east {:.3} m/s",
        (unwrapped - params.site.lon0) / 360.0,
        o.z,
        expect / 360.0,
        o.lat,
        o.v_east
    );
    assert!((o.v_east - 60.0).abs() < 1e-3);
    assert!((o.lat - params.lat0).abs() < 1e-9);
    assert!(unwrapped - params.site.lon0 > 360.0, "did not circle the planet");
    // The altitude changes a little: compare with the mean radius through the flight.
    assert!(((unwrapped - params.site.lon0) - expect).abs() < 0.01 * expect);
}
