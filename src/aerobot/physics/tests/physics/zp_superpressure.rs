//! ZP superpressure (docs/model.md, "ZP superpressure"): `dP_ZP` is zero while the
//! ZP is slack and the gas law's excess over the atmosphere when it is full; a vent from the
//! SP into a full ZP raises it, and `zp_overpressure` is raised (and reported once) when it
//! passes `dP_ZP_max`.

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{Inputs, Params};

/// Steps `sim` to `t_end` in 1 s steps; returns how many steps began a ZP overpressure.
fn run(sim: &mut Simulation, t_end: f64, inputs: &Inputs) -> usize {
    let mut began = 0;
    while sim.time() < t_end {
        let r = sim.do_step(sim.time() + 1.0, inputs).unwrap_or_else(|e| panic!("t = {}: {e}", sim.time()));
        let o = sim.outputs();
        assert_eq!(o.dp_sp_atm, o.p_sp - o.p_atm);
        assert!((o.dp_sp_atm - (o.dp_sp + o.dp_zp)).abs() < 1e-6 * o.p_atm);
        if !o.zp_full {
            assert_eq!(o.dp_zp, 0.0, "a slack ZP is at zero pressure");
        }
        assert_eq!(o.zp_overpressure, o.dp_zp > sim.params().dp_zp_max);
        if r.zp_overpressure_began {
            assert!(r.to_string().contains("ZP superpressure above dP_ZP_max"), "{r}");
            began += 1;
        }
    }
    began
}

#[test]
fn a_vent_into_a_full_zp_raises_dp_zp_past_its_rating() {
    let night = Inputs { e_solar_direct: 0.0, e_solar_up: 0.0, ..Inputs::default() };
    let p = Params { free_lift0: 2.0, ..Params::default() };
    // where the full ZP floats after an hour, with the rating out of reach
    let mut probe = Simulation::new(&Params { dp_zp_max: 1e9, ..p.clone() }, &night, 0.0).unwrap();
    assert_eq!(probe.outputs().dp_zp, 0.0);
    assert_eq!(run(&mut probe, 3600.0, &night), 0);
    let floating = *probe.outputs();
    assert!(floating.zp_full && floating.dp_zp > 0.0, "{floating:?}");

    // the same flight rated 5 % above that: the vent pushes the ZP past it
    let rating = 1.05 * floating.dp_zp;
    let mut sim = Simulation::new(&Params { dp_zp_max: rating, ..p }, &night, 0.0).unwrap();
    let began_before = run(&mut sim, 3600.0, &night);
    assert_eq!(sim.outputs().dp_zp, floating.dp_zp, "the rating does not change the flight");
    assert!(!sim.outputs().zp_overpressure);
    let vent = Inputs { vent_cmd: 1.0, ..night };
    let began = run(&mut sim, 5400.0, &vent);
    let o = sim.outputs();
    println!(
        "full ZP: dP_ZP {:.1} Pa before the vent, {:.1} Pa after 30 min of venting (dP_SP {:.1} -> {:.1} Pa, \
         dP_SP_atm {:.1} Pa), rating {rating:.1} Pa, overpressure began {began} times",
        floating.dp_zp, o.dp_zp, floating.dp_sp, o.dp_sp, o.dp_sp_atm
    );
    assert!(o.dp_zp > rating && o.zp_overpressure, "dP_ZP {} vs rating {rating}", o.dp_zp);
    assert!(began_before <= 1 && began == 1, "reported {began_before} + {began} times");
}
