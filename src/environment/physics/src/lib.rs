//! # environment-physics
//!
//! The physical environment the aerobot flies in, on Earth and on Venus: for a time and a
//! position (altitude, latitude, longitude) it gives the sun's zenith angle, the solar and
//! infrared fluxes, the wind, the air's pressure and temperature and the local solar time,
//! i.e. everything the aerobot model's environment inputs take
//! (`aerobot_physics::Inputs`; the two share the bottom crate `planet`). Plain Rust, no FFI, no allocation in [`Environment::sample`].
//!
//! - Earth ([`earth`], [`solar`], [`time`]): NOAA solar position from the UTC start
//!   (`start_utc`, ISO 8601) plus the elapsed time; Meinel clear-sky beam at the
//!   Kasten-Young absolute air mass; diffuse sky and ground-reflected shortwave; Brutsaert
//!   clear-sky downwelling longwave from the air at the aerobot's level; grey-ground
//!   upwelling longwave from a diurnal skin temperature; constant or power-law wind.
//! - Venus ([`venus`]): local solar time from `local_solar_time0`, the longitude and the
//!   116.75-day retrograde solar day; two-stream diffuse solar and thermal fluxes in the
//!   clouds; super-rotating zonal wind and a poleward meridional wind.
//! - Both: the model's own built-in atmosphere (US 1976 / VIRA plus `T_offset`).
//!
//! Every coefficient, its source or its status as an approximation, and the accuracy of
//! each algorithm are in `docs/environment.md`.
//!
//! ```
//! use environment_physics::{Environment, Params};
//!
//! let env = Environment::new(&Params::nevada())?; // Black Rock, 16 July 2022, sunrise
//! let s = env.sample(7.25 * 3600.0, 2400.0, 40.87, -119.06)?; // about solar noon
//! assert!(s.sun_zenith.to_degrees() < 21.0 && s.e_ir_down < s.e_ir_up);
//! # Ok::<(), environment_physics::EnvError>(())
//! ```
#![forbid(unsafe_code)]

pub mod earth;
pub mod solar;
pub mod time;
pub mod venus;
pub mod vertical_wind;

use std::fmt;

use planet::atmosphere::{AtmState, Atmosphere, AtmosphereError};
use planet::{EnvironmentModel, Planet};

/// The environment at one time and place.
pub use planet::Sample;
/// The environment's parameters are the site's (names as the FMUs use them in
/// docs/environment.md): `Params::nevada()` is Flight 2's Black Rock morning,
/// `Params::venus()` the paper's Venus flight.
pub use planet::Site as Params;

