//! The site an aerobot flies at: the planet and its atmosphere's offset, the ground, the air
//! of the day and the wind, the start of the flight in time. The built-in environment is
//! made of these (crate `environment-physics`); the aerobot's parameters hold them as they
//! are (`aerobot_physics::Params::site`), and the two FMUs' variables of the same names
//! are these fields. Sources of every value: docs/environment.md, "Parameters".

use serde::{Deserialize, Serialize};

use crate::Planet;

/// The site's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Site {
    /// Which planet (`planet`).
    pub planet: Planet,
    /// Temperature offset added to the built-in atmosphere [K] (`T_offset`; paper Table 1:
    /// +20 K at Black Rock).
    pub t_offset: f64,
    /// Ground elevation [m] (`z_ground`; the Black Rock desert, 1.3 km, paper Section II.C).
    pub z_ground: f64,
    /// UTC date and time at time 0, ISO 8601 (`start_utc`; Earth; Flight 2: sunrise at
    /// Black Rock on 16 July 2022, 05:45 PDT = 12:45 UTC).
    pub start_utc: String,
    /// Local solar time at `lon0` at time 0 [h] (`local_solar_time0`; Venus; the paper's
    /// flight enters at local sunset, 18 h).
    pub local_solar_time0: f64,
    /// Longitude where `local_solar_time0` holds [deg east] (`lon0`; Venus). The aerobot
    /// starts there.
    pub lon0: f64,
    /// Ground shortwave albedo (`ground_albedo`; Earth; the Black Rock playa).
    pub ground_albedo: f64,
    /// Ground infrared emissivity (`ground_emissivity`; Earth).
    pub ground_emissivity: f64,
    /// Daily maximum (at `ground_peak_time`) and minimum (at sunrise) of the ground skin
    /// temperature [K] (`T_ground_max`, `T_ground_min`; Earth).
    pub t_ground_max: f64,
    pub t_ground_min: f64,
    /// Daily maximum and minimum of the screen-level air temperature at the ground [K]
    /// (`T_air_max`, `T_air_min`; Earth).
    pub t_air_max: f64,
    pub t_air_min: f64,
    /// Depth of the night and dawn surface inversion [m] (`inversion_depth`; Earth).
    pub inversion_depth: f64,
    /// Local solar time of the warmest ground [h] (`ground_peak_time`; Earth).
    pub ground_peak_time: f64,
    /// Dew point of the air at the ground [K] (`T_dew_ground`; Earth).
    pub t_dew_ground: f64,
    /// e-folding height of the water vapour pressure [m] (`vapour_scale_height`; Earth).
    pub vapour_scale_height: f64,
    /// Multiplies the Venus zonal and meridional wind profiles [1] (`wind_scale`; Venus).
    pub wind_scale: f64,
    /// Wind at `wind_z_ref` above the ground [m/s] (east, north; up at every height). On
    /// Venus added to the built-in profile. The aerobot's `wind_*_ref`, the environment
    /// FMU's `wind_*`.
    pub wind_east_ref: f64,
    pub wind_north_ref: f64,
    pub wind_up_ref: f64,
    /// The stochastic vertical wind added to `wind_up_ref` at every height
    /// (`environment_physics::vertical_wind`): its rms [m/s] (`wind_up_rms`; 0 = none),
    /// its integral autocorrelation time [s] (`wind_up_time_scale`) and the seed of its
    /// random stream (`wind_up_seed`). A function of the seed and the time alone.
    pub wind_up_rms: f64,
    pub wind_up_time_scale: f64,
    pub wind_up_seed: i32,
    /// Reference height above the ground of the wind values [m] (`wind_z_ref`; Earth).
    pub wind_z_ref: f64,
    /// Power-law exponent of the horizontal wind with height (`wind_shear_exponent`;
    /// Earth; 0 = the same wind at every height, 1/7 = neutral open terrain).
    pub wind_shear_exponent: f64,
}

impl Default for Site {
    fn default() -> Self {
        Self::nevada()
    }
}

impl Site {
    /// Flight 2: the Black Rock desert (1.3 km), 16 July 2022 at sunrise (05:45 PDT =
    /// 12:45 UTC), clear and calm; `lon0` is 0, the environment FMU's longitude reference.
    pub fn nevada() -> Self {
        Self {
            planet: Planet::Earth,
            t_offset: 20.0,
            z_ground: 1300.0,
            start_utc: "2022-07-16T12:45:00Z".to_string(),
            local_solar_time0: 18.0,
            lon0: 0.0,
            ground_albedo: 0.35,
            ground_emissivity: 0.95,
            t_ground_max: 328.0,
            t_ground_min: 282.3,
            t_air_max: 306.6,
            t_air_min: 284.3,
            inversion_depth: 200.0,
            ground_peak_time: 13.0,
            t_dew_ground: 275.0,
            vapour_scale_height: 2000.0,
            wind_scale: 1.0,
            wind_east_ref: 0.0,
            wind_north_ref: 0.0,
            wind_up_ref: 0.0,
            wind_up_rms: 0.0,
            wind_up_time_scale: 1800.0,
            wind_up_seed: 0,
            wind_z_ref: 10.0,
            wind_shear_exponent: 0.0,
        }
    }

    /// The paper's Venus flight: local sunset (18 h) at longitude 0, VIRA as tabulated.
    pub fn venus() -> Self {
        Self {
            planet: Planet::Venus,
            t_offset: 0.0,
            local_solar_time0: 18.0,
            lon0: 0.0,
            z_ground: 0.0,
            ..Self::nevada()
        }
    }
}
