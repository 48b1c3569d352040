//! Where the environment inputs come from inside the right-hand side.
//!
//! The model reads its sun, flux and wind inputs (`Inputs`) either as held values (the
//! FMU's inputs, constant over a communication step) or from an [`EnvironmentModel`]
//! evaluated at every right-hand-side evaluation from the aerobot's own time and position.
//! The trait is declared here and implemented by the environment crate
//! (`environment-physics`), so the model does not depend on it (docs/architecture.md,
//! "The built-in environment").

use std::fmt;

use crate::atmosphere::AtmState;
use crate::vars::Inputs;

/// What an [`EnvironmentModel`] gives besides the inputs: the local solar time and the air.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvironmentPoint {
    /// Local solar time at the aerobot [h].
    pub local_solar_time: f64,
    /// The air at the aerobot's time and place: the pressure, temperature, density and
    /// gradient that buoyancy, convection and the shape see (docs/environment.md, "Air").
    pub air: AtmState,
    /// The vertical pressure gradient of that air at a fixed time [Pa/m] (the boundary
    /// work of the gas along a climb).
    pub dpdz: f64,
}

/// A physical environment evaluated at the aerobot's time and position.
pub trait EnvironmentModel: fmt::Debug + Send + Sync {
    /// Writes the environment fields of `inputs` (`E_solar_direct`, `E_solar_up`,
    /// `E_ir_up`, `E_ir_down`, `sun_zenith`, `wind_*`) for time `t` [s] (time 0 is the
    /// environment's start), altitude `z` [m], latitude `lat` and longitude `lon` [deg];
    /// the pump and vent commands and the external-atmosphere inputs are left as they are.
    /// Returns the local solar time and the air there. No allocation on success.
    fn write_inputs(
        &self,
        t: f64,
        z: f64,
        lat: f64,
        lon: f64,
        inputs: &mut Inputs,
    ) -> Result<EnvironmentPoint, String>;

    /// Local solar time [h] at time `t` [s], latitude `lat` and longitude `lon` [deg]: the
    /// `local_solar_time` of [`EnvironmentModel::write_inputs`] alone. It is the aerobot's
    /// clock when the sun and fluxes come from the FMU inputs.
    fn local_solar_time(&self, t: f64, lat: f64, lon: f64) -> f64;

    /// One line naming the environment (what the FMU logs at initialization).
    fn describe(&self) -> String;
}
