//! The environment FMU's variable table: every variable of `environment.fmu` declared once.
//!
//! The binary's `fmi2Get*`/`fmi2Set*` dispatch, `modelDescription.xml`, the variable table of
//! `documentation/index.html`, the presets and the tests all read [`table`]. Start values
//! are read through each entry's accessor from an [`EnvValues`]: the parameters are
//! `environment_physics::Params::nevada()` (or `venus()`), the position is the aerobot's
//! release point (`aerobot_physics::Params::nevada()`'s `z0`, `lat0`, `lon0`), so every
//! default lives once, where the physics declares it.
//!
//! The outputs are the aerobot FMU's environment inputs, one to one, with their units and
//! meanings (docs/environment-fmu.md): a master connects `E_solar_direct` to
//! `E_solar_direct`, `E_solar_down` to `E_solar_down`, `P_atm` to `P_atm_in`, and so on;
//! `sun_zenith` is the sun's geometric zenith angle.
//!
//! Value references are explicit and never reused: inputs 1-99, parameters 100-199,
//! outputs 200-299.

use aerobot_variables::{planet_from_i32, PLANET_TYPE};
use environment_physics::{Params, Sample};
use model_description::{boolean, enumeration, integer, real, string};
use model_description::{Entry, EnumerationType, Feedthrough, LogCategory, ModelDescription, Value};

pub use model_description::GENERATION_TOOL;

/// The default experiment: one Earth day (the Nevada diurnal cycle), a sample a minute.
pub const DEFAULT_STOP_TIME: f64 = 86_400.0;
pub const DEFAULT_STEP_SIZE: f64 = 60.0;

/// The position the environment is evaluated at (the FMU's inputs: the aerobot's outputs
/// of the same names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Position {
    /// Altitude [m] (sea level on Earth, 6051.8 km radius on Venus).
    pub z: f64,
    /// Latitude [deg north].
    pub lat: f64,
    /// Longitude [deg east].
    pub lon: f64,
}

impl Position {
    /// The aerobot's release point of its Nevada defaults (Flight 2 at Black Rock).
    pub fn nevada() -> Self {
        let a = aerobot_physics::Params::nevada();
        Self { z: a.z0, lat: a.lat0, lon: a.site.lon0 }
    }
}

/// The FMU's outputs: the aerobot's environment inputs, plus the sun as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    /// The aerobot's `E_solar_direct`, `sun_zenith` and `E_solar_down`: the direct beam,
    /// the sun's geometric zenith angle and the diffuse sky light.
    pub e_solar_direct: f64,
    pub sun_zenith: f64,
    pub e_solar_down: f64,
    pub e_solar_up: f64,
    pub e_ir_up: f64,
    pub e_ir_down: f64,
    pub wind_east: f64,
    pub wind_north: f64,
    pub wind_up: f64,
    pub p_atm: f64,
    pub t_atm: f64,
    pub dtdz_atm: f64,
    pub local_solar_time: f64,
    /// The input `z` lies below the ground (`z_ground`, Earth): the outputs are the
    /// environment at the ground (docs/environment-fmu.md, "Altitudes").
    pub below_ground: bool,
}

impl Outputs {
    /// The outputs for one environment sample (`below_ground` false: the binding sets it).
    pub fn of(s: &Sample) -> Self {
        Self {
            e_solar_direct: s.e_solar_direct,
            sun_zenith: s.sun_zenith,
            e_solar_down: s.e_solar_down,
            e_solar_up: s.e_solar_up,
            e_ir_up: s.e_ir_up,
            e_ir_down: s.e_ir_down,
            wind_east: s.wind_east,
            wind_north: s.wind_north,
            wind_up: s.wind_up,
            p_atm: s.p_atm,
            t_atm: s.t_atm,
            dtdz_atm: s.lapse_rate,
            local_solar_time: s.local_solar_time,
            below_ground: false,
        }
    }
}

