//! Prints the environment at a few times and altitudes, Earth (Nevada defaults) and Venus
//! (the paper's flight start), as docs/environment.md quotes it:
//! `cargo run --release -p environment-physics --example environment_table`.

use environment_physics::{Environment, Params};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let head = "   t [h]   z [km]   LST [h]  zenith [deg]  beam  diffuse  sol_up  ir_up  ir_down  \
                wind E/N [m/s]   T [K]  T_free [K]  P [Pa]  P_free [Pa]";
    let earth = Environment::new(&Params::nevada())?;
    println!("Earth, Black Rock 40.87 N 119.06 W, start 2022-07-16T12:45:00Z\n{head}");
    for t_h in [0.0, 1.0, 3.0, 4.5, 6.0, 7.29, 10.0, 12.0, 19.25] {
        for z in [1300.0, 1400.0, 2400.0, 3800.0] {
            row(&earth, t_h, z, 40.87, -119.06)?;
        }
    }
    let venus = Environment::new(&Params::venus())?;
    println!("\nVenus, 5 deg N, lon 0, local sunset at t = 0\n{head}");
    let noon_h = 18.0 / 24.0 * 116.75 * 24.0;
    for t_h in [0.0, noon_h - 0.25 * 116.75 * 24.0 / 3.0, noon_h] {
        for z in [52_000.0, 55_000.0, 58_000.0, 62_000.0] {
            row(&venus, t_h, z, 5.0, 0.0)?;
        }
    }
    Ok(())
}

fn row(env: &Environment, t_h: f64, z: f64, lat: f64, lon: f64) -> Result<(), Box<dyn std::error::Error>> {
    let s = env.sample(t_h * 3600.0, z, lat, lon)?;
    // the free atmosphere (US 1976 / VIRA + T_offset) the boundary layer sits on
    let free = env.atmosphere().at(z)?;
    println!(
        "{t_h:8.2} {:8.1} {:9.2} {:13.2} {:5.0} {:8.0} {:7.0} {:6.0} {:8.0} {:7.1}/{:<6.1} {:7.2} {:10.2} {:7.0} {:10.0}",
        z / 1000.0,
        s.local_solar_time,
        s.sun_zenith.to_degrees(),
        s.e_solar_direct,
        s.e_solar_down,
        s.e_solar_up,
        s.e_ir_up,
        s.e_ir_down,
        s.wind_east,
        s.wind_north,
        s.t_atm,
        free.t,
        s.p_atm,
        free.p
    );
    Ok(())
}
