//! The Nevada Flight 2 in the environment, with environment parameters from the command
//! line, to see which physics sets the float altitude:
//!
//! `cargo run --release -p aerobot-physics --example nevada_flight -- \
//!     [T_ground_max=328] [T_ground_min=282.3] [T_air_max=306.6] [T_air_min=284.3] \
//!     [inversion_depth=200] [T_offset=20] [ground_albedo=0.35] \
//!     [T_dew_ground=275] [start_utc=2022-07-16T12:45:00Z] [convection=max|forced] [hours=6] \
//!     [air_amplitude=0] [air_peak=15] [thermal_init=equilibrium|air] [dP_SP0=500] \
//!     [env_time=SECONDS]`
//!
//! `air_amplitude` [K] is a sensitivity study only, not part of the environment: it adds
//! `air_amplitude cos(2 pi (LST - air_peak)/24)` to the air temperature at every height
//! (at the built-in pressure), fed to the model as its external atmosphere, to see what a
//! diurnal warming of the air would do to the float (the effect the paper's Section IV
//! says FLOATS misses).
//!
//! `env_time` holds the environment at that many seconds after the start for the whole
//! flight (the launch state too): the float the aerobot would reach if the morning stood
//! still.
//!
//! Prints the altitude and the gas superheat every half hour and the float figures of
//! docs/environment.md, "Nevada Flight 2, 6 h, 1 s steps" (ceiling, band after 2 h, drift in
//! the last 30 min, largest SP gauge).

use aerobot_physics::simulation::Simulation;
use aerobot_physics::{ExternalConvection, Inputs, Params, ThermalInit};
use environment_physics::{Environment, Params as EnvParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut ep = EnvParams::nevada();
    let mut p = Params { external_convection: ExternalConvection::Max, ..Params::nevada() };
    let mut hours = 6.0;
    let (mut air_amplitude, mut air_peak) = (0.0f64, 15.0f64);
    let mut env_time: Option<f64> = None;
    for a in std::env::args().skip(1) {
        let (k, v) = a.split_once('=').ok_or(format!("expected key=value, got {a:?}"))?;
        match k {
            "T_ground_max" => ep.t_ground_max = v.parse()?,
            "T_ground_min" => ep.t_ground_min = v.parse()?,
            "T_air_max" => ep.t_air_max = v.parse()?,
            "T_air_min" => ep.t_air_min = v.parse()?,
            "inversion_depth" => ep.inversion_depth = v.parse()?,
            "T_offset" => {
                ep.t_offset = v.parse()?;
                p.site.t_offset = ep.t_offset;
            }
            "ground_albedo" => ep.ground_albedo = v.parse()?,
            "T_dew_ground" => ep.t_dew_ground = v.parse()?,
            "start_utc" => ep.start_utc = v.to_string(),
            "hours" => hours = v.parse()?,
            "env_time" => env_time = Some(v.parse()?),
            "air_amplitude" => air_amplitude = v.parse()?,
            "air_peak" => air_peak = v.parse()?,
            "thermal_init" => {
                p.thermal_init = match v {
                    "equilibrium" => ThermalInit::Equilibrium,
                    "air" => ThermalInit::Air,
                    _ => return Err(format!("thermal_init = {v:?}: equilibrium or air").into()),
                }
            }
            "dP_SP0" => p.dp_sp0 = v.parse()?,
            "convection" => {
                p.external_convection = match v {
                    "max" => ExternalConvection::Max,
                    "forced" => ExternalConvection::Forced,
                    _ => return Err(format!("convection = {v:?}: max or forced").into()),
                }
            }
            _ => return Err(format!("unknown key {k:?}").into()),
        }
    }
    let env = Environment::new(&ep)?;
    // The environment's air (boundary layer over the built-in atmosphere) reaches the model as
    // its external atmosphere, held over each step like the fluxes.
    p.external_atmosphere = true;
    let air = |s: &environment_physics::Sample, inputs: &mut Inputs| {
        inputs.set_connected(s);
        inputs.t_atm_in +=
            air_amplitude * (2.0 * std::f64::consts::PI * (s.local_solar_time - air_peak) / 24.0).cos();
    };
    let mut inputs = Inputs::default();
    air(&env.sample(env_time.unwrap_or(0.0), p.z0, p.lat0, p.site.lon0)?, &mut inputs);
    let mut sim = Simulation::new(&p, &inputs, 0.0)?;
    let n = (hours * 3600.0) as usize;
    let (mut z_max, mut t_max, mut dp_max) = (sim.outputs().z, 0.0, sim.outputs().dp_sp);
    let (mut lo2, mut hi2, mut lo30, mut hi30) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for k in 1..=n {
        let o = *sim.outputs();
        let s = env.sample(env_time.unwrap_or(sim.time()), o.z, o.lat, o.lon)?;
        air(&s, &mut inputs);
        if (k - 1) % 1800 == 0 {
            println!(
                "t {:4.1} h  LST {:5.2} h  z {:5.0} m  T_ZP-T_atm {:6.2} K  T1-T_atm {:6.2} K  \
                 T4-T_atm {:6.2} K  dP_SP {:6.0} Pa  E_ir up/down {:4.0}/{:4.0}  E_solar beam/up {:5.0}/{:4.0}",
                sim.time() / 3600.0,
                s.local_solar_time,
                o.z,
                o.t_zp - o.t_atm,
                o.t1 - o.t_atm,
                o.t4 - o.t_atm,
                o.dp_sp,
                s.e_ir_up,
                s.e_ir_down,
                s.e_solar_direct,
                s.e_solar_up
            );
        }
        sim.do_step(k as f64, &inputs)?;
        let o = sim.outputs();
        let t = sim.time();
        if o.z > z_max {
            (z_max, t_max) = (o.z, t);
        }
        dp_max = dp_max.max(o.dp_sp);
        if t >= 7200.0 {
            (lo2, hi2) = (lo2.min(o.z), hi2.max(o.z));
        }
        if t >= n as f64 - 1800.0 {
            (lo30, hi30) = (lo30.min(o.z), hi30.max(o.z));
        }
    }
    println!(
        "ceiling {z_max:.0} m ASL at {:.2} h; band after 2 h {:.0} m; last-30-min drift {:.0} m; \
         max dP_SP {dp_max:.0} Pa (rating {:.0}); z(end) {:.0} m",
        t_max / 3600.0,
        hi2 - lo2,
        hi30 - lo30,
        p.dp_sp_max,
        sim.outputs().z
    );
    Ok(())
}