/// Why the environment could not be built or evaluated; the message names the variable
/// and its value.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvError {
    /// A parameter is out of its range (`why` says which range).
    Param { name: &'static str, value: f64, why: &'static str },
    /// `start_utc` is not an ISO 8601 UTC date-time.
    StartUtc { value: String, reason: &'static str },
    /// A position or time input is NaN or infinite.
    Input { name: &'static str, value: f64 },
    /// The built-in atmosphere refused the altitude or the offset.
    Atmosphere(AtmosphereError),
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvError::Param { name, value, why } => {
                write!(f, "parameter {name} = {value}: {why}")
            }
            EnvError::StartUtc { value, reason } => write!(
                f,
                "parameter start_utc = {value:?} is not an ISO 8601 UTC date-time \
                 (e.g. \"2022-07-16T12:45:00Z\"): {reason}"
            ),
            EnvError::Input { name, value } => write!(f, "input {name} = {value} is not finite"),
            EnvError::Atmosphere(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for EnvError {}

impl From<AtmosphereError> for EnvError {
    fn from(e: AtmosphereError) -> Self {
        EnvError::Atmosphere(e)
    }
}

impl Environment {
    /// Local solar time [h] at time `t` [s after the start], latitude `lat` and longitude
    /// `lon` [deg]: what [`Environment::sample`] gives, without the rest of the sample.
    pub fn local_solar_time(&self, t: f64, lat: f64, lon: f64) -> f64 {
        let p = &self.params;
        match p.planet {
            Planet::Earth => {
                solar::noaa(self.start.plus_seconds(t), lat.clamp(-90.0, 90.0), lon).local_solar_time
            }
            Planet::Venus => venus::local_solar_time(t, lon, p.local_solar_time0, p.lon0),
        }
    }
}

impl EnvironmentModel for Environment {
    fn sample_at(&self, t: f64, z: f64, lat: f64, lon: f64) -> Result<Sample, String> {
        self.sample(t, z, lat, lon).map_err(|e| e.to_string())
    }

    fn local_solar_time(&self, t: f64, lat: f64, lon: f64) -> f64 {
        Environment::local_solar_time(self, t, lat, lon)
    }

    fn describe(&self) -> String {
        let p = &self.params;
        match p.planet {
            Planet::Earth => format!(
                "built-in Earth environment (start_utc = {}, clear sky, ground albedo {}, skin \
                 temperature {}-{} K, screen air {}-{} K, inversion {} m)",
                p.start_utc,
                p.ground_albedo,
                p.t_ground_min,
                p.t_ground_max,
                p.t_air_min,
                p.t_air_max,
                p.inversion_depth
            ),
            Planet::Venus => format!(
                "built-in Venus environment (local_solar_time0 = {} h at lon0 = {} deg, wind_scale {})",
                p.local_solar_time0, p.lon0, p.wind_scale
            ),
        }
    }
}

/// The environment built from its parameters; [`Environment::sample`] evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    params: Params,
    start: time::JulianDay,
    atmosphere: Atmosphere,
    /// Gravity at the ground [m/s2], the boundary layer's (constant over its depth).
    g_ground: f64,
}

fn check(name: &'static str, value: f64, ok: bool, why: &'static str) -> Result<(), EnvError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(EnvError::Param { name, value, why })
    }
}

