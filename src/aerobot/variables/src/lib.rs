//! The aerobot's variable table: every FMU variable declared once (docs/requirements.md section 4).
//!
//! The binary's `fmi2Get*`/`fmi2Set*` dispatch, `modelDescription.xml`, the variable table
//! of `documentation/index.html` and the tests all read [`table`]. Start values are not
//! written here: they are read through each entry's accessor from a [`ModelValues`] (the
//! defaults of `aerobot_physics::vars`, or a design-point preset), so every default lives
//! once, in `vars.rs`.
//!
//! Value references are explicit and never reused: inputs 1-99, parameters 100-199,
//! outputs 200-299 (Boolean flags 280-289). A new variable takes a free number in its
//! block; no other variable is renumbered.

use aerobot_physics::{EnvironmentSource, ExternalConvection, ModelValues, Planet, ShapeRegime, ThermalInit};
use model_description::{boolean, enumeration, integer, real, string};
use model_description::{Entry, EnumerationType, Feedthrough, LogCategory, ModelDescription, Value};

pub use aerobot_physics::preset::{ExperimentOverride, Preset};

/// The enumeration type names used by the table (`declaredType`).
pub const PLANET_TYPE: &str = "Planet";
pub const EXTERNAL_CONVECTION_TYPE: &str = "ExternalConvection";
pub const ENVIRONMENT_TYPE: &str = "Environment";
pub const THERMAL_INIT_TYPE: &str = "ThermalInit";
pub const SHAPE_REGIME_TYPE: &str = "ShapeRegime";

pub use model_description::GENERATION_TOOL;

/// The default experiment of the standalone FMU: the Nevada prototype released at the
/// launch elevation with its Flight 2 free lift climbs to float in well under an hour;
/// two hours show the climb and the float (docs/requirements.md section 1). 1 s output steps resolve
/// the thermal transients (time constants of tens of seconds).
pub const DEFAULT_STOP_TIME: f64 = 7200.0;
pub const DEFAULT_STEP_SIZE: f64 = 1.0;

pub fn planet_from_i32(x: i32) -> Result<Planet, String> {
    match x {
        1 => Ok(Planet::Earth),
        2 => Ok(Planet::Venus),
        _ => Err(format!("planet = {x}: not an item of Planet (Earth = 1, Venus = 2)")),
    }
}

pub fn external_convection_from_i32(x: i32) -> Result<ExternalConvection, String> {
    match x {
        1 => Ok(ExternalConvection::Forced),
        2 => Ok(ExternalConvection::Max),
        _ => {
            Err(format!("external_convection = {x}: not an item of ExternalConvection (forced = 1, max = 2)"))
        }
    }
}

pub fn environment_from_i32(x: i32) -> Result<EnvironmentSource, String> {
    match x {
        1 => Ok(EnvironmentSource::Builtin),
        2 => Ok(EnvironmentSource::Inputs),
        _ => Err(format!("environment = {x}: not an item of Environment (builtin = 1, inputs = 2)")),
    }
}

pub fn thermal_init_from_i32(x: i32) -> Result<ThermalInit, String> {
    match x {
        1 => Ok(ThermalInit::Equilibrium),
        2 => Ok(ThermalInit::Air),
        _ => Err(format!("thermal_init = {x}: not an item of ThermalInit (equilibrium = 1, air = 2)")),
    }
}

/// `start_utc` is checked where it is parsed, when the built-in environment is built
/// (the error names it and its value); here it must at least be ASCII text.
fn set_start_utc(v: &mut ModelValues, x: &str) -> Result<(), String> {
    if x.is_empty() || !x.is_ascii() {
        return Err(format!(
            "start_utc = {x:?}: not an ISO 8601 UTC date-time (e.g. \"2022-07-16T12:45:00Z\")"
        ));
    }
    v.params.site.start_utc = x.to_string();
    Ok(())
}

// One line per variable (`model_description::declare`): value reference, FMU name, field
// path in ModelValues, unit, display unit (`_` for none), [min, max], description.

