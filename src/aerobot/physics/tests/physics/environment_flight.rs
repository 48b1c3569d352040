//! The aerobot model flown through this environment (public API only). Nevada: the
//! environment evaluated inside the model's right-hand side (the FMU's built-in
//! environment). Venus: evaluated at every communication step from the aerobot's own
//! position and the time and held over the step (the coupling an FMU master with a
//! one-step delay makes).
//!
//! Run with `cargo test --release -p aerobot-physics --test physics environment_flight -- --nocapture` to
//! see the numbers docs/environment.md quotes.

use std::sync::Arc;

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{EnvironmentModel, ExternalConvection, Inputs, Params};
use environment_physics::{Environment, Params as EnvParams};

/// What a flight did.
#[derive(Debug)]
struct Flight {
    z_max: f64,
    t_z_max: f64,
    /// Altitude band (max - min) after the first two hours [m].
    band_after_2h: f64,
    /// Altitude change over the last 30 min [m] (max - min).
    drift_last_30min: f64,
    dp_sp_max: f64,
    z_end: f64,
    /// First time the aerobot is 1 m above the launch altitude [s].
    t_lift_off: Option<f64>,
    /// (time [s], z [m], T_ZP - T_atm [K], dP_SP [Pa], E_ir_down, E_solar_direct, E_ir_up,
    /// E_solar_up, local solar time [h], T4 - T_atm, T1 - T_atm) every half hour.
    hourly: Vec<[f64; 11]>,
}

/// The default Nevada aerobot (`Params::nevada()`: built-in environment, equilibrium
/// launch state) with `edit` applied, flown 6 h in 1 s steps with its environment evaluated
/// inside the model's right-hand side (what the FMU does with `environment = builtin`).
fn fly_nevada(edit: impl Fn(&mut Params)) -> Flight {
    let mut p = Params::nevada();
    edit(&mut p);
    let env: Arc<dyn EnvironmentModel> = Arc::new(Environment::new(&p.site).unwrap());
    let inputs = Inputs::default();
    let mut sim =
        Simulation::with_environment(&p, &inputs, 0.0, Some(Arc::clone(&env))).expect("Nevada initializes");
    let n = 6 * 3600;
    let mut f = Flight {
        z_max: sim.outputs().z,
        t_z_max: 0.0,
        band_after_2h: 0.0,
        drift_last_30min: 0.0,
        dp_sp_max: sim.outputs().dp_sp,
        z_end: 0.0,
        t_lift_off: None,
        hourly: Vec::new(),
    };
    let (mut lo2, mut hi2) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut lo30, mut hi30) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 1..=n {
        let o = *sim.outputs();
        if (k - 1) % 1800 == 0 {
            let e = sim.evaluation().unwrap();
            let s = e.inputs;
            f.hourly.push([
                sim.time(),
                o.z,
                o.t_zp - o.t_atm,
                o.dp_sp,
                s.e_ir_down,
                s.e_solar_direct,
                s.e_ir_up,
                s.e_solar_up,
                o.local_solar_time,
                o.t4 - o.t_atm,
                o.t1 - o.t_atm,
            ]);
        }
        sim.do_step(k as f64, &inputs).unwrap_or_else(|e| panic!("do_step to {k}: {e}"));
        let o = sim.outputs();
        let t = sim.time();
        if f.t_lift_off.is_none() && o.z > p.z0 + 1.0 {
            f.t_lift_off = Some(t);
        }
        if o.z > f.z_max {
            f.z_max = o.z;
            f.t_z_max = t;
        }
        f.dp_sp_max = f.dp_sp_max.max(o.dp_sp);
        if t >= 7200.0 {
            lo2 = lo2.min(o.z);
            hi2 = hi2.max(o.z);
        }
        if t >= (n - 1800) as f64 {
            lo30 = lo30.min(o.z);
            hi30 = hi30.max(o.z);
        }
    }
    f.band_after_2h = hi2 - lo2;
    f.drift_last_30min = hi30 - lo30;
    f.z_end = sim.outputs().z;
    f
}

fn report(name: &str, f: &Flight) {
    println!(
        "{name}: lift-off at {:?} s, ceiling {:.0} m ASL at {:.2} h, band after 2 h {:.0} m, \
         last-30-min drift {:.0} m, max dP_SP {:.0} Pa, z(6 h) {:.0} m",
        f.t_lift_off,
        f.z_max,
        f.t_z_max / 3600.0,
        f.band_after_2h,
        f.drift_last_30min,
        f.dp_sp_max,
        f.z_end
    );
    for [t, z, dt, dp, ird, sd, iru, su, lst, dt4, dt1] in &f.hourly {
        println!(
            "  t {:4.1} h (LST {lst:5.2})  z {z:5.0} m  T_ZP-T_atm {dt:6.2} K  T4-T_atm {dt4:6.2}  T1-T_atm {dt1:6.2}  \
             dP_SP {dp:6.0} Pa  E_ir_down {ird:5.1} up {iru:5.1}  E_beam {sd:6.1} up {su:5.1}",
            t / 3600.0
        );
    }
}

