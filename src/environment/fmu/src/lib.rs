//! # environment: the aerobot's physical environment behind the generic FMI 2.0 layer
//!
//! This crate is `environment.fmu`'s shared library. It holds no physics and no C: the
//! physics is `environment-physics`, the C ABI and the FMI state machine are `fmi2`, and
//! the variables are the table of `environment-variables`. What is left is the binding:
//!
//! - start values: `Params::nevada()` at the aerobot's Nevada release point, or the preset
//!   `resources/preset.toml` that `fmu-build` baked into the FMU (`environment-venus.fmu`);
//! - `fmi2Set*`/`fmi2Get*` through the table's accessors (`start_utc` is parsed when it is
//!   set; an unknown planet is refused naming it);
//! - `fmi2ExitInitializationMode` builds the [`Environment`] (every parameter checked, the
//!   message naming it and its value), with `local_solar_time0` holding at the input `lon`
//!   of that moment; outputs are valid from then on, and already in initialization mode;
//! - `fmi2DoStep` evaluates the environment at the end of the step for the current inputs.
//!   There is no state to integrate. An altitude outside the atmosphere's range (the
//!   declared min and max of `z`) or a latitude outside -90..90 is an error naming the
//!   input, its value and the range; an altitude below the ground (Earth) is evaluated at
//!   the ground and raises `below_ground`, logged once when it rises (warning level, the
//!   call's status stays fmi2OK: docs/environment-fmu.md, "Altitudes").

use std::path::Path;
use std::sync::Arc;

use aerobot_physics::Planet;
use environment_physics::{EnvError, Environment};
use environment_variables::{
    self as table, EnvValues, Outputs, Position, Preset, LOG_EVENTS, MODEL_LOG_CATEGORIES,
};
use fmi2::{DesignCache, Experiment, Fmi2Model, InstantiateContext, Logger, SetOutcome, Step, StepOutcome};
use fmi2::{Table, TableModel};
use model_description::{Causality, Entry, LogCategory, Value, Variable};

/// The preset file `fmu-build` puts into the FMU's resources.
pub const PRESET_FILE: &str = "preset.toml";

/// The start values of an instance: the preset in `resources`, or the built-in Nevada
/// defaults when the FMU has no preset (or the importer gave no resource location).
pub fn start_values(resources: Option<&Path>) -> Result<Preset, String> {
    let preset = fmi2::uri::read_resource(resources, PRESET_FILE, "preset", |b| {
        fmi2::uri::utf8(b).and_then(table::parse_preset)
    })?;
    Ok(preset.unwrap_or_else(table::nevada))
}

/// What an FMU's preset gives every instance, computed once per resource directory.
type Design = fmi2::Design<EnvValues>;

/// The design points computed so far, by resources directory, and the variable table
/// (released on unload).
static DESIGNS: DesignCache<Design> = DesignCache::new();
static TABLE: Table<EnvValues> = Table::new(table::table);

fn design(resources: Option<&Path>) -> Result<Arc<Design>, String> {
    DESIGNS.get(resources, |resources| {
        let preset = start_values(resources)?;
        let md = table::description(&preset);
        Ok(Design::new(preset.values, md, ()))
    })
}

/// A saved FMU state: every value, the start time, and where the outputs were last
/// evaluated. The outputs are a pure function of the parameters and that time and
/// position, so a serialized state stores those and recomputes them, bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvState {
    values: EnvValues,
    start_time: f64,
    initialized: bool,
    /// (time, position) of the outputs after initialization.
    evaluated: Option<(f64, Position)>,
}

/// One FMU instance.
pub struct EnvironmentFmu {
    design: Arc<Design>,
    state: EnvState,
    /// The environment built from the parameters (and the longitude of `local_solar_time0`);
    /// dropped when a parameter is set.
    env: Option<Environment>,
}