/// The table, in declaration order (the order of ModelVariables and of the docs).
static TABLE: [Entry<ModelValues>; 121] = [
    // --- inputs (docs/requirements.md section 4; start values are the standalone defaults) ---------
    real!(input 1, "pump_cmd", inputs.pump_cmd, "1", "%", [0.0, 1.0],
        "Pump command, fraction of the rated pump volume flow V_dot_pump (paper Eq. 3)"),
    real!(input 2, "vent_cmd", inputs.vent_cmd, "1", "%", [0.0, 1.0],
        "Vent command, fraction of the vent valve opening (multiplies the orifice flow of paper Eq. 4)"),
    real!(input 3, "E_solar_direct", inputs.e_solar_direct, "W/m2", _, [0.0,],
        "Direct solar irradiance on a surface normal to the sun (paper Eq. 21); ignored while sun_zenith > pi/2"),
    real!(input 4, "E_solar_up", inputs.e_solar_up, "W/m2", _, [0.0,],
        "Upwelling solar irradiance reflected by the ground or the clouds below, diffuse"),
    real!(input 14, "E_solar_down", inputs.e_solar_down, "W/m2", _, [0.0,],
        "Diffuse downwelling solar irradiance on a horizontal surface (sky light): heats the top node in full and the side at half, as the model applies E_solar_up from below"),
    real!(input 5, "E_ir_up", inputs.e_ir_up, "W/m2", _, [0.0,],
        "Upwelling infrared irradiance from the ground or clouds below (paper Eq. 22)"),
    real!(input 6, "E_ir_down", inputs.e_ir_down, "W/m2", _, [0.0,],
        "Downwelling infrared irradiance from the sky above (paper Eq. 22)"),
    real!(input 7, "sun_zenith", inputs.sun_zenith, "rad", "deg", [0.0, std::f64::consts::PI],
        "Solar zenith angle at the aerobot; the direct sun is off when it exceeds pi/2 (below the horizon)"),
    real!(input 8, "wind_east", inputs.wind_east, "m/s", _, [,],
        "Eastward wind velocity at the aerobot (enters the relative velocity of the drag, paper Eqs. 9-10)"),
    real!(input 9, "wind_north", inputs.wind_north, "m/s", _, [,],
        "Northward wind velocity at the aerobot"),
    real!(input 10, "wind_up", inputs.wind_up, "m/s", _, [,],
        "Upward (vertical) wind velocity at the aerobot"),
    real!(input 11, "P_atm_in", inputs.p_atm_in, "Pa", "kPa", [0.0,],
        "Ambient pressure at the aerobot from an external atmosphere model; read only when external_atmosphere is true"),
    real!(input 12, "T_atm_in", inputs.t_atm_in, "K", "degC", [0.0,],
        "Ambient temperature at the aerobot from an external atmosphere model; read only when external_atmosphere is true"),
    real!(input 13, "dTdz_atm_in", inputs.lapse_rate_in, "K/m", "K/km", [,],
        "Vertical temperature gradient dT/dz of the external atmosphere (negative when it cools upward), used to carry T_atm_in across a step; 0 = isothermal"),
    // --- parameters: environment ------------------------------------------------------
    enumeration!(param 100, "planet", params.site.planet, PLANET_TYPE, planet_from_i32,
        "Planet: gravity, radius, rotation, atmospheric gas and built-in atmosphere (Earth: US Standard Atmosphere 1976; Venus: VIRA)"),
    boolean!(param 101, "external_atmosphere", params.external_atmosphere,
        "Take ambient pressure and temperature from the inputs P_atm_in, T_atm_in (and dTdz_atm_in) instead of the built-in atmosphere"),
    real!(param 102, "T_offset", params.site.t_offset, "K", _, [,],
        "Temperature offset added to the built-in atmosphere at standard pressure; density from the ideal gas law (paper Table 1 uses +20 K for Nevada)"),
    real!(param 103, "z_ground", params.site.z_ground, "m", "km", [,],
        "Ground elevation: the aerobot rests on the ground here instead of sinking through it (Nevada prototype: Black Rock desert launch site, 1.3 km)"),
    // --- parameters: the built-in environment (docs/environment.md, "Parameters") ------
    enumeration!(param 104, "environment", params.environment, ENVIRONMENT_TYPE, environment_from_i32,
        "Source of the sun, flux and wind inputs: builtin (the physical environment at the aerobot's own time and position, evaluated in every right-hand side) or inputs (the FMU inputs, e.g. from an environment FMU)"),
    string!(param 105, "start_utc", params.site.start_utc, set_start_utc,
        "UTC date and time at time 0, ISO 8601 (Earth, built-in environment; Flight 2: 2022-07-16T12:45:00Z, sunrise at Black Rock)"),
    real!(param 106, "local_solar_time0", params.site.local_solar_time0, "h", _, [0.0, 24.0],
        "Local solar time at lon0 at time 0 (Venus, built-in environment; 18 h = local sunset, the paper's entry)"),
    real!(param 107, "ground_albedo", params.site.ground_albedo, "1", _, [0.0, 1.0],
        "Shortwave albedo of the ground (Earth, built-in environment; Black Rock playa)"),
    real!(param 108, "ground_emissivity", params.site.ground_emissivity, "1", _, [0.0, 1.0],
        "Infrared emissivity of the ground (Earth, built-in environment)"),
    real!(param 109, "T_ground_max", params.site.t_ground_max, "K", "degC", [0.0,],
        "Daily maximum of the ground skin temperature, at ground_peak_time (Earth, built-in environment)"),
    real!(param 114, "T_ground_min", params.site.t_ground_min, "K", "degC", [0.0,],
        "Daily minimum of the ground skin temperature, at sunrise (Earth, built-in environment)"),
    real!(param 119, "T_air_max", params.site.t_air_max, "K", "degC", [0.0,],
        "Daily maximum of the screen-level air temperature at the ground (Earth, built-in environment; July normal of the nearest published station)"),
    real!(param 126, "T_air_min", params.site.t_air_min, "K", "degC", [0.0,],
        "Daily minimum of the screen-level air temperature at the ground, just before sunrise (Earth, built-in environment)"),
    real!(param 127, "inversion_depth", params.site.inversion_depth, "m", _, [0.0,],
        "Depth of the night and dawn surface inversion over the ground (Earth, built-in environment)"),
    real!(param 115, "ground_peak_time", params.site.ground_peak_time, "h", _, [0.0, 24.0],
        "Local solar time of the warmest ground (Earth, built-in environment)"),
    real!(param 116, "T_dew_ground", params.site.t_dew_ground, "K", "degC", [173.0, 350.0],
        "Dew point of the air at the ground, sets the sky's infrared emissivity (Earth, built-in environment)"),
    real!(param 117, "vapour_scale_height", params.site.vapour_scale_height, "m", "km", [0.0,],
        "e-folding height of the water vapour pressure above the ground (Earth, built-in environment)"),
    real!(param 118, "wind_scale", params.site.wind_scale, "1", _, [,],
        "Multiplies the built-in Venus zonal and meridional wind profiles (Venus, built-in environment)"),
    real!(param 128, "wind_east_ref", params.site.wind_east_ref, "m/s", _, [,],
        "Eastward wind at wind_z_ref above the ground (Earth, built-in environment); on Venus added to the built-in profile"),
    real!(param 129, "wind_north_ref", params.site.wind_north_ref, "m/s", _, [,],
        "Northward wind at wind_z_ref above the ground (Earth, built-in environment); on Venus added to the built-in profile"),
    real!(param 134, "wind_up_ref", params.site.wind_up_ref, "m/s", _, [,],
        "Upward wind at every height (built-in environment)"),
    real!(param 137, "wind_up_rms", params.site.wind_up_rms, "m/s", _, [0.0,],
        "Rms of the stochastic vertical wind added to wind_up_ref at every height (built-in environment; 0 = none; VEGA balloons: about 1 m/s, downdrafts to 3.5 m/s)"),
    real!(param 138, "wind_up_time_scale", params.site.wind_up_time_scale, "s", _, [0.0,],
        "Integral autocorrelation time of the stochastic vertical wind (built-in environment)"),
    integer!(param 139, "wind_up_seed", params.site.wind_up_seed, [,],
        "Seed of the stochastic vertical wind's random stream (built-in environment): the wind is a function of the seed and the time alone"),
    real!(param 135, "wind_z_ref", params.site.wind_z_ref, "m", _, [0.0,],
        "Height above the ground where wind_east_ref and wind_north_ref hold (Earth, built-in environment)"),
    real!(param 136, "wind_shear_exponent", params.site.wind_shear_exponent, "1", _, [0.0, 1.0],
        "Power-law exponent of the horizontal wind with height (Earth, built-in environment; 0 = the same wind at every height, 1/7 = neutral open terrain)"),
    // --- parameters: geometry (paper Section II.A, Eq. 6 appendix) ----------------------
    real!(param 110, "R_SP", params.r_sp, "m", _, [0.0,],
        "Radius of the inner superpressure (SP) helium sphere"),
    real!(param 111, "R_ZP_top", params.r_zp_top, "m", _, [0.0,],
        "Radius of the upper sphere of the fully inflated zero-pressure (ZP) envelope (sphere-cone-sphere)"),
    real!(param 112, "R_ZP_bottom", params.r_zp_bottom, "m", _, [0.0,],
        "Radius of the lower sphere of the fully inflated ZP envelope (equal to R_SP when the ZP base wraps the SP)"),
    real!(param 113, "cone_half_angle", params.cone_half_angle, "rad", "deg", [0.0, std::f64::consts::FRAC_PI_2],
        "Half-angle of the ZP cone tangent to both spheres (a 60-degree sphere-cone-sphere has 30 degrees)"),
    // --- parameters: masses -------------------------------------------------------------
    real!(param 120, "m_payload", params.m_payload, "kg", _, [0.0,],
        "Payload hanging below the balloon (Nevada: BCM 19.5 kg + gondola 7.0 kg)"),
    real!(param 121, "areal_density_ZP", params.areal_density_zp, "kg/m2", "g/m2", [0.0,],
        "Areal density of the ZP film (metalised Teflon/Kapton bilaminate)"),
    real!(param 122, "areal_density_SP", params.areal_density_sp, "kg/m2", "g/m2", [0.0,],
        "Areal density of the SP envelope (Vectran weave with urethane bladder)"),
    real!(param 123, "m_fittings", params.m_fittings, "kg", _, [0.0,],
        "Fittings, poppet and load tapes, hanging at the base with the payload (Nevada prototype: films + fittings = the 21.3 kg balloon system)"),
    real!(param 124, "c_ZP", params.c_zp, "J/(kg.K)", _, [0.0,],
        "Specific heat of the ZP film (thermal mass of envelope nodes 1, 3, 4)"),
    real!(param 125, "c_SP", params.c_sp, "J/(kg.K)", _, [0.0,],
        "Specific heat of the SP film (thermal mass of envelope node 2)"),
    // --- parameters: optical (paper Eqs. 20-22) ---------------------------------------
    real!(param 130, "alpha_ZP", params.alpha_zp, "1", _, [0.0, 1.0],
        "Solar absorptivity of the ZP film (Nevada prototype film: measured 0.08)"),
    real!(param 131, "eps_ZP", params.eps_zp, "1", _, [0.0, 1.0],
        "Infrared emissivity of the ZP film (Nevada prototype film: measured 0.52)"),
    real!(param 132, "eps_SP", params.eps_sp, "1", _, [0.0, 1.0],
        "Infrared emissivity of the SP envelope"),
    real!(param 133, "gas_ir_emissivity", params.gas_ir_emissivity, "1", _, [0.0, 1.0],
        "Infrared emissivity of the helium gas nodes in Eq. 20 (0: helium is transparent in the infrared)"),
    // --- parameters: heat transfer (paper Eqs. 23-25) ---------------------------------
    real!(param 140, "convection_scale", params.convection_scale, "1", _, [0.0,],
        "Multiplies every convective heat-transfer coefficient, inside and outside (1 = the correlations as written; the knob to tune first)"),
    enumeration!(param 141, "external_convection", params.external_convection,
        EXTERNAL_CONVECTION_TYPE, external_convection_from_i32,
        "External convection relation: forced (paper Eq. 25) or the larger of forced and natural convection (Churchill's full-range sphere law, valid at the envelope's Rayleigh numbers)"),
    // --- parameters: aerodynamics (paper Section III.B.3, Eqs. 9-11) -------------------
    real!(param 150, "Cd_top", params.cd_top, "1", _, [0.0,],
        "Drag coefficient for vertical motion, on the area projected from above A_top (paper Eq. 10)"),
    real!(param 151, "Cd_side", params.cd_side, "1", _, [0.0,],
        "Drag coefficient for horizontal motion, on the silhouette area A_side (paper Eq. 10)"),
    real!(param 152, "Cm", params.cm, "1", _, [0.0,],
        "Virtual (added) mass coefficient: added mass = Cm rho_atm V (paper Eq. 11)"),
    // --- parameters: gas transfer (paper Eqs. 3-5, Table 2) ----------------------------
    real!(param 160, "V_dot_pump", params.v_dot_pump, "m3/s", "L/min", [0.0,],
        "Rated volume flow of the pump at pump_cmd = 1, drawn from the ZP gas (paper Eq. 3)"),
    real!(param 161, "d_vent", params.d_vent, "m", _, [0.0,],
        "Vent orifice diameter (Nevada prototype: 7 mm, paper Table 2)"),
    real!(param 162, "Cd_vent", params.cd_vent, "1", _, [0.0, 1.0],
        "Discharge coefficient of the vent orifice (paper Eq. 4)"),
    real!(param 163, "dP_vent_linear", params.dp_vent_linear, "Pa", _, [0.0,],
        "Below this SP-ZP pressure difference the vent flow is linear in the difference instead of its square root, so the integrator never sees an infinite slope"),
    real!(param 164, "dP_SP_max", params.dp_sp_max, "Pa", "kPa", [0.0,],
        "Rated SP gauge pressure; above it the sp_overpressure flag is raised (Nevada prototype: proof test 14 kPa)"),
    real!(param 165, "dP_ZP_max", params.dp_zp_max, "Pa", "kPa", [0.0,],
        "Rated ZP superpressure, T_rated / R_ZP_top: the cone's hoop tension where it meets the upper sphere reaches the film's rated tension; above it the zp_overpressure flag is raised (Nevada: 25 um Kapton at yield, 690 Pa)"),
    real!(param 166, "dP_pump_shutoff", params.dp_pump_shutoff, "Pa", "kPa", [0.0,],
        "Pump shut-off head: the pump delivers V_dot_pump (paper Eq. 3) up to dP_SP_max and stalls smoothly to nothing at this SP-over-ZP pressure rise, so a held pump command saturates the SP; must lie above dP_SP_max (approximation for the prototype's diaphragm pumps, docs/robustness.md)"),
    real!(param 167, "sp_burst_factor", params.sp_burst_factor, "1", _, [1.0,],
        "The SP bursts (terminal event: fmi2Discard, fmi2Terminated) when its gauge pressure exceeds sp_burst_factor * dP_SP_max (default 61/14: an identical SP held 61 kPa, paper Section II.A)"),
    // --- parameters: initial conditions ----------------------------------------------
    enumeration!(param 175, "thermal_init", params.thermal_init, THERMAL_INIT_TYPE, thermal_init_from_i32,
        "Node temperatures at release: equilibrium (the steady state of the six-node thermal network in the environment at the start, at rest; the balloon has sat inflated on the pad) or air (every node at the air temperature)"),
    real!(param 170, "z0", params.z0, "m", "km", [,],
        "Altitude at release (above the reference surface: sea level on Earth, 6051.8 km radius on Venus)"),
    real!(param 171, "free_lift0", params.free_lift0, "kg", _, [,],
        "Free lift at release: buoyancy minus total weight, in kg; sets the ZP helium mass (how operators trim a balloon)"),
    real!(param 172, "dP_SP0", params.dp_sp0, "Pa", "kPa", [,],
        "SP gauge pressure at release against the ZP gas; sets the SP helium mass"),
    real!(param 173, "lat0", params.lat0, "deg", _, [-90.0, 90.0],
        "Latitude at release"),
    real!(param 174, "lon0", params.site.lon0, "deg", _, [-360.0, 360.0],
        "Longitude at release (east positive)"),
    // --- parameters: numerics -----------------------------------------------------------
    real!(param 190, "rtol", params.rtol, "1", _, [1e-12, 0.1],
        "Relative tolerance of the internal adaptive Dormand-Prince 5(4) integrator"),
    real!(param 191, "h_max", params.h_max, "s", _, [0.0,],
        "Largest internal integrator step: bounds how far a step reaches past a communication point, so a short envelope mode change is not stepped over"),
    // --- outputs: motion --------------------------------------------------------------
    real!(output 200, "z", outputs.z, "m", "km", "Altitude (sea level on Earth, 6051.8 km radius on Venus)"),
    real!(output 201, "v_z", outputs.v_z, "m/s", _, "Vertical velocity, upward positive"),
    real!(output 202, "lat", outputs.lat, "deg", _, "Latitude"),
    real!(output 203, "lon", outputs.lon, "deg", _, "Longitude, east positive"),
    real!(output 204, "v_east", outputs.v_east, "m/s", _, "Eastward ground velocity"),
    real!(output 205, "v_north", outputs.v_north, "m/s", _, "Northward ground velocity"),
    real!(output 206, "local_solar_time", outputs.local_solar_time, "h", _,
        "Local solar time at the aerobot, 0-24 h, 12 h = solar noon (the site's clock at the aerobot's time and position, with either environment source)"),
    // --- outputs: temperatures (paper Eqs. 12-19; nodes as in docs/requirements.md section 3) --------
    real!(output 210, "T1", outputs.t1, "K", "degC",
        "Temperature of envelope node 1: the bottom, where the ZP film lies on the SP (borders SP gas and the outside)"),
    real!(output 211, "T2", outputs.t2, "K", "degC", "Temperature of envelope node 2: the SP film inside the ZP gas"),
    real!(output 212, "T3", outputs.t3, "K", "degC",
        "Temperature of envelope node 3: the ZP film's side, from node 1 up to the widest radius"),
    real!(output 213, "T4", outputs.t4, "K", "degC",
        "Temperature of envelope node 4: the ZP film above the widest radius (faces sky and sun)"),
    real!(output 214, "T_ZP", outputs.t_zp, "K", "degC", "Temperature of the helium in the ZP envelope (outside the SP)"),
    real!(output 215, "T_SP", outputs.t_sp, "K", "degC", "Temperature of the helium in the SP sphere"),
    // --- outputs: gas -------------------------------------------------------------------
    real!(output 220, "m_ZP", outputs.m_zp, "kg", _, "Helium mass in the ZP envelope"),
    real!(output 221, "m_SP", outputs.m_sp, "kg", _, "Helium mass in the SP sphere"),
    real!(output 222, "P_SP", outputs.p_sp, "Pa", "kPa", "Absolute pressure of the SP helium"),
    real!(output 223, "dP_SP", outputs.dp_sp, "Pa", "kPa", "SP gauge pressure against the ZP gas"),
    real!(output 226, "dP_ZP", outputs.dp_zp, "Pa", "kPa",
        "ZP superpressure: ZP gas minus atmosphere at the aerobot's altitude, the ZP's base (zero while the ZP is slack)"),
    real!(output 227, "dP_SP_atm", outputs.dp_sp_atm, "Pa", "kPa", "SP gauge pressure against the atmosphere (the SP film's load with a full ZP)"),
    real!(output 224, "V_ZP", outputs.v_zp, "m3", _, "Volume of the ZP helium (outside the SP)"),
    real!(output 225, "V_total", outputs.v_total, "m3", _, "Displaced volume V_ZP + V_SP (the buoyant volume of paper Eq. 1)"),
    // --- outputs: atmosphere at the aerobot -------------------------------------------
    real!(output 230, "P_atm", outputs.p_atm, "Pa", "kPa", "Ambient pressure at the aerobot"),
    real!(output 231, "T_atm", outputs.t_atm, "K", "degC", "Ambient temperature at the aerobot"),
    real!(output 232, "rho_atm", outputs.rho_atm, "kg/m3", _, "Ambient density at the aerobot"),
    // --- outputs: forces --------------------------------------------------------------
    real!(output 240, "free_lift", outputs.free_lift, "kg", _, "Free lift: buoyancy minus total weight, expressed in kg (positive = rising when at rest)"),
    real!(output 241, "F_buoyancy", outputs.f_buoyancy, "N", _, "Buoyancy force rho_atm V_total g (paper Eq. 1)"),
    real!(output 242, "F_drag_z", outputs.f_drag_z, "N", _, "Vertical aerodynamic drag force, upward positive (paper Eqs. 9-10)"),
    // --- outputs: gas transfer (paper Eqs. 3-5) --------------------------------------
    real!(output 250, "mdot_pump", outputs.mdot_pump, "kg/s", "g/s", "Helium mass flow pumped from the ZP into the SP"),
    real!(output 251, "mdot_vent", outputs.mdot_vent, "kg/s", "g/s", "Helium mass flow vented from the SP into the ZP"),
    real!(output 252, "pump_power", outputs.pump_power, "W", _, "Pump power: adiabatic compression work rate of the pumped helium (paper Eq. 17)"),
    real!(output 253, "pump_energy", outputs.pump_energy, "J", "Wh", "Pump energy used since the start of the simulation"),
    // --- outputs: shape (paper Eqs. 6-8) ----------------------------------------------
    real!(output 260, "A_top", outputs.a_top, "m2", _, "Area of the balloon projected from above (vertical drag area)"),
    real!(output 261, "A_side", outputs.a_side, "m2", _, "Silhouette area of the balloon seen from the side (horizontal drag area)"),
    enumeration!(output 262, "shape_regime", outputs.shape_regime, SHAPE_REGIME_TYPE,
        "Regime of the envelope's shape: full (fabricated geometry), slack (the paper's Eqs. 6-8), transition (between slack and necked, where both exist), necked (SP wrapped, film collapsed into a column, gas bubble on top) or stand_in (no shape of the model for this load and fill: an interpolation of the nearest shapes)"),
    // --- outputs: outside heat transfer (paper Eq. 25; docs/model.md) -------------------
    real!(output 270, "h_ext", outputs.h_ext, "W/(m2.K)", _,
        "Outside convective heat-transfer coefficient of node 4 (the ZP film above the widest radius), convection_scale included: forced (paper Eq. 25) or the larger of that and Churchill's full-range natural convection, per external_convection"),
    real!(output 271, "Ra_ext", outputs.ra_ext, "1", _,
        "Rayleigh number of the air on the outer length (the widest diameter) with node 4's temperature difference to the air"),
    real!(output 272, "Re_ext", outputs.re_ext, "1", _,
        "Reynolds number of the air speed relative to the aerobot on the outer length (the widest diameter)"),
    // --- outputs: envelope limits (docs/requirements.md section 3) ------------------------------------
    boolean!(output 280, "zp_full", outputs.zp_full,
        "The ZP envelope is fully inflated: its volume is capped and it holds superpressure"),
    boolean!(output 281, "sp_slack", outputs.sp_slack,
        "The SP is below the ZP pressure and has gone slack (its volume shrinks instead of holding a negative gauge pressure)"),
    boolean!(output 282, "sp_overpressure", outputs.sp_overpressure,
        "The SP gauge pressure exceeds its rated limit dP_SP_max"),
    boolean!(output 284, "zp_overpressure", outputs.zp_overpressure,
        "The ZP superpressure dP_ZP exceeds its rated limit dP_ZP_max"),
    boolean!(output 283, "on_ground", outputs.on_ground,
        "The aerobot rests on the ground at z_ground"),
    boolean!(output 285, "pump_stalled", outputs.pump_stalled,
        "The pump is commanded but works against at least 90 % of its shut-off head dP_pump_shutoff (it delivers under a tenth of its commanded flow)"),
    boolean!(output 287, "zp_exhausted", outputs.zp_exhausted,
        "The pump has drawn the ZP's helium (nearly) empty and starves: it delivers only what is left (under a minute of its flow)"),
    boolean!(output 288, "sun_up", outputs.sun_up,
        "The sun is above the horizon at the aerobot (sun_zenith < pi/2): its direct irradiance is on; the built-in environment's sunrise and sunset are logged"),
    boolean!(output 286, "sp_burst", outputs.sp_burst,
        "The SP burst: its gauge pressure passed sp_burst_factor * dP_SP_max; the step returned fmi2Discard with fmi2Terminated and the outputs stay at the burst"),
];