/// Every value of an environment FMU instance.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvValues {
    pub params: Params,
    pub inputs: Position,
    pub outputs: Outputs,
}

impl Default for EnvValues {
    /// Nevada: Flight 2's environment at the aerobot's release point.
    fn default() -> Self {
        Self { params: Params::nevada(), inputs: Position::nevada(), outputs: Outputs::default() }
    }
}

/// `start_utc` is parsed when it is set, so a malformed date is refused by
/// `fmi2SetString` with its value (the parser says what is wrong).
fn set_start_utc(v: &mut EnvValues, x: &str) -> Result<(), String> {
    environment_physics::time::parse_iso8601(x).map_err(|e| {
        format!(
            "start_utc = {x:?} is not an ISO 8601 UTC date-time (e.g. \"2022-07-16T12:45:00Z\"): {}",
            e.reason
        )
    })?;
    v.params.start_utc = x.to_string();
    Ok(())
}

// One line per Real variable (`model_description::declare`): value reference, FMU name,
// field path in EnvValues, unit, display unit (`_` for none), description.
/// The table, in declaration order (the order of ModelVariables and of the docs).
/// Parameter ranges are checked where the physics is built (`Environment::new`, at
/// `fmi2ExitInitializationMode`, with a message naming the parameter and its value).
/// `z`'s min and max are the planet's atmosphere's altitudes ([`z_range`]), set by
/// [`description`] for the preset's planet.
static TABLE: [Entry<EnvValues>; 41] = [
    // --- inputs: the aerobot's position (its outputs of the same names) -------------
    real!(input 1, "z", inputs.z, "m", "km",
        "Altitude of the aerobot (sea level on Earth, 6051.8 km radius on Venus): the aerobot's output z; min and max are where the planet's atmosphere ends (US 1976 -5..86 km, VIRA 0..100 km); below z_ground (Earth) the environment at the ground, below_ground raised"),
    real!(input 2, "lat", inputs.lat, "deg", _, [-90.0, 90.0], "Latitude of the aerobot: the aerobot's output lat"),
    real!(input 3, "lon", inputs.lon, "deg", _,
        "Longitude of the aerobot, east positive: the aerobot's output lon"),
    // --- parameters (docs/environment.md, "Parameters") ----------------------------
    enumeration!(param 100, "planet", params.planet, PLANET_TYPE, planet_from_i32,
        "Planet: Earth (NOAA sun, clear sky, US 1976 atmosphere) or Venus (VIRA, cloud-level diffuse fluxes, super-rotating wind)"),
    real!(param 101, "T_offset", params.t_offset, "K", _,
        "Temperature offset added to the built-in atmosphere (paper Table 1 uses +20 K for Nevada)"),
    string!(param 102, "start_utc", params.start_utc, set_start_utc,
        "UTC date and time at time 0, ISO 8601 (e.g. 2022-07-16T12:45:00Z, sunrise at Black Rock on Flight 2); used on Earth"),
    real!(param 103, "local_solar_time0", params.local_solar_time0, "h", _,
        "Local solar time at the input lon at time 0 (0-24 h; 18 h = local sunset); used on Venus"),
    real!(param 104, "z_ground", params.z_ground, "m", "km",
        "Ground elevation (Black Rock playa 1.3 km): where the ground reflects and emits (Earth)"),
    real!(param 105, "ground_albedo", params.ground_albedo, "1", _,
        "Ground shortwave albedo, 0-1 (Black Rock playa, docs/environment.md); Earth"),
    real!(param 106, "ground_emissivity", params.ground_emissivity, "1", _,
        "Ground infrared emissivity, 0-1; Earth"),
    real!(param 107, "T_ground_max", params.t_ground_max, "K", "degC",
        "Daily maximum of the ground skin temperature, at ground_peak_time; Earth"),
    real!(param 108, "T_ground_min", params.t_ground_min, "K", "degC",
        "Daily minimum of the ground skin temperature, at sunrise; Earth"),
    real!(param 118, "T_air_max", params.t_air_max, "K", "degC",
        "Daily maximum of the screen-level air temperature at the ground (July normal of the nearest published station); Earth"),
    real!(param 119, "T_air_min", params.t_air_min, "K", "degC",
        "Daily minimum of the screen-level air temperature at the ground, just before sunrise; Earth"),
    real!(param 120, "inversion_depth", params.inversion_depth, "m", _,
        "Depth of the night and dawn surface inversion over the ground; Earth"),
    real!(param 109, "ground_peak_time", params.ground_peak_time, "h", _,
        "Local solar time of the warmest ground (0-24 h); Earth"),
    real!(param 110, "T_dew_ground", params.t_dew_ground, "K", "degC",
        "Dew point of the air at the ground (sets the water vapour of the clear-sky longwave); Earth"),
    real!(param 111, "vapour_scale_height", params.vapour_scale_height, "m", "km",
        "e-folding height of the water vapour pressure above the ground; Earth"),
    real!(param 112, "wind_east_ref", params.wind_east_ref, "m/s", _,
        "Eastward wind at wind_z_ref above the ground (Earth); on Venus added to the built-in profile"),
    real!(param 113, "wind_north_ref", params.wind_north_ref, "m/s", _,
        "Northward wind at wind_z_ref above the ground (Earth); on Venus added to the built-in profile"),
    real!(param 114, "wind_up_ref", params.wind_up_ref, "m/s", _, "Upward wind, at every height"),
    real!(param 115, "wind_z_ref", params.wind_z_ref, "m", _,
        "Height above the ground where wind_east_ref and wind_north_ref hold; Earth"),
    real!(param 116, "wind_shear_exponent", params.wind_shear_exponent, "1", _,
        "Power-law exponent of the horizontal wind with height, 0-1 (0 = constant wind, 1/7 = neutral open terrain); Earth"),
    real!(param 117, "wind_scale", params.wind_scale, "1", _,
        "Multiplies the Venus zonal and meridional wind profiles; Venus"),
    real!(param 121, "wind_up_rms", params.wind_up_rms, "m/s", _, [0.0,],
        "Rms of the stochastic vertical wind added to wind_up_ref at every height (0 = none; VEGA balloons: about 1 m/s, downdrafts to 3.5 m/s)"),
    real!(param 122, "wind_up_time_scale", params.wind_up_time_scale, "s", _, [0.0,],
        "Integral autocorrelation time of the stochastic vertical wind"),
    integer!(param 123, "wind_up_seed", params.wind_up_seed, [,],
        "Seed of the stochastic vertical wind's random stream: the wind is a function of the seed and the time alone"),
    // --- outputs: the aerobot's environment inputs, one to one -------------------------
    real!(output 200, "E_solar_direct", outputs.e_solar_direct, "W/m2", _,
        "Direct solar beam normal to the sun (the aerobot's input E_solar_direct); 0 at night, 0 on Venus (the paper applies its sunlight as diffuse)"),
    real!(output 201, "E_solar_up", outputs.e_solar_up, "W/m2", _,
        "Upwelling solar irradiance reflected by the ground or scattered up by the clouds below, diffuse (the aerobot's input E_solar_up)"),
    real!(output 202, "E_ir_up", outputs.e_ir_up, "W/m2", _,
        "Upwelling infrared irradiance from the ground or clouds below (the aerobot's input E_ir_up)"),
    real!(output 203, "E_ir_down", outputs.e_ir_down, "W/m2", _,
        "Downwelling infrared irradiance from the sky above (the aerobot's input E_ir_down)"),
    real!(output 204, "sun_zenith", outputs.sun_zenith, "rad", "deg",
        "The sun's geometric zenith angle at the aerobot (the aerobot's input sun_zenith); above pi/2 the sun is below the horizon"),
    real!(output 205, "wind_east", outputs.wind_east, "m/s", _,
        "Eastward wind at the aerobot (the aerobot's input wind_east)"),
    real!(output 206, "wind_north", outputs.wind_north, "m/s", _,
        "Northward wind at the aerobot (the aerobot's input wind_north)"),
    real!(output 207, "wind_up", outputs.wind_up, "m/s", _,
        "Upward wind at the aerobot (the aerobot's input wind_up)"),
    real!(output 208, "P_atm", outputs.p_atm, "Pa", "kPa",
        "Ambient pressure at the aerobot (the aerobot's input P_atm_in)"),
    real!(output 209, "T_atm", outputs.t_atm, "K", "degC",
        "Ambient temperature at the aerobot (the aerobot's input T_atm_in)"),
    real!(output 210, "dTdz_atm", outputs.dtdz_atm, "K/m", "K/km",
        "Vertical temperature gradient dT/dz at the aerobot (the aerobot's input dTdz_atm_in)"),
    real!(output 211, "local_solar_time", outputs.local_solar_time, "h", _,
        "Local (apparent) solar time at the aerobot's longitude, 0-24 h"),
    real!(output 212, "E_solar_down", outputs.e_solar_down, "W/m2", _,
        "Diffuse downwelling solar irradiance on a horizontal surface (the aerobot's input E_solar_down)"),
    boolean!(output 213, "below_ground", outputs.below_ground,
        "The input z is below the ground z_ground (Earth): the outputs are the environment at the ground (a master's connector that starts at 0 before the first exchange); logged once when it rises"),
];

