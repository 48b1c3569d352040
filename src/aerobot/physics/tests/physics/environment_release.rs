//! An airborne release in the built-in environment (docs/model.md, "Initialization"): the
//! aerobot starts moving with the wind, its nodes steady in the air it moves with.
//!
//! `cargo test --release -p aerobot-physics --test physics environment_release -- --nocapture` prints the
//! numbers.

use std::sync::Arc;

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{EnvironmentModel, Params};
use environment_physics::Environment;

/// The Venus aerobot released neutral at 55 km at local noon: its node temperatures start
/// steady, it moves with the zonal wind, and it stays near its release height (released at
/// rest over the ground it would meet the whole super-rotation on its film).
#[test]
fn a_venus_noon_release_starts_steady_and_moving_with_the_wind() {
    let (p, inputs) = crate::preset("venus");
    let p = Params {
        site: aerobot_physics::Site { local_solar_time0: 12.0, ..p.site.clone() },
        z0: 55_000.0,
        free_lift0: 0.0,
        ..p
    };
    let env: Arc<dyn EnvironmentModel> = Arc::new(Environment::new(&p.site).unwrap());
    let mut sim = Simulation::with_environment(&p, &inputs, 0.0, Some(Arc::clone(&env))).unwrap();
    let e = sim.evaluation().unwrap();
    let rates: Vec<f64> = e.dy[6..12].to_vec();
    let o = *sim.outputs();
    println!(
        "noon release: T_ZP - T_atm {:.2} K, v_east {:.2} m/s, wind {:.2} m/s, rates {rates:?}",
        o.t_zp - o.t_atm,
        o.v_east,
        e.inputs.wind_east
    );
    assert!(rates.iter().all(|r| r.abs() < 2e-3), "node rates {rates:?} K/s");
    assert_eq!(o.v_east, e.inputs.wind_east);
    assert!(o.v_east < -30.0, "v_east {}", o.v_east);
    let (mut lo, mut hi) = (o.z, o.z);
    for k in 1..=40 * 6 {
        sim.do_step(k as f64 * 10.0, &inputs).unwrap();
        lo = lo.min(sim.outputs().z);
        hi = hi.max(sim.outputs().z);
    }
    println!("first 40 min: z {lo:.1}-{hi:.1} m");
    assert!(lo > 55_000.0 - 150.0 && hi < 55_000.0 + 150.0, "z {lo}-{hi} m");
}