model_description::table_functions!(TABLE: ModelValues, "aerobot FMU");

/// No output depends directly on an input (`ModelStructure/Outputs`, `dependencies=""`):
/// the outputs at a communication point are the simulation's state there, and an input set
/// after it (a command, an environment input) acts through the next `fmi2DoStep`, which
/// holds it over the step. So `z` and `dP_SP`, which a controller reads, are not fed
/// through from its commands: no algebraic loop between the two.
pub const FEEDTHROUGH: Feedthrough = Feedthrough::None;

/// The enumeration types of the table.
pub fn enumerations() -> Vec<EnumerationType> {
    vec![
        EnumerationType::new(
            PLANET_TYPE,
            &[
                ("Earth", Planet::Earth as i32, "Earth: US Standard Atmosphere 1976, air"),
                ("Venus", Planet::Venus as i32, "Venus: VIRA reference atmosphere, CO2/N2"),
            ],
        ),
        EnumerationType::new(
            EXTERNAL_CONVECTION_TYPE,
            &[
                ("forced", ExternalConvection::Forced as i32, "Forced convection only (paper Eq. 25)"),
                (
                    "max",
                    ExternalConvection::Max as i32,
                    "The larger of forced and natural convection (Churchill's full-range sphere law)",
                ),
            ],
        ),
        EnumerationType::new(
            ENVIRONMENT_TYPE,
            &[
                (
                    "builtin",
                    EnvironmentSource::Builtin as i32,
                    "The built-in physical environment at the aerobot's time and position",
                ),
                ("inputs", EnvironmentSource::Inputs as i32, "The FMU inputs (an environment FMU, measured data)"),
            ],
        ),
        EnumerationType::new(
            THERMAL_INIT_TYPE,
            &[
                (
                    "equilibrium",
                    ThermalInit::Equilibrium as i32,
                    "The thermal steady state in the environment at the start",
                ),
                ("air", ThermalInit::Air as i32, "Every node at the air temperature"),
            ],
        ),
        EnumerationType::new(
            SHAPE_REGIME_TYPE,
            &[
                ("full", ShapeRegime::Full as i32, "The ZP is fully inflated: the fabricated geometry"),
                ("slack", ShapeRegime::Slack as i32, "The paper's slack shape (Eqs. 6-8)"),
                (
                    "transition",
                    ShapeRegime::Transition as i32,
                    "Between the slack and the necked shapes, where both exist",
                ),
                (
                    "necked",
                    ShapeRegime::Necked as i32,
                    "SP wrapped in the ZP film, the film above it collapsed into a column, the gas in a bubble on top",
                ),
                (
                    "stand_in",
                    ShapeRegime::StandIn as i32,
                    "No shape of the model for this load and fill: an interpolation of the nearest shapes",
                ),
            ],
        ),
    ]
}