/// The altitudes [m] the environment of `planet` answers at, ends included: its built-in
/// atmosphere's range (`Atmosphere::altitude_range`), the declared min and max of `z`.
pub fn z_range(planet: aerobot_physics::Planet) -> (f64, f64) {
    aerobot_physics::atmosphere::Atmosphere::built_in(planet, 0.0).altitude_range()
}

model_description::table_functions!(TABLE: EnvValues, "environment FMU");

/// No output depends directly on an input (`ModelStructure/Outputs`, `dependencies=""`):
/// after initialization the outputs change only in `fmi2DoStep`, which evaluates them at
/// the step's end for the position set before it; a position set after a communication
/// point is read by the next step. (In initialization mode they follow the inputs: the
/// initial unknowns keep the standard's "depends on every known".)
pub const FEEDTHROUGH: Feedthrough = Feedthrough::None;

/// The enumeration types: the aerobot's `Planet`, so that masters connect the same type.
pub fn enumerations() -> Vec<EnumerationType> {
    aerobot_variables::enumerations().into_iter().filter(|t| t.name == PLANET_TYPE).collect()
}

/// The environment FMU's own log category.
pub const LOG_EVENTS: &str = "logEvents";

/// The model's log categories, beyond the fmi2 layer's.
pub const MODEL_LOG_CATEGORIES: &[LogCategory] =
    &[LogCategory { name: LOG_EVENTS, description: "The environment built at initialization" }];