#[test]
fn nevada_flight_2_in_the_environment() {
    let max = fly_nevada(|_| {});
    report("Flight 2 (defaults: built-in environment, equilibrium launch, max(forced, natural))", &max);
    let forced = fly_nevada(|p| p.external_convection = ExternalConvection::Forced);
    report("Flight 2, forced convection only (paper Eq. 25)", &forced);
    // The ground skin temperature's daily swing, the largest sensitivity
    // (docs/environment.md): the same flight over a ground held at 308 K.
    let flat = fly_nevada(|p| (p.site.t_ground_max, p.site.t_ground_min) = (308.0, 308.0));
    report("Flight 2, ground skin temperature held at 308 K", &flat);
    println!(
        "max(forced, natural) against forced only: ceiling {:+.0} m, z(6 h) {:+.0} m, band {:+.0} m",
        max.z_max - forced.z_max,
        max.z_end - forced.z_end,
        max.band_after_2h - forced.band_after_2h
    );
    let p = Params::nevada();
    // The equilibrium launch state carries the trimmed free lift, so the aerobot leaves
    // the pad at once (docs/model.md, section 6).
    let t_off = max.t_lift_off.expect("the default flight lifts off");
    assert!(t_off <= 60.0, "lift-off at {t_off} s");
    // The dawn air at the pad is the screen-level minimum of the day (Parton and Logan at
    // sunrise), far below the free atmosphere's 299.7 K there.
    let e0 = Environment::new(&p.site).unwrap().sample(0.0, p.z0, p.lat0, p.site.lon0).unwrap();
    assert!((e0.t_atm - p.site.t_air_min).abs() < 1.0, "dawn air {} K", e0.t_atm);
    // The rising sun and the warming ground lift it well above the launch site.
    assert!(max.z_max > 2000.0, "ceiling {:.0} m", max.z_max);
    // Without the ground's daily warming the superheat grows less: a lower flight.
    assert!(flat.z_max < max.z_max - 500.0, "flat ground {:.0} m", flat.z_max);
    // At the clear dawn the ZP film sees a cold sky: natural convection, the larger
    // coefficient at rest, keeps the launch gas nearer the air than forced convection
    // alone (docs/environment.md, "Flights in this environment": -7.5 K against -13.7 K).
    let launch_superheat = |f: &Flight| f.hourly[0][2];
    assert!(
        launch_superheat(&max) > launch_superheat(&forced) + 3.0,
        "launch gas {:.2} K (max) against {:.2} K (forced) from the air",
        launch_superheat(&max),
        launch_superheat(&forced)
    );
}

/// Regression: with the nodes at the air's temperature the aerobot sat on the pad with its
/// SP gauge at zero and failed its step at 1238 s with more than 200 SP slack/taut switches.
/// The event functions were evaluated at the end of each step for every point of the dense
/// output; the built-in environment's air changes with time, so the root found with the
/// end's air was not a root at its own time, and the switch flipped back at once. Each
/// point is now evaluated at its own time (`Dopri5::locate_event` takes `g(t, y)`).
#[test]
fn nodes_at_the_air_temperature_fly_through_the_slack_sp_on_the_pad() {
    let air = fly_nevada(|p| p.thermal_init = aerobot_physics::ThermalInit::Air);
    report("Flight 2, nodes at the air temperature (thermal_init = air)", &air);
    assert!(air.z_max > 2000.0, "ceiling {:.0} m", air.z_max);
}

