//! The outside convection the FMU reports (h_ext, Ra_ext, Re_ext) against Churchill's
//! full-range sphere law (docs/model.md, "Convection, Eq. 25").

use aerobot_physics::atmosphere::{EARTH, VENUS};
use aerobot_physics::heat::{nusselt_churchill, nusselt_natural};
use aerobot_physics::simulation::Simulation;
use aerobot_physics::{EnvironmentSource, ExternalConvection, Inputs, Params};

/// `h_ext` over Churchill's natural convection for the `Ra_ext` it reports (`Nu k / l`
/// with the air's Pr and k at T_atm and the evaluation's outer length), and the same for
/// the paper's laminar law.
fn ratios(sim: &Simulation, air: &aerobot_physics::gas::Gas) -> (f64, f64) {
    let o = sim.outputs();
    let l = sim.evaluation().unwrap().shape.l_outer;
    let k = air.conductivity(o.t_atm);
    let churchill = nusselt_churchill(o.ra_ext, air.prandtl(o.t_atm)) * k / l;
    let paper = nusselt_natural(o.ra_ext) * k / l;
    (o.h_ext / churchill, o.h_ext / paper)
}

#[test]
fn in_calm_air_the_outside_film_is_churchills_natural_convection() {
    // Resting on the pad (negative free lift) in still air under a high sun: no relative
    // air speed, the top film warmed a few kelvin above the air.
    let p = Params {
        environment: EnvironmentSource::Inputs,
        free_lift0: -0.5,
        external_convection: ExternalConvection::Max,
        ..Params::nevada()
    };
    let inputs = Inputs {
        wind_east: 0.0,
        wind_north: 0.0,
        wind_up: 0.0,
        e_solar_direct: 1000.0,
        sun_zenith: 0.3,
        ..Inputs::default()
    };
    let mut sim = Simulation::new(&p, &inputs, 0.0).unwrap();
    for k in 1..=60 {
        sim.do_step(20.0 * k as f64, &inputs).unwrap();
    }
    let o = *sim.outputs();
    assert!(o.on_ground);
    assert_eq!(o.re_ext, 0.0);
    assert!(o.ra_ext > 1e9, "Ra_ext {} is not balloon scale", o.ra_ext);
    let (to_churchill, to_paper) = ratios(&sim, &EARTH.gas);
    println!(
        "calm pad: T4 - T_atm = {:.2} K, Ra_ext = {:.3e}, h_ext = {:.3} W/(m2 K), \
         h_ext / Churchill = {to_churchill:.4}, h_ext / paper law = {to_paper:.3}",
        o.t4 - o.t_atm,
        o.ra_ext,
        o.h_ext
    );
    assert!((0.9..1.01).contains(&to_churchill), "{to_churchill}");
    // Above the paper's laminar law at this Ra.
    assert!(to_paper > 1.1, "{to_paper}");
    // convection_scale multiplies the reported coefficient.
    let scaled = Params { convection_scale: 2.0, ..p };
    let mut sim2 = Simulation::new(&scaled, &inputs, 0.0).unwrap();
    sim2.do_step(1.0, &inputs).unwrap();
    let (r2, _) = ratios(&sim2, &EARTH.gas);
    assert!((r2 / 2.0 - 1.0).abs() < 0.01, "{r2}");
}

#[test]
fn forced_convection_reports_its_reynolds_number_and_the_paper_coefficient() {
    // The default flight's climb: the relative air speed is the climb rate.
    let p = Params { external_convection: ExternalConvection::Forced, ..Params::nevada() };
    let inputs = Inputs::default();
    let mut sim = Simulation::new(&p, &inputs, 0.0).unwrap();
    sim.do_step(300.0, &inputs).unwrap();
    let o = *sim.outputs();
    let e = sim.evaluation().unwrap();
    let air = EARTH.gas;
    let (mu, k) = air.transport_at(o.t_atm);
    let l = e.shape.l_outer;
    let v = [o.v_east - e.inputs.wind_east, o.v_north - e.inputs.wind_north, o.v_z - e.inputs.wind_up];
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let re = o.rho_atm * speed * l / mu;
    assert!(o.re_ext > 1e4, "Re_ext {}", o.re_ext);
    assert!((o.re_ext - re).abs() < 1e-9 * re, "{} vs {re}", o.re_ext);
    // Below the laminar-turbulent switch: 0.37 Re^0.6 k / l (within the 1e3 floor's effect).
    assert!(o.re_ext < 5e5);
    let paper = 0.37 * re.powf(0.6) * k / l;
    assert!((o.h_ext / paper - 1.0).abs() < 0.01, "{} vs {paper}", o.h_ext);
}

#[test]
fn venus_float_reports_a_balloon_scale_rayleigh_number() {
    // The Venus preset with its environment from its inputs (held sun and fluxes).
    let (p, inputs) = crate::preset("venus");
    let p = Params { environment: EnvironmentSource::Inputs, ..p };
    let mut sim = Simulation::new(&p, &inputs, 0.0).unwrap();
    sim.do_step(600.0, &inputs).unwrap();
    let o = *sim.outputs();
    assert!(o.h_ext.is_finite() && o.h_ext > 0.0);
    assert!(o.ra_ext >= 0.0 && o.re_ext >= 0.0);
    let (to_churchill, to_paper) = ratios(&sim, &VENUS.gas);
    println!(
        "Venus at 600 s: z = {:.0} m, T4 - T_atm = {:.2} K, Ra_ext = {:.3e}, Re_ext = {:.3e}, \
         h_ext = {:.3} W/(m2 K), h_ext / Churchill = {to_churchill:.3}, / paper law = {to_paper:.3}",
        o.z,
        o.t4 - o.t_atm,
        o.ra_ext,
        o.re_ext,
        o.h_ext
    );
    // The max: never below the natural part.
    assert!(to_churchill >= 0.999, "{to_churchill}");
}