impl EnvironmentFmu {
    /// The environment for the current parameters. `local_solar_time0` holds at `lon0`:
    /// the input `lon` at initialization (until it ends, the current input `lon`).
    fn environment(&mut self) -> Result<&Environment, String> {
        if self.env.is_none() {
            if !self.state.initialized {
                self.state.values.params.lon0 = self.state.values.inputs.lon;
            }
            self.env = Some(Environment::new(&self.state.values.params).map_err(|e| e.to_string())?);
        }
        Ok(self.env.as_ref().expect("just built"))
    }

    /// The outputs at time `t` for the current inputs.
    fn evaluate(&mut self, t: f64) -> Result<(), String> {
        let x = self.state.values.inputs;
        self.state.values.outputs = outputs(self.environment()?, t, x)?;
        if self.state.initialized {
            self.state.evaluated = Some((t, x));
        }
        Ok(())
    }

    /// Logs an excursion below the ground that begins at `t` (`was`: the flag before).
    fn log_below_ground(&self, was: bool, t: f64, log: &mut Logger<'_>) {
        if self.state.values.outputs.below_ground && !was {
            log.warning_event(
                LOG_EVENTS,
                format_args!(
                    "t = {t} s: input z = {} m is below the ground z_ground = {} m: the outputs are the \
                     environment at the ground until z is at or above it (below_ground raised; a \
                     master's connector that starts at 0 before the first exchange does this)",
                    self.state.values.inputs.z, self.state.values.params.z_ground
                ),
            );
        }
    }
}

impl TableModel for EnvironmentFmu {
    type Values = EnvValues;

    const TABLE: &'static Table<EnvValues> = &TABLE;

    fn values(&self) -> &EnvValues {
        &self.state.values
    }

    fn update_outputs(&mut self, _row: usize) -> Result<(), String> {
        // In initialization mode the outputs are those of the start time.
        if !self.state.initialized {
            self.evaluate(self.state.start_time)
                .map_err(|m| format!("the outputs at the start cannot be computed: {m}"))?;
        }
        Ok(())
    }

    fn write(&mut self, e: &'static Entry<EnvValues>, value: Value) -> Result<SetOutcome, String> {
        e.set(&mut self.state.values, &value)?;
        // Before initialization ends the input lon is where local_solar_time0 holds.
        if e.causality == Causality::Parameter || !self.state.initialized {
            self.env = None;
        }
        Ok(SetOutcome::Ok)
    }
}

impl Fmi2Model for EnvironmentFmu {
    type State = EnvState;

    fn guid(resources: Option<&Path>) -> Result<String, String> {
        Ok(design(resources)?.guid.clone())
    }

    fn release_process_caches() {
        DESIGNS.release();
        TABLE.release();
    }