#[test]
fn venus_ten_days_from_local_sunset() {
    let (p, mut inputs) = crate::preset("venus");
    let env = Environment::new(&EnvParams { lon0: p.site.lon0, ..EnvParams::venus() }).unwrap();
    inputs.set_connected(&env.sample(0.0, p.z0, p.lat0, p.site.lon0).unwrap());
    let mut sim = Simulation::new(&p, &inputs, 0.0).expect("Venus preset initializes");
    let dt = 60.0;
    let n = (10.0 * 86_400.0 / dt) as usize;
    let (mut z_lo, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    // Per local day the aerobot sees (from one local midnight to the next): the local
    // solar time of its highest altitude.
    let mut days: Vec<(f64, f64, f64)> = Vec::new(); // (z max, LST at max, t at max)
    let mut cur: Option<(f64, f64, f64)> = None;
    let mut last_lst = env.sample(0.0, p.z0, p.lat0, p.site.lon0).unwrap().local_solar_time;
    let lon_start = sim.outputs().lon;
    let mut lon_unwrapped = 0.0;
    let mut lon_wind = 0.0;
    let mut prev_lon = lon_start;
    for k in 1..=n {
        let o = *sim.outputs();
        let s = env.sample(sim.time(), o.z, o.lat, o.lon).unwrap();
        inputs.set_connected(&s);
        if s.local_solar_time < last_lst {
            // Local midnight passed: close the day (a full one only if it was opened).
            if let Some(d) = cur.take() {
                days.push(d);
            }
            cur = Some((f64::NEG_INFINITY, 0.0, 0.0));
        }
        last_lst = s.local_solar_time;
        sim.do_step(k as f64 * dt, &inputs)
            .unwrap_or_else(|e| panic!("do_step at day {:.2}: {e}", k as f64 * dt / 86_400.0));
        let o = sim.outputs();
        z_lo = z_lo.min(o.z);
        z_hi = z_hi.max(o.z);
        if let Some(d) = cur.as_mut() {
            if o.z > d.0 {
                *d = (o.z, s.local_solar_time, sim.time());
            }
        }
        let mut dl = o.lon - prev_lon;
        if dl > 180.0 {
            dl -= 360.0;
        } else if dl < -180.0 {
            dl += 360.0;
        }
        lon_unwrapped += dl;
        prev_lon = o.lon;
        // The longitude the wind the aerobot was given would carry a tracer through.
        lon_wind += (s.wind_east * dt / ((6_051_800.0 + o.z) * o.lat.to_radians().cos())).to_degrees();
    }
    let o = sim.outputs();
    let u = env.sample(sim.time(), o.z, o.lat, o.lon).unwrap().wind_east;
    println!(
        "Venus 10 days from local sunset at 5 deg: z {:.2}-{:.2} km, lat {:.2} deg at the end, \
         longitude moved {:.1} deg ({:.1} circuits), wind_east at the end {u:.1} m/s",
        z_lo / 1000.0,
        z_hi / 1000.0,
        o.lat,
        lon_unwrapped,
        lon_unwrapped / 360.0
    );
    for (i, (z, lst, t)) in days.iter().enumerate() {
        println!("  local day {i}: highest {:.2} km at LST {lst:.2} h (day {:.2})", z / 1000.0, t / 86_400.0);
    }
    assert!(z_lo > 52_000.0 && z_hi < 62_000.0, "left 52-62 km");
    assert!(!days.is_empty(), "no full local day in 10 Earth days");
    for (z, lst, _) in &days {
        assert!(
            (lst - 12.0).abs() < 2.0,
            "daily peak {:.2} km at LST {lst:.2} h, not within 2 h of noon",
            z / 1000.0
        );
    }
    // Westward drift at the zonal wind (about 72 m/s at the float, docs/environment.md):
    // the aerobot goes where the wind it was given carries a tracer, within 5 %.
    println!("  the wind along the track carries a tracer {lon_wind:.1} deg");
    assert!(
        lon_unwrapped < 0.0 && (lon_unwrapped / lon_wind - 1.0).abs() < 0.05,
        "longitude moved {lon_unwrapped:.0} deg, the wind along the track gives {lon_wind:.0}"
    );
}

#[test]
fn the_built_in_earth_wind_blows_the_aerobot() {
    // The aerobot's own wind parameters reach its built-in environment: 5 m/s from the
    // west at 10 m, a 1/7 power law; after 10 min of flight the aerobot moves east at the
    // wind of its height (drag couples it within a few per cent).
    let nevada = Params::nevada();
    let p = Params {
        site: aerobot_physics::Site {
            wind_east_ref: 5.0,
            wind_shear_exponent: 1.0 / 7.0,
            ..nevada.site.clone()
        },
        ..nevada
    };
    let env: Arc<dyn EnvironmentModel> = Arc::new(Environment::new(&p.site).unwrap());
    let inputs = Inputs::default();
    let mut sim = Simulation::with_environment(&p, &inputs, 0.0, Some(Arc::clone(&env))).unwrap();
    for k in 1..=600 {
        sim.do_step(k as f64, &inputs).unwrap();
    }
    let o = sim.outputs();
    let wind = 5.0 * ((o.z - p.site.z_ground) / p.site.wind_z_ref).powf(1.0 / 7.0);
    println!("after 10 min: z {:.0} m, v_east {:.3} m/s, wind there {wind:.3} m/s", o.z, o.v_east);
    assert!(o.z > p.site.z_ground + 10.0);
    assert!((o.v_east - wind).abs() < 0.05 * wind, "v_east {} against the wind {wind}", o.v_east);
    assert!(o.lon > p.site.lon0, "drifted east");
}
