//! Where the environment inputs come from inside the right-hand side.
//!
//! The model reads its sun, flux and wind inputs (`Inputs`) either as held values (the
//! FMU's inputs, constant over a communication step) or from an [`EnvironmentModel`]
//! evaluated at every right-hand-side evaluation from the aerobot's own time and position.
//! The trait is the bottom crate's (`planet`), implemented by crate `environment-physics`,
//! so the model does not depend on the environment (docs/architecture.md, "The built-in
//! environment").

use crate::atmosphere::AtmState;
use crate::vars::Inputs;

pub use planet::{EnvironmentModel, Sample};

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

impl Inputs {
    /// Writes the sun, the fluxes and the wind of `s` to the inputs of the same names; the
    /// pump and vent commands and the external-atmosphere inputs are left as they are.
    pub fn set_environment(&mut self, s: &Sample) {
        self.e_solar_direct = s.e_solar_direct;
        self.sun_zenith = s.sun_zenith;
        self.e_solar_down = s.e_solar_down;
        self.e_solar_up = s.e_solar_up;
        self.e_ir_up = s.e_ir_up;
        self.e_ir_down = s.e_ir_down;
        self.wind_east = s.wind_east;
        self.wind_north = s.wind_north;
        self.wind_up = s.wind_up;
    }

    /// What an environment FMU connected to every environment input delivers: the sun,
    /// fluxes and wind as [`Inputs::set_environment`], and the air to the external-
    /// atmosphere inputs (`P_atm_in`, `T_atm_in`, `dTdz_atm_in`).
    pub fn set_connected(&mut self, s: &Sample) {
        self.set_environment(s);
        self.p_atm_in = s.p_atm;
        self.t_atm_in = s.t_atm;
        self.lapse_rate_in = s.lapse_rate;
    }
}

/// Writes the environment fields of `inputs` for time `t` [s], altitude `z` [m], latitude
/// `lat` and longitude `lon` [deg] from `env` ([`Inputs::set_environment`]) and returns the
/// local solar time and the air there. No allocation on success.
pub fn write_inputs(
    env: &dyn EnvironmentModel,
    (t, z, lat, lon): (f64, f64, f64, f64),
    inputs: &mut Inputs,
) -> Result<EnvironmentPoint, String> {
    let s = env.sample_at(t, z, lat, lon)?;
    inputs.set_environment(&s);
    Ok(EnvironmentPoint {
        local_solar_time: s.local_solar_time,
        air: AtmState { p: s.p_atm, t: s.t_atm, rho: s.rho_atm, dtdz: s.lapse_rate, extrapolated: false },
        dpdz: s.dpdz,
    })
}