/// Every log category of the FMU: the fmi2 layer's, then the model's.
pub fn log_categories() -> Vec<LogCategory> {
    model_description::with_layer_log_categories(MODEL_LOG_CATEGORIES)
}

const MODEL_DESCRIPTION_TEXT: &str = "Physical environment of the FLOATS Venus aerobot model \
(sun, solar and infrared fluxes, wind, atmosphere, local solar time) on Earth and Venus at \
a position and time; its outputs are the aerobot FMU's environment inputs";

/// A design point: a name, a description and the start values.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    pub name: String,
    pub description: String,
    pub values: EnvValues,
}

/// The model description with start values from `preset`, the GUID (the SHA-256 of the
/// generated XML with an empty GUID, so the binary, which computes it from the preset it
/// loaded, and the XML agree exactly when the GUIDs match), and the preset's name and
/// description in the description text (not in the GUID, as the aerobot's).
pub fn description(preset: &Preset) -> ModelDescription {
    let mut variables = variables(&preset.values);
    let (z_min, z_max) = z_range(preset.values.params.planet);
    for v in variables.iter_mut().filter(|v| v.name == "z") {
        (v.min, v.max) = (Some(z_min), Some(z_max));
    }
    // Nothing is integrated (tolerance 1e-6): the outputs are exact functions of time and inputs.
    let experiment = (DEFAULT_STOP_TIME, DEFAULT_STEP_SIZE, 1e-6);
    ModelDescription::new("environment", MODEL_DESCRIPTION_TEXT, variables, experiment)
        .with_log_categories(MODEL_LOG_CATEGORIES)
        .with_enumerations(enumerations())
        .with_feedthrough(FEEDTHROUGH)
        .with_guid()
        .with_design_point(&preset.name, &preset.description)
}

