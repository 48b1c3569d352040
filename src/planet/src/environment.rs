//! The interface of a physical environment evaluated at a time and a place.
//!
//! The aerobot model reads its sun, flux, wind and air either as held FMU inputs or from an
//! [`EnvironmentModel`] evaluated at every right-hand-side evaluation, at the aerobot's own
//! time and position. The trait lives here so that the model and the environment that
//! implements it (crate `environment-physics`) do not depend on each other
//! (docs/architecture.md, "The built-in environment").

use std::fmt;

/// The environment at one time and place: the outputs of the environment FMU, with the
/// units and meanings of the aerobot's matching inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Direct solar beam, normal to the beam [W/m2] (`E_solar_direct`).
    pub e_solar_direct: f64,
    /// Diffuse downwelling solar on a horizontal surface [W/m2] (`E_solar_down`).
    pub e_solar_down: f64,
    /// Upwelling (ground-reflected or cloud-scattered) solar [W/m2] (`E_solar_up`).
    pub e_solar_up: f64,
    /// Upwelling infrared [W/m2] (`E_ir_up`).
    pub e_ir_up: f64,
    /// Downwelling infrared [W/m2] (`E_ir_down`).
    pub e_ir_down: f64,
    /// Geometric solar zenith angle [rad] (`sun_zenith`).
    pub sun_zenith: f64,
    /// Wind [m/s] (`wind_east`, `wind_north`, `wind_up`).
    pub wind_east: f64,
    pub wind_north: f64,
    pub wind_up: f64,
    /// Air pressure [Pa], temperature [K] and density [kg/m3] (`P_atm`, `T_atm`,
    /// `rho_atm`): on Earth the boundary layer over the built-in atmosphere, on Venus the
    /// built-in atmosphere.
    pub p_atm: f64,
    pub t_atm: f64,
    pub rho_atm: f64,
    /// Air temperature gradient dT/dz [K/m] (the model's `lapse_rate_in`).
    pub lapse_rate: f64,
    /// Air pressure gradient dp/dz at a fixed time [Pa/m].
    pub dpdz: f64,
    /// Local (apparent) solar time [h], 0..24 (`local_solar_time`).
    pub local_solar_time: f64,
}

/// A physical environment evaluated at a time and a position.
pub trait EnvironmentModel: fmt::Debug + Send + Sync {
    /// The environment at time `t` [s] (time 0 is the environment's start), altitude `z`
    /// [m], latitude `lat` and longitude `lon` [deg]. No allocation on success; the error
    /// names the input or the range it left.
    fn sample_at(&self, t: f64, z: f64, lat: f64, lon: f64) -> Result<Sample, String>;

    /// Local solar time [h] at time `t` [s], latitude `lat` and longitude `lon` [deg]: the
    /// `local_solar_time` of [`EnvironmentModel::sample_at`] alone. It is the aerobot's
    /// clock when the sun and fluxes come from the FMU inputs.
    fn local_solar_time(&self, t: f64, lat: f64, lon: f64) -> f64;

    /// One line naming the environment (what the FMU logs at initialization).
    fn describe(&self) -> String;
}