    fn log_categories() -> &'static [LogCategory] {
        MODEL_LOG_CATEGORIES
    }

    fn instantiate(ctx: &InstantiateContext<'_>, _log: &mut Logger<'_>) -> Result<Self, String> {
        let design = design(ctx.resources.as_deref())?;
        Ok(EnvironmentFmu { state: EnvState::new(&design.defaults), design, env: None })
    }

    fn variables(&self) -> &[Variable] {
        &self.design.variables
    }

    fmi2::table_get_set!();

    fn setup_experiment(&mut self, exp: &Experiment, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state.start_time = exp.start_time;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &mut Logger<'_>) -> Result<(), String> {
        self.env = None;
        self.environment()?;
        self.state.initialized = true;
        self.evaluate(self.state.start_time)?;
        self.log_below_ground(false, self.state.start_time, log);
        let p = &self.state.values.params;
        let o = &self.state.values.outputs;
        log.info(
            LOG_EVENTS,
            format_args!(
                "environment: {:?}{}; at t = {} s: sun zenith {:.2} deg, local solar time {:.3} h, P_atm {:.1} Pa, T_atm {:.2} K",
                p.planet,
                match p.planet {
                    Planet::Earth => format!(", start_utc = {}", p.start_utc),
                    Planet::Venus =>
                        format!(", local_solar_time0 = {} h at lon = {} deg", p.local_solar_time0, p.lon0),
                },
                self.state.start_time,
                o.sun_zenith.to_degrees(),
                o.local_solar_time,
                o.p_atm,
                o.t_atm
            ),
        );
        Ok(())
    }

    fn do_step(&mut self, step: &Step, log: &mut Logger<'_>) -> StepOutcome {
        let before = self.state.values.outputs;
        match self.evaluate(step.t_end) {
            Ok(()) => {
                self.log_below_ground(before.below_ground, step.t_end, log);
                StepOutcome::Ok
            }
            // A bad input (an altitude outside the atmosphere) is the caller's error; the
            // outputs stay those of the last good step.
            Err(e) => {
                self.state.values.outputs = before;
                StepOutcome::Error(e)
            }
        }
    }

    fn reset(&mut self, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state = EnvState::new(&self.design.defaults);
        self.env = None;
        Ok(())
    }

    fn get_state(&self) -> Self::State {
        self.state.clone()
    }

    fn set_state(&mut self, state: &Self::State) {
        self.state = state.clone();
        self.env = None;
    }

    fn serialize_state(state: &Self::State, out: &mut Vec<u8>) {
        serial::write(state, out);
    }

    fn deserialize_state(bytes: &[u8]) -> Result<Self::State, String> {
        serial::read(bytes)
    }
}

impl EnvState {
    fn new(defaults: &EnvValues) -> Self {
        Self { values: defaults.clone(), start_time: 0.0, initialized: false, evaluated: None }
    }
}

/// The outputs of `env` at time `t` and position `x`. Below the ground (Earth: `z` under
/// `z_ground`) the environment is that at the ground, with `below_ground` raised: nothing
/// flies there (the aerobot rests on the ground, `on_ground`), and a master's connector
/// that starts at 0 before its first exchange gets the air at the ground, not a boundary
/// layer carried under it.
fn outputs(env: &Environment, t: f64, x: Position) -> Result<Outputs, String> {
    let p = env.params();
    let (z_min, z_max) = table::z_range(p.planet);
    if x.z.is_finite() && !(z_min..=z_max).contains(&x.z) {
        return Err(format!(
            "input z = {} m is outside the {:?} atmosphere's altitudes {z_min}..{z_max} m (the declared \
             min and max of z): connect an altitude in m inside them",
            x.z, p.planet
        ));
    }
    if x.lat.is_finite() && !(-90.0..=90.0).contains(&x.lat) {
        return Err(format!(
            "input lat = {} deg is outside -90..90 deg (its declared min and max): connect a latitude \
             in degrees north",
            x.lat
        ));
    }
    let below_ground = p.planet == Planet::Earth && x.z < p.z_ground;
    let z = if below_ground { p.z_ground } else { x.z };
    env.sample(t, z, x.lat, x.lon).map(|s| Outputs { below_ground, ..Outputs::of(&s) }).map_err(|e| match e {
        // The atmosphere refuses the altitude: name the input it came from.
        EnvError::Atmosphere(a) => format!("input z = {} m: {a}", x.z),
        e => e.to_string(),
    })
}

/// The serialized state: the settable variables through the table (Real as its bits,
/// Integer, String as length and UTF-8), then `lon0`, the start time, the initialized flag
/// and the (time, position) of the outputs, which are recomputed when it is read.
mod serial {
    use super::*;

    const VERSION: u8 = 1;

    fn f64s(out: &mut Vec<u8>, xs: &[f64]) {
        for x in xs {
            out.extend_from_slice(&x.to_bits().to_le_bytes());
        }
    }