impl Environment {
    /// Checks the parameters and parses `start_utc`.
    pub fn new(p: &Params) -> Result<Self, EnvError> {
        check("T_offset", p.t_offset, true, "must be finite")?;
        check(
            "local_solar_time0",
            p.local_solar_time0,
            (0.0..=24.0).contains(&p.local_solar_time0),
            "must be within 0-24 h",
        )?;
        check("lon0", p.lon0, p.lon0.abs() <= 360.0, "must be within +-360 deg")?;
        let (z_min, z_max) = Atmosphere::built_in(p.planet, 0.0).altitude_range();
        check(
            "z_ground",
            p.z_ground,
            (z_min..=z_max).contains(&p.z_ground),
            "must lie within the built-in atmosphere's altitudes (US 1976: -5000..86000 m; VIRA: 0..100000 m)",
        )?;
        check(
            "ground_albedo",
            p.ground_albedo,
            (0.0..=1.0).contains(&p.ground_albedo),
            "must be within 0-1",
        )?;
        check(
            "ground_emissivity",
            p.ground_emissivity,
            (0.0..=1.0).contains(&p.ground_emissivity),
            "must be within 0-1",
        )?;
        check("T_ground_min", p.t_ground_min, p.t_ground_min > 0.0, "must be a positive temperature in K")?;
        check("T_ground_max", p.t_ground_max, p.t_ground_max >= p.t_ground_min, "must be >= T_ground_min")?;
        check("T_air_min", p.t_air_min, p.t_air_min > 0.0, "must be a positive temperature in K")?;
        check("T_air_max", p.t_air_max, p.t_air_max >= p.t_air_min, "must be >= T_air_min")?;
        check(
            "inversion_depth",
            p.inversion_depth,
            p.inversion_depth >= 0.0,
            "must be >= 0 (m; 0 = no surface inversion)",
        )?;
        check(
            "ground_peak_time",
            p.ground_peak_time,
            (0.0..=24.0).contains(&p.ground_peak_time),
            "must be within 0-24 h",
        )?;
        check(
            "T_dew_ground",
            p.t_dew_ground,
            p.t_dew_ground > 173.0 && p.t_dew_ground < 350.0,
            "must be a dew point in K (173-350)",
        )?;
        check(
            "vapour_scale_height",
            p.vapour_scale_height,
            p.vapour_scale_height > 0.0,
            "must be positive (m)",
        )?;
        check("wind_east", p.wind_east_ref, true, "must be finite")?;
        check("wind_north", p.wind_north_ref, true, "must be finite")?;
        check("wind_up", p.wind_up_ref, true, "must be finite")?;
        check("wind_z_ref", p.wind_z_ref, p.wind_z_ref > 0.0, "must be positive (m)")?;
        check(
            "wind_shear_exponent",
            p.wind_shear_exponent,
            (0.0..=1.0).contains(&p.wind_shear_exponent),
            "must be within 0-1",
        )?;
        check("wind_scale", p.wind_scale, true, "must be finite")?;
        check(
            "wind_up_rms",
            p.wind_up_rms,
            p.wind_up_rms >= 0.0,
            "must be >= 0 (m/s; 0 = no stochastic vertical wind)",
        )?;
        check(
            "wind_up_time_scale",
            p.wind_up_time_scale,
            p.wind_up_time_scale > 0.0,
            "must be positive (s)",
        )?;
        // start_utc is parsed on both planets, so a bad string is refused on either.
        let start = time::parse_iso8601(&p.start_utc)
            .map_err(|e| EnvError::StartUtc { value: p.start_utc.clone(), reason: e.reason })?;
        let atmosphere = Atmosphere::built_in(p.planet, p.t_offset);
        atmosphere.validate()?;
        let g_ground = atmosphere.gravity(p.z_ground);
        Ok(Self { params: p.clone(), start, atmosphere, g_ground })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The built-in atmosphere it uses (crate `planet`, the aerobot model's own).
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    /// The air at `z` in the boundary layer `bl`, from the free atmosphere `free` there:
    /// the boundary layer's temperature and the hydrostatic pressure under a free
    /// atmosphere's pressure at the layer's top ([`earth::BoundaryLayer`]).
    fn boundary_layer_air(
        &self,
        bl: &earth::BoundaryLayer,
        z: f64,
        free: &AtmState,
    ) -> Result<AtmState, EnvError> {
        let (t, dtdz) = bl.temperature(z, free.t, free.dtdz);
        let top = bl.top();
        let gas = self.atmosphere.gas();
        let p = if z < top && top.is_finite() {
            let t_top = self.atmosphere.at(top)?.t;
            free.p * bl.log_pressure_ratio(z, t, free.t, t_top, self.g_ground, gas.r_specific).exp()
        } else {
            free.p
        };
        Ok(AtmState { p, t, rho: gas.density(p, t), dtdz, extrapolated: free.extrapolated })
    }

    /// The environment at time `t` [s after the start], altitude `z` [m], latitude
    /// `lat` [deg north] and longitude `lon` [deg east].
    pub fn sample(&self, t: f64, z: f64, lat: f64, lon: f64) -> Result<Sample, EnvError> {
        for (name, value) in [("time", t), ("z", z), ("lat", lat), ("lon", lon)] {
            if !value.is_finite() {
                return Err(EnvError::Input { name, value });
            }
        }
        let lat = lat.clamp(-90.0, 90.0);
        let air = self.atmosphere.at(z)?;
        let p = &self.params;
        // The free atmosphere's pressure gradient (central difference over 1 m): Table 1's
        // convention (standard pressure, offset temperature) is not hydrostatic in its own
        // density, so it is taken from the pressure itself. Within 0.5 m of an end of the
        // atmosphere's range the difference is one-sided, so that every altitude the
        // atmosphere accepts is accepted here too (the VIRA's 0 km surface included).
        let (z_min, z_max) = self.atmosphere.altitude_range();
        let (lo, hi) = ((z - 0.5).max(z_min), (z + 0.5).min(z_max));
        let span = if lo == z - 0.5 && hi == z + 0.5 { 1.0 } else { hi - lo };
        let free_dpdz = (self.atmosphere.at(hi)?.p - self.atmosphere.at(lo)?.p) / span;
        let mut s = Sample {
            p_atm: air.p,
            t_atm: air.t,
            rho_atm: air.rho,
            lapse_rate: air.dtdz,
            dpdz: free_dpdz,
            ..Sample::default()
        };
        match p.planet {
            Planet::Earth => {
                let sun = solar::noaa(self.start.plus_seconds(t), lat, lon);
                s.sun_zenith = sun.zenith;
                s.local_solar_time = sun.local_solar_time;
                let (rise, set) = earth::sunrise_sunset(lat, sun.declination);
                let lst = sun.local_solar_time;
                // The air of the day: screen-level temperature (Parton and Logan) and the
                // boundary layer over the free atmosphere (docs/environment.md, "Air").
                let free_g = self.atmosphere.at(p.z_ground)?;
                let t_screen = earth::parton_logan(p.t_air_max, p.t_air_min, lst, rise, set);
                let bl = earth::BoundaryLayer {
                    z_ground: p.z_ground,
                    t_surface: t_screen,
                    t_free_ground: free_g.t,
                    dtdz_free: free_g.dtdz,
                    inversion_depth: p.inversion_depth,
                    adiabatic: self.g_ground / self.atmosphere.gas().cp,
                };
                let free = air;
                let air = self.boundary_layer_air(&bl, z, &free)?;
                (s.p_atm, s.t_atm, s.rho_atm, s.lapse_rate) = (air.p, air.t, air.rho, air.dtdz);
                // d ln p/dz = d ln p_free/dz - (g/R)(1/T - 1/T_free), the boundary layer's
                // hydrostatic correction (zero above its top, where T = T_free).
                let r = self.atmosphere.gas().r_specific;
                s.dpdz = air.p * (free_dpdz / free.p - self.g_ground / r * (1.0 / air.t - 1.0 / free.t));
                s.e_solar_direct = earth::beam(sun.zenith, air.p, sun.distance_au);
                s.e_solar_down = earth::diffuse_horizontal(s.e_solar_direct, sun.zenith);
                // The ground is lit by the beam and the sky at its own elevation.
                let air_g = self.boundary_layer_air(&bl, p.z_ground, &free_g)?;
                let beam_g = earth::beam(sun.zenith, air_g.p, sun.distance_au);
                let global_g =
                    beam_g * sun.zenith.cos().max(0.0) + earth::diffuse_horizontal(beam_g, sun.zenith);
                s.e_solar_up = p.ground_albedo * global_g;
                // Sky longwave from the air at the aerobot's level, with the vapour
                // pressure falling from the ground value with its scale height; at the
                // ground from the screen-level air (Brutsaert's own setting).
                let e_g = earth::saturation_vapour_pressure_hpa(p.t_dew_ground);
                let vapour = |zz: f64| e_g * (-(zz - p.z_ground).max(0.0) / p.vapour_scale_height).exp();
                s.e_ir_down = earth::longwave_down(vapour(z), air.t);
                let down_g = earth::longwave_down(vapour(p.z_ground), t_screen);
                let t_g = earth::ground_temperature(
                    p.t_ground_max,
                    p.t_ground_min,
                    p.ground_peak_time,
                    lst,
                    rise,
                    set,
                );
                // The ground's emission through the air below the aerobot, at the layer's
                // mid-height temperature ("Longwave").
                let z_mid = 0.5 * (z.max(p.z_ground) + p.z_ground);
                let free_mid = self.atmosphere.at(z_mid)?;
                let t_layer = bl.temperature(z_mid, free_mid.t, free_mid.dtdz).0;
                s.e_ir_up = earth::longwave_up_through_layer(
                    earth::longwave_up(p.ground_emissivity, t_g, down_g),
                    down_g,
                    s.e_ir_down,
                    t_layer,
                );
                let f = earth::wind_profile_factor(z, p.z_ground, p.wind_z_ref, p.wind_shear_exponent);
                s.wind_east = p.wind_east_ref * f;
                s.wind_north = p.wind_north_ref * f;
            }
            Planet::Venus => {
                let lst = venus::local_solar_time(t, lon, p.local_solar_time0, p.lon0);
                let zen = venus::zenith(lat, lst);
                s.local_solar_time = lst;
                s.sun_zenith = zen;
                // The paper applies Venus's sunlight as diffuse sources only (Section V).
                s.e_solar_direct = 0.0;
                (s.e_solar_down, s.e_solar_up) = venus::solar_fluxes(z, zen);
                (s.e_ir_up, s.e_ir_down) = venus::thermal_fluxes(air.t, venus::thermal_net_up(lat));
                let (u, v) = venus::wind(z, lat);
                s.wind_east = p.wind_scale * u + p.wind_east_ref;
                s.wind_north = p.wind_scale * v + p.wind_north_ref;
            }
        }
        // Added only when on, so that with it off the wind is wind_up_ref's own bits.
        s.wind_up = p.wind_up_ref;
        if p.wind_up_rms != 0.0 {
            s.wind_up += vertical_wind::vertical_wind(p.wind_up_rms, p.wind_up_time_scale, p.wind_up_seed, t);
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(p: Params) -> Environment {
        Environment::new(&p).unwrap()
    }

    #[test]
    fn no_shortwave_at_night_on_earth() {
        let e = env(Params::nevada());
        // Every 10 min for a day from sunrise: whenever the sun is down, no shortwave.
        let mut nights = 0;
        for k in 0..=144 {
            let s = e.sample(k as f64 * 600.0, 2400.0, 40.87, -119.06).unwrap();
            if s.sun_zenith > std::f64::consts::FRAC_PI_2 {
                nights += 1;
                assert_eq!((s.e_solar_direct, s.e_solar_down, s.e_solar_up), (0.0, 0.0, 0.0));
            } else {
                assert!(s.e_solar_direct > 0.0);
            }
        }
        assert!(nights > 40, "{nights} night samples");
        // Local midnight: 08:00 UTC on 17 July, 19.25 h after the start.
        let s = e.sample(19.25 * 3600.0, 2400.0, 40.87, -119.06).unwrap();
        assert!(s.sun_zenith.to_degrees() > 100.0);
        assert_eq!((s.e_solar_direct, s.e_solar_down, s.e_solar_up), (0.0, 0.0, 0.0));
        assert!(s.e_ir_up > 0.0 && s.e_ir_down > 0.0);
    }

    #[test]
    fn clear_day_longwave_down_below_up_and_falling_with_altitude() {
        let e = env(Params::nevada());
        let t_noon = 7.3 * 3600.0;
        let mut last = f64::INFINITY;
        for z in [1300.0, 1800.0, 2400.0, 3000.0, 4000.0] {
            let s = e.sample(t_noon, z, 40.87, -119.06).unwrap();
            assert!(s.e_ir_down < s.e_ir_up, "z {z}: {s:?}");
            assert!(s.e_ir_down < last, "z {z}: {} !< {last}", s.e_ir_down);
            last = s.e_ir_down;
        }
    }

    #[test]
    fn upwelling_longwave_falls_through_the_air_above_a_warm_ground() {
        // Late morning: the ground (about 320 K) warmer than the air above it, so the air
        // between absorbs more of the ground's flux than it emits, and more the thicker it is.
        let e = env(Params::nevada());
        let t = 6.0 * 3600.0;
        let ground = e.sample(t, 1300.0, 40.87, -119.06).unwrap().e_ir_up;
        let mut last = ground;
        for z in [1800.0, 2400.0, 3000.0, 4000.0] {
            let up = e.sample(t, z, 40.87, -119.06).unwrap().e_ir_up;
            assert!(up < last, "z {z}: {up} !< {last}");
            last = up;
        }
        assert!(last > 0.7 * ground, "{last} of {ground}");
    }

    #[test]
    fn sunrise_start_and_noon_on_earth() {
        let e = env(Params::nevada());
        let s0 = e.sample(0.0, 1300.0, 40.87, -119.06).unwrap();
        // Sunrise: the geometric sun within about a degree of the horizon.
        assert!((s0.sun_zenith.to_degrees() - 90.0).abs() < 1.5, "{}", s0.sun_zenith.to_degrees());
        let noon = e.sample(7.29 * 3600.0, 2400.0, 40.87, -119.06).unwrap();
        assert!((noon.local_solar_time - 12.0).abs() < 0.05, "{}", noon.local_solar_time);
        assert!((noon.sun_zenith.to_degrees() - 19.6).abs() < 0.3);
        assert!(noon.e_solar_direct > 950.0 && noon.e_solar_direct < 1100.0);
        assert!(noon.e_solar_up > 0.3 * 900.0 && noon.e_solar_up < 0.4 * 1100.0);
    }

    #[test]
    fn dawn_ground_skin_is_below_the_screen_air() {
        // A clear calm night leaves the skin colder than the screen air (the ground drives
        // the nocturnal inversion, Oke 1987; LST_min before and below T_min, Good 2016).
        // The skin implied by E_ir_up at the ground, E_g = eps sigma T^4 + (1 - eps) E_down.
        let e = env(Params::nevada());
        let p = e.params();
        let eps = p.ground_emissivity;
        let skin = |t: f64| {
            let s = e.sample(t, p.z_ground, 40.87, -119.06).unwrap();
            let t_g = ((s.e_ir_up - (1.0 - eps) * s.e_ir_down) / (eps * planet::SIGMA)).powf(0.25);
            (t_g, s.t_atm, s.local_solar_time)
        };
        let (t_g, t_air, lst) = skin(0.0);
        assert!((lst - 4.71).abs() < 0.02, "sunrise at {lst} h");
        // t = 0 is minutes after the geometric sunrise: the skin is just off its minimum.
        assert!((t_g - p.t_ground_min).abs() < 0.5, "{t_g}");
        assert!(t_g < t_air - 1.0 && t_g > t_air - 5.0, "skin {t_g} K, air {t_air} K at sunrise");
        // By day the sunlit skin is warmer than the air.
        let (t_g, t_air, _) = skin(7.29 * 3600.0);
        assert!(t_g > t_air + 10.0, "skin {t_g} K, air {t_air} K at noon");
    }

    #[test]
    fn pressure_gradient_is_that_of_the_pressure() {
        // dawn (inversion), noon (mixed layer), at and above the layers' tops
        let e = env(Params::nevada());
        for (t, z) in [(0.0, 1350.0), (0.0, 2000.0), (7.29 * 3600.0, 1800.0), (7.29 * 3600.0, 3500.0)] {
            let s = e.sample(t, z, 40.87, -119.06).unwrap();
            let up = e.sample(t, z + 0.01, 40.87, -119.06).unwrap().p_atm;
            let down = e.sample(t, z - 0.01, 40.87, -119.06).unwrap().p_atm;
            let fd = (up - down) / 0.02;
            assert!((s.dpdz - fd).abs() < 1e-4 * fd.abs(), "t {t} z {z}: {} against {fd}", s.dpdz);
        }
    }

    #[test]
    fn venus_day_night_and_wind() {
        let e = env(Params::venus());
        let day = 86_400.0;
        let s0 = e.sample(0.0, 55_000.0, 5.0, 0.0).unwrap();
        assert!((s0.local_solar_time - 18.0).abs() < 1e-12);
        let s1 = e.sample(day, 55_000.0, 5.0, 0.0).unwrap();
        assert!((s1.local_solar_time - s0.local_solar_time - 24.0 / 116.75).abs() < 1e-9);
        // Night at fixed longitude lasts 58 Earth days.
        for k in 0..58 {
            let s = e.sample(k as f64 * day + 1.0, 55_000.0, 5.0, 0.0).unwrap();
            assert_eq!((s.e_solar_down, s.e_solar_up, s.e_solar_direct), (0.0, 0.0, 0.0), "day {k}");
        }
        // Noon: 6 h after sunset + 12 h, i.e. lst0 18 -> 12 needs 18 h of lst: 87.56 d.
        let t_noon = 18.0 / 24.0 * venus::SOLAR_DAY;
        let n = e.sample(t_noon, 55_000.0, 5.0, 0.0).unwrap();
        assert!((n.local_solar_time - 12.0).abs() < 1e-6);
        assert!((n.sun_zenith.to_degrees() - 5.0).abs() < 1e-6);
        assert!(n.e_solar_down > n.e_solar_up && n.e_solar_up > 500.0);
        assert!(n.wind_east < -10.0 && n.wind_east > -100.0);
        assert!(n.e_ir_up > n.e_ir_down);
    }

    #[test]
    fn bad_parameters_and_inputs_are_named() {
        let bad = Params { start_utc: "yesterday".into(), ..Params::nevada() };
        let m = Environment::new(&bad).unwrap_err().to_string();
        assert!(m.contains("start_utc") && m.contains("yesterday"), "{m}");
        let bad = Params { ground_albedo: 1.5, ..Params::nevada() };
        let m = Environment::new(&bad).unwrap_err().to_string();
        assert!(m.contains("ground_albedo") && m.contains("1.5"), "{m}");
        let bad = Params { t_ground_min: f64::NAN, ..Params::nevada() };
        assert!(Environment::new(&bad).unwrap_err().to_string().contains("T_ground_min"));
        let bad = Params { t_air_max: 280.0, ..Params::nevada() };
        let m = Environment::new(&bad).unwrap_err().to_string();
        assert!(m.contains("T_air_max") && m.contains("280"), "{m}");
        let e = env(Params::nevada());
        let m = e.sample(0.0, f64::NAN, 40.0, 0.0).unwrap_err().to_string();
        assert!(m.contains("z") && m.contains("NaN"), "{m}");
        assert!(e.sample(0.0, 1.0e6, 40.0, 0.0).is_err(), "altitude out of the atmosphere");
        let bad = Params { z_ground: 90_000.0, ..Params::nevada() };
        let m = Environment::new(&bad).unwrap_err().to_string();
        assert!(m.contains("z_ground") && m.contains("90000"), "{m}");
    }

    #[test]
    fn every_altitude_the_atmosphere_accepts_is_sampled_up_to_its_ends() {
        for p in [Params::nevada(), Params::venus()] {
            let e = env(p.clone());
            let (z_min, z_max) = e.atmosphere().altitude_range();
            // the ends, and within the half metre of the central difference
            for z in [z_min, z_min + 0.25, z_max - 0.25, z_max] {
                let s =
                    e.sample(0.0, z, 5.0, 0.0).unwrap_or_else(|err| panic!("{:?} z = {z}: {err}", p.planet));
                assert!(s.dpdz < 0.0 && s.dpdz.is_finite(), "{:?} z = {z}: dp/dz {}", p.planet, s.dpdz);
            }
            // one-sided at the end: the same gradient as the central difference 1 m inside,
            // to the change of the gradient over a metre
            let end = e.sample(0.0, z_min, 5.0, 0.0).unwrap().dpdz;
            let inside = e.sample(0.0, z_min + 1.0, 5.0, 0.0).unwrap().dpdz;
            assert!((end - inside).abs() < 1e-3 * inside.abs(), "{:?}: {end} vs {inside}", p.planet);
            // just outside: refused, naming the caller's altitude
            let m = e.sample(0.0, z_min - 0.25, 5.0, 0.0).unwrap_err().to_string();
            assert!(m.contains(&format!("{} m", z_min - 0.25)), "{m}");
        }
    }
}