/// The Nevada preset (the FMU's built-in defaults): Flight 2.
pub fn nevada() -> Preset {
    Preset {
        name: String::new(),
        description: "Flight 2: Black Rock desert (40.87 N, 119.06 W, ground 1.3 km), 16 July 2022 \
from sunrise (12:45 UTC)"
            .into(),
        values: EnvValues::default(),
    }
}

/// Parses a preset file:
///
/// ```toml
/// [preset]
/// name = "Venus"
/// description = "..."
/// base = "venus"      # "nevada" (Params::nevada()) or "venus" (Params::venus())
/// [values]            # FMU variable names; a name left out keeps the base's value
/// z = 55000.0
/// ```
///
/// An unknown key, a wrong type, an output or a malformed value is an error naming it.
pub fn parse_preset(text: &str) -> Result<Preset, String> {
    let table: toml::Table =
        toml::from_str(text).map_err(|e| format!("preset: {}", e.to_string().trim_end()))?;
    let mut preset = nevada();
    for (key, item) in &table {
        match key.as_str() {
            "preset" | "values" => {}
            other => return Err(format!("preset: unknown section [{other}] (expected [preset], [values])")),
        }
        let Some(section) = item.as_table() else {
            return Err(format!("preset: {key} must be a table"));
        };
        if key == "values" {
            continue;
        }
        for (k, v) in section {
            let text = v.as_str().ok_or_else(|| format!("preset: preset.{k} must be a string"))?;
            match k.as_str() {
                "name" => preset.name = text.to_string(),
                "description" => preset.description = text.to_string(),
                "base" => {
                    preset.values.params = match text {
                        "nevada" => Params::nevada(),
                        "venus" => Params::venus(),
                        _ => {
                            return Err(format!(
                                "preset: preset.base = {text:?}: expected \"nevada\" or \"venus\""
                            ))
                        }
                    }
                }
                _ => return Err(format!("preset: unknown key preset.{k} (name, description, base)")),
            }
        }
    }
    if let Some(values) = table.get("values").and_then(|v| v.as_table()) {
        for (k, v) in values {
            let e = entry(k).ok_or_else(|| format!("preset: values.{k}: no such variable"))?;
            let value = match (v, e.var_type()) {
                (toml::Value::Float(x), model_description::VarType::Real) => Value::Real(*x),
                (toml::Value::Integer(i), model_description::VarType::Real) => Value::Real(*i as f64),
                (toml::Value::Integer(i), _) => Value::Integer(
                    i32::try_from(*i).map_err(|_| format!("preset: values.{k} = {i}: too large"))?,
                ),
                (toml::Value::Boolean(b), _) => Value::Boolean(*b),
                (toml::Value::String(s), _) => Value::String(s.clone()),
                (other, t) => return Err(format!("preset: values.{k} = {other}: not a {t:?}")),
            };
            e.set(&mut preset.values, &value).map_err(|m| format!("preset: values.{k}: {m}"))?;
        }
    }
    // The parameters must build an environment (ranges, start_utc), named in the message.
    environment_physics::Environment::new(&preset.values.params).map_err(|e| format!("preset: {e}"))?;
    Ok(preset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Causality;

    #[test]
    fn table_is_consistent_and_complete() {
        model_description::check_table(table()).unwrap();
        let md = description(&nevada());
        model_description::xml::check(&md).unwrap();
        assert_eq!(md.variables.len(), TABLE.len());
        // Every environment input of the aerobot has the matching output, same unit.
        for (aerobot, env) in [
            ("E_solar_direct", "E_solar_direct"),
            ("E_solar_up", "E_solar_up"),
            ("E_ir_up", "E_ir_up"),
            ("E_ir_down", "E_ir_down"),
            ("sun_zenith", "sun_zenith"),
            ("E_solar_down", "E_solar_down"),
            ("wind_east", "wind_east"),
            ("wind_north", "wind_north"),
            ("wind_up", "wind_up"),
            ("P_atm_in", "P_atm"),
            ("T_atm_in", "T_atm"),
            ("dTdz_atm_in", "dTdz_atm"),
        ] {
            let a = aerobot_variables::entry(aerobot).unwrap();
            let e = entry(env).unwrap();
            assert_eq!(a.causality, Causality::Input, "{aerobot}");
            assert_eq!(e.causality, Causality::Output, "{env}");
            assert_eq!(a.unit, e.unit, "{aerobot} / {env}");
        }
        // And every Real input of the aerobot but the gas commands is one of these.
        let env_inputs = aerobot_variables::table()
            .iter()
            .filter(|a| a.causality == Causality::Input && !a.name.ends_with("_cmd"))
            .count();
        assert_eq!(env_inputs, 12, "the aerobot has a new environment input: add its output here");
    }

    #[test]
    fn presets_and_bad_values_are_named() {
        let v = parse_preset(
            "[preset]\nname = \"Venus\"\nbase = \"venus\"\n[values]\nz = 55000.0\nlat = 5\nlon = 0.0\n",
        )
        .unwrap();
        assert_eq!(v.values.params, Params::venus());
        assert_eq!((v.values.inputs.z, v.values.inputs.lat), (55_000.0, 5.0));
        let m = parse_preset("[values]\nstart_utc = \"16 July\"\n").unwrap_err();
        assert!(m.contains("start_utc") && m.contains("16 July"), "{m}");
        let m = parse_preset("[values]\nplanet = 3\n").unwrap_err();
        assert!(m.contains("planet = 3"), "{m}");
        let m = parse_preset("[values]\nground_albedo = 1.5\n").unwrap_err();
        assert!(m.contains("ground_albedo") && m.contains("1.5"), "{m}");
        assert!(parse_preset("[values]\nE_ir_up = 1.0\n").unwrap_err().contains("cannot be set"));
        assert!(parse_preset("[values]\nfoo = 1.0\n").unwrap_err().contains("foo"));
    }

    #[test]
    fn z_declares_the_atmospheres_range_of_the_presets_planet() {
        let z = |p: &Preset| {
            let md = description(p);
            let v = md.variables.iter().find(|v| v.name == "z").unwrap().clone();
            (v.min, v.max)
        };
        assert_eq!(z(&nevada()), (Some(-5_000.0), Some(86_000.0)));
        let venus = parse_preset("[preset]\nbase = \"venus\"\n[values]\nz = 55000.0\n").unwrap();
        assert_eq!(z(&venus), (Some(0.0), Some(100_000.0)));
        let lat = entry("lat").unwrap();
        assert_eq!((lat.min, lat.max), (Some(-90.0), Some(90.0)));
    }

    #[test]
    fn guid_follows_the_start_values() {
        let a = description(&nevada());
        let mut p = nevada();
        p.values.params.t_offset = 19.0;
        assert_ne!(a.guid, description(&p).guid);
        assert_eq!(a.guid, description(&nevada()).guid);
    }
}