/// The model's own log category: envelope-limit events and integrator restarts.
pub const LOG_EVENTS: &str = "logEvents";

/// The aerobot model's own log categories, beyond the fmi2 layer's (what the binary's
/// `Fmi2Model::log_categories` returns and the XML lists).
pub const MODEL_LOG_CATEGORIES: &[LogCategory] = &[LogCategory {
    name: LOG_EVENTS,
    description: "Envelope-limit flags raised or cleared (ZP full, SP slack, SP overpressure, \
ground contact, pump stalled, ZP exhausted, SP burst, sunrise and sunset) and integrator restarts",
}];

/// Every log category of the FMU: the fmi2 layer's, then the model's.
pub fn log_categories() -> Vec<LogCategory> {
    model_description::with_layer_log_categories(MODEL_LOG_CATEGORIES)
}

const MODEL_DESCRIPTION_TEXT: &str = "FLOATS thermo-mechanical flight model of JPL's \
variable-altitude balloon-in-balloon aerobot (zero-pressure outer envelope, superpressure \
inner helium sphere, helium pumped and vented between them), after Izraelevitz et al., \
J. Aircraft 2025";

/// The aerobot's model description with start values (and tolerance) from `values`, the
/// standard default experiment, and the GUID of [`guid`].
pub fn description(values: &ModelValues) -> ModelDescription {
    let experiment = (DEFAULT_STOP_TIME, DEFAULT_STEP_SIZE, values.params.rtol);
    ModelDescription::new("aerobot", MODEL_DESCRIPTION_TEXT, variables(values), experiment)
        .with_log_categories(MODEL_LOG_CATEGORIES)
        .with_enumerations(enumerations())
        .with_feedthrough(FEEDTHROUGH)
        .with_guid()
}

