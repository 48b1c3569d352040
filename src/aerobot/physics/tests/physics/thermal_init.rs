//! The launch state (docs/model.md, section 6): with `thermal_init = equilibrium` the six
//! node temperature rates are zero at t = 0, with the sun up and at night; the free lift at
//! t = 0 is `free_lift0` in both modes; an environment without a steady state is refused
//! with a message naming it.

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params, ThermalInit};

const NODES: [&str; 6] = ["T1", "T2", "T3", "T4", "T_ZP", "T_SP"];

/// A clear desert night: no sun, a sky much colder than the ground.
fn night() -> Inputs {
    Inputs {
        e_solar_direct: 0.0,
        e_solar_up: 0.0,
        sun_zenith: 2.0,
        e_ir_up: 420.0,
        e_ir_down: 300.0,
        ..Inputs::default()
    }
}

fn rates(sim: &Simulation) -> [f64; 6] {
    let dy = sim.evaluation().expect("the launch state evaluates").dy;
    std::array::from_fn(|k| dy[6 + k])
}

#[test]
fn equilibrium_rates_are_zero_with_the_sun_up_and_at_night() {
    for (name, inputs) in [("sun up", Inputs::default()), ("night", night())] {
        let p = Params { thermal_init: ThermalInit::Equilibrium, ..Params::nevada() };
        let sim = Simulation::new(&p, &inputs, 0.0).unwrap();
        let r = rates(&sim);
        for (k, node) in NODES.iter().enumerate() {
            assert!(r[k].abs() < 1e-8, "{name}: d{node}/dt = {:e} K/s at t = 0", r[k]);
        }
        // The launch state is not the air's: the films and gas have left it.
        let o = sim.outputs();
        assert!((o.t4 - o.t_atm).abs() > 0.5, "{name}: T4 {} vs air {}", o.t4, o.t_atm);
        // With the nodes at the air temperature the same environment moves them.
        let air = Params { thermal_init: ThermalInit::Air, ..p };
        let r_air = rates(&Simulation::new(&air, &inputs, 0.0).unwrap());
        assert!(r_air.iter().any(|x| x.abs() > 1e-3), "{name}: air start rates {r_air:?}");
    }
}

#[test]
fn night_launch_state_is_colder_than_the_air_and_the_day_one_warmer() {
    let p = Params::nevada();
    let n = *Simulation::new(&p, &night(), 0.0).unwrap().outputs();
    assert!(n.t_zp < n.t_atm - 2.0, "night gas {} K, air {} K", n.t_zp, n.t_atm);
    let d = *Simulation::new(&p, &Inputs::default(), 0.0).unwrap().outputs();
    assert!(d.t_zp > n.t_zp + 2.0, "day gas {} K, night gas {} K", d.t_zp, n.t_zp);
}

#[test]
fn free_lift_at_t0_is_free_lift0_in_both_modes() {
    for mode in [ThermalInit::Equilibrium, ThermalInit::Air] {
        for (name, inputs) in [("sun up", Inputs::default()), ("night", night())] {
            for free_lift0 in [0.1, 0.42, 1.5] {
                let p = Params { thermal_init: mode, free_lift0, ..Params::nevada() };
                let o = *Simulation::new(&p, &inputs, 0.0).unwrap().outputs();
                assert!(
                    (o.free_lift - free_lift0).abs() < 1e-9,
                    "{mode:?}, {name}: free lift {} kg, free_lift0 {free_lift0}",
                    o.free_lift
                );
                // Positive free lift: the aerobot is not held on the ground.
                assert!(!o.on_ground, "{mode:?}, {name}");
            }
        }
    }
}

#[test]
fn venus_deployment_is_in_equilibrium() {
    let (p, i) = crate::preset("venus");
    let sim = Simulation::new(&p, &i, 0.0).unwrap();
    let r = rates(&sim);
    assert!(r.iter().all(|x| x.abs() < 1e-8), "{r:?}");
    assert!((sim.outputs().free_lift - p.free_lift0).abs() < 1e-6);
}

#[test]
fn an_environment_without_a_steady_state_is_refused_by_name() {
    // A beam no sky gives: the gas would settle far above the air.
    let inputs = Inputs { e_solar_direct: 2.0e5, sun_zenith: 0.3, ..Inputs::default() };
    let err = Simulation::new(&Params::nevada(), &inputs, 0.0).unwrap_err().to_string();
    assert!(err.contains("thermal_init") && err.contains("E_solar_direct = 200000.0"), "{err}");
    // The air start still works there.
    let air = Params { thermal_init: ThermalInit::Air, ..Params::nevada() };
    assert!(Simulation::new(&air, &inputs, 0.0).is_ok());
}

/// Releases far from the design altitude, in thin air and the held default inputs: a light
/// Nevada envelope with about 48 m3 of ZP gas at 9.4 and 10.8 km, and the Venus preset at
/// 61 and 62 km. Their gases settle 30-40 K above the air, and the launch solve finds that
/// steady state.
#[test]
fn low_density_releases_start_in_their_steady_state() {
    let inputs_at = |z0: f64, base: Params| Params {
        site: aerobot_physics::Site { z_ground: 0.0, ..base.site.clone() },
        z0,
        free_lift0: 0.0,
        environment: aerobot_physics::EnvironmentSource::Inputs,
        ..base
    };
    let light = |z0: f64| {
        let p = Params {
            areal_density_zp: 0.05,
            areal_density_sp: 0.10,
            m_fittings: 0.0,
            ..inputs_at(z0, Params::nevada())
        };
        // The ZP volume of the air start's fill is linear in the payload: a secant.
        let v_zp = |m_payload: f64| {
            let q = Params { m_payload, thermal_init: ThermalInit::Air, ..p.clone() };
            Simulation::new(&q, &Inputs::default(), 0.0).unwrap().outputs().v_zp
        };
        let (a, b) = (10.0, 12.0);
        let (va, vb) = (v_zp(a), v_zp(b));
        Params { m_payload: a + (48.0 - va) * (b - a) / (vb - va), ..p }
    };
    let (venus, venus_inputs) = crate::preset("venus");
    let cases = [
        (light(9_400.0), Inputs::default()),
        (light(10_800.0), Inputs::default()),
        (inputs_at(61_000.0, venus.clone()), venus_inputs),
        (inputs_at(62_000.0, venus), venus_inputs),
    ];
    for (p, inputs) in cases {
        let sim = Simulation::new(&p, &inputs, 0.0);
        let sim = sim.unwrap_or_else(|e| panic!("z0 {}, payload {:.2} kg: {e}", p.z0, p.m_payload));
        let o = sim.outputs();
        println!(
            "z0 {} m: payload {:.2} kg, V_ZP {:.1} m3, T_ZP - T_atm {:.2} K",
            p.z0,
            p.m_payload,
            o.v_zp,
            o.t_zp - o.t_atm
        );
        let r = rates(&sim);
        assert!(r.iter().all(|x| x.abs() < 1e-8), "z0 {}: {r:?}", p.z0);
        assert!((o.free_lift - p.free_lift0).abs() < 1e-6, "z0 {}: free lift {}", p.z0, o.free_lift);
    }
}