    pub fn write(state: &EnvState, out: &mut Vec<u8>) {
        out.push(VERSION);
        for e in table::table().iter().filter(|e| e.settable()) {
            match e.get(&state.values) {
                Value::Real(x) => f64s(out, &[x]),
                Value::Integer(i) => out.extend_from_slice(&i.to_le_bytes()),
                Value::Boolean(b) => out.push(u8::from(b)),
                Value::String(s) => {
                    out.extend_from_slice(&(s.len() as u64).to_le_bytes());
                    out.extend_from_slice(s.as_bytes());
                }
            }
        }
        f64s(out, &[state.values.params.lon0, state.start_time]);
        out.push(u8::from(state.initialized));
        match state.evaluated {
            None => out.push(0),
            Some((t, x)) => {
                out.push(1);
                f64s(out, &[t, x.z, x.lat, x.lon]);
            }
        }
    }

    struct Reader<'a>(&'a [u8]);

    impl Reader<'_> {
        fn take(&mut self, n: usize) -> Result<&[u8], String> {
            if self.0.len() < n {
                return Err("the saved environment state is truncated".into());
            }
            let (a, b) = self.0.split_at(n);
            self.0 = b;
            Ok(a)
        }
        fn u8(&mut self) -> Result<u8, String> {
            Ok(self.take(1)?[0])
        }
        fn u64(&mut self) -> Result<u64, String> {
            let mut b = [0u8; 8];
            b.copy_from_slice(self.take(8)?);
            Ok(u64::from_le_bytes(b))
        }
        fn f64(&mut self) -> Result<f64, String> {
            self.u64().map(f64::from_bits)
        }
        fn i32(&mut self) -> Result<i32, String> {
            let mut b = [0u8; 4];
            b.copy_from_slice(self.take(4)?);
            Ok(i32::from_le_bytes(b))
        }
    }

    pub fn read(bytes: &[u8]) -> Result<EnvState, String> {
        let mut r = Reader(bytes);
        if r.u8()? != VERSION {
            return Err("the saved environment state has an unknown version".into());
        }
        let mut values = EnvValues::default();
        for e in table::table().iter().filter(|e| e.settable()) {
            let v = match e.get(&values) {
                Value::Real(_) => Value::Real(r.f64()?),
                Value::Integer(_) => Value::Integer(r.i32()?),
                Value::Boolean(_) => Value::Boolean(r.u8()? != 0),
                Value::String(_) => {
                    let n = usize::try_from(r.u64()?).map_err(|_| "string too long".to_string())?;
                    let s = std::str::from_utf8(r.take(n)?).map_err(|e| format!("{}: {e}", e))?;
                    Value::String(s.to_string())
                }
            };
            e.set(&mut values, &v).map_err(|m| format!("the saved environment state: {m}"))?;
        }
        values.params.lon0 = r.f64()?;
        let start_time = r.f64()?;
        let initialized = r.u8()? != 0;
        let evaluated = match r.u8()? {
            0 => None,
            _ => Some((r.f64()?, Position { z: r.f64()?, lat: r.f64()?, lon: r.f64()? })),
        };
        if !r.0.is_empty() {
            return Err("the saved environment state has trailing bytes".into());
        }
        if let Some((t, x)) = evaluated {
            let env = Environment::new(&values.params).map_err(|e| e.to_string())?;
            values.outputs = outputs(&env, t, x)?;
        }
        Ok(EnvState { values, start_time, initialized, evaluated })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serialized_state_restores_the_outputs_bit_for_bit() {
        let mut values = EnvValues::default();
        values.params.lon0 = -119.06;
        let x = Position { z: 2400.0, lat: 40.87, lon: -119.5 };
        let env = Environment::new(&values.params).unwrap();
        values.outputs = outputs(&env, 3600.0, x).unwrap();
        values.inputs = Position { z: 3000.0, ..x };
        let state = EnvState { values, start_time: 0.0, initialized: true, evaluated: Some((3600.0, x)) };
        let mut bytes = Vec::new();
        serial::write(&state, &mut bytes);
        assert_eq!(serial::read(&bytes).unwrap(), state);
        assert!(serial::read(&bytes[..bytes.len() - 3]).is_err());
    }
}

fmi2::export_fmi2!(EnvironmentFmu);