/// The FMU's GUID for these values: the SHA-256 of the generated modelDescription.xml
/// with an empty guid, as `{8-4-4-4-12}`. It covers every variable, value reference,
/// type, unit and start value, so the binary (which calls this with the values it loaded
/// from `resources/preset.toml`) and the XML agree exactly when the GUIDs match. The
/// preset's name and default experiment (see [`preset_description`]) are presentation
/// and do not enter it.
pub fn guid(values: &ModelValues) -> String {
    description(values).guid
}

// --- design-point presets -------------------------------------------------------------
// The format is `aerobot_physics::preset`; what this crate adds is the table's checks.

/// Checks every settable Real of `values` against the table (finite, within min/max).
/// The message names the FMU variable and the preset key.
pub fn validate(values: &ModelValues) -> Result<(), String> {
    for e in TABLE.iter().filter(|e| e.settable()) {
        if let Value::Real(x) = e.get(values) {
            e.check_real(x).map_err(|m| format!("{m} (preset key {})", e.path))?;
        }
    }
    Ok(())
}

/// Parses a preset ([`Preset::from_toml`]) and checks its values against the table. An
/// unknown key, a wrong type or a value outside the table's range is an error naming it.
pub fn parse_preset(toml_text: &str) -> Result<Preset, String> {
    let preset = Preset::from_toml(toml_text)?;
    validate(&preset.values).map_err(|e| format!("preset: {e}"))?;
    Ok(preset)
}

/// The values of a preset (what `fmu-build` bakes into the FMU's start values,
/// `fmi2::start_values`, which the binary checks with [`validate`]).
pub fn load_preset(toml_text: &str) -> Result<ModelValues, String> {
    parse_preset(toml_text).map(|p| p.values)
}

/// The model description of a preset's FMU: [`description`] of its values, with the
/// preset's default experiment and its name and description in the description text. The
/// GUID is [`guid`] of the values.
pub fn preset_description(preset: &Preset) -> ModelDescription {
    let mut md = description(&preset.values).with_design_point(&preset.name, &preset.description);
    if let Some(x) = preset.default_experiment {
        if let Some(stop) = x.stop_time {
            md.default_experiment.stop_time = stop;
        }
        if let Some(step) = x.step_size {
            md.default_experiment.step_size = step;
        }
    }
    md
}
