//! # aerobot: the FLOATS aerobot model behind the generic FMI 2.0 layer
//!
//! This crate is the FMU's shared library (`aerobot.so`). It holds no physics and no C:
//! the physics is `aerobot-physics`, the C ABI and the FMI state machine are `fmi2`, and the
//! variables are the table of `aerobot-variables`. What is left here is the
//! binding between them:
//!
//! - start values: the built-in defaults (`aerobot_physics::Params::default()`), or the
//!   design point in `resources/preset.toml` that `fmu-build` baked into the FMU (the same
//!   values the XML's start attributes were generated from; the GUID covers both);
//! - `fmi2Set*`/`fmi2Get*` through the table's accessors, with range checks: a non-finite
//!   value or a parameter outside its declared range is an error naming the variable and
//!   the value; an input outside its range is clamped with a warning;
//! - `fmi2ExitInitializationMode` builds the [`Simulation`] (initialization by free lift,
//!   shape table) with its environment: the built-in one (`environment-physics`, attached
//!   to the simulation through the model's `EnvironmentModel` trait) or the inputs, as
//!   the parameter `environment` says, and logs which; `fmi2DoStep` advances it and logs
//!   envelope-limit events.

use std::path::Path;
use std::sync::Arc;

use aerobot_physics::shape::ShapeModel;
use aerobot_physics::simulation::{SavedSimulation, Simulation, StepError};
use aerobot_physics::{EnvironmentModel, EnvironmentSource, ModelValues, Params};
use aerobot_variables::{self as table, LOG_EVENTS, MODEL_LOG_CATEGORIES};
use fmi2::{DesignCache, Experiment, Fmi2Model, InstantiateContext, Logger, SetOutcome, Step, StepOutcome};
use fmi2::{Table, TableModel};
use model_description::{Causality, Entry, LogCategory, Value, Variable};
use serde::{Deserialize, Serialize};

/// The preset file `fmu-build` puts into the FMU's resources, for people to read; the
/// binary reads the same values from [`START_VALUES_FILE`].
pub const PRESET_FILE: &str = "preset.toml";

pub use fmi2::start_values::FILE as START_VALUES_FILE;

/// The preset's shape table (over its design range) that `fmu-build` bakes into the FMU's
/// resources (docs/model-shape.md, "Baked table").
pub use aerobot_physics::design_range::SHAPE_TABLE_FILE;

/// Puts the baked shape table into the process-wide cache, where `Simulation::new` finds it
/// when the instance's geometry, films and design range are the preset's (else it builds
/// one). Returns what happened, for the instantiation log.
fn preload_table(resources: Option<&Path>) -> String {
    let Some(file) = resources.map(|r| r.join(SHAPE_TABLE_FILE)).filter(|f| f.is_file()) else {
        return "no baked shape table in the resources: tables are built at initialization".into();
    };
    match std::fs::read(&file)
        .map_err(|e| e.to_string())
        .and_then(|b| ShapeModel::preload(&b).map_err(|e| e.to_string()))
    {
        Ok((_, range)) => format!("baked shape table {} loaded (range {range:?})", file.display()),
        Err(e) => {
            format!("baked shape table {} not used, tables are built at initialization: {e}", file.display())
        }
    }
}

/// The start values of an instance: the preset's, baked in `resources`, or the built-in
/// defaults when the FMU has none (or the importer gave no resource location).
pub fn start_values(resources: Option<&Path>) -> Result<ModelValues, String> {
    fmi2::start_values::read(resources, table::validate)
}

/// The design point of an FMU, computed once per resource directory and process (the GUID
/// hashes the whole model description), not at every instantiation; `extra` says what
/// became of the baked shape table (logged at instantiation).
type Design = fmi2::Design<ModelValues, String>;

/// The design points computed so far, by resources directory, and the variable table
/// (released on unload).
static DESIGNS: DesignCache<Design> = DesignCache::new();
static TABLE: Table<ModelValues> = Table::new(table::table);

/// The design point of the FMU whose resources are at `resources`, computed on first use.
fn design(resources: Option<&Path>) -> Result<Arc<Design>, String> {
    DESIGNS.get(resources, |resources| {
        let defaults = start_values(resources)?;
        let md = table::description(&defaults);
        Ok(Design::new(defaults, md, preload_table(resources)))
    })
}

/// What a saved FMU state holds: every variable's value and the simulation (integrator,
/// modes), so that a restored instance continues bit for bit. The simulation's shape table
/// is shared with the instance, not copied (`fmi2GetFMUstate` costs a few kB, not the
/// table's tens to hundreds); serialized, the state records only what the table was built
/// from (see `deserialize_state`).
#[derive(Clone, Serialize)]
pub struct AerobotState {
    values: ModelValues,
    sim: Option<Simulation>,
    start_time: f64,
}

/// A deserialized [`AerobotState`] (field for field) whose simulation still lacks its table.
#[derive(Deserialize)]
struct SavedAerobotState {
    values: ModelValues,
    sim: Option<SavedSimulation>,
    start_time: f64,
}

/// The environment of `p`'s site (an error names the parameter and its value).
fn site_environment(p: &Params) -> Result<Arc<dyn EnvironmentModel>, String> {
    let env = environment_physics::Environment::new(&p.site).map_err(|e| e.to_string())?;
    Ok(Arc::new(env))
}

/// The built-in environment for `p`, if `p.environment` asks for it.
fn environment_of(p: &Params) -> Result<Option<Arc<dyn EnvironmentModel>>, String> {
    match p.environment {
        EnvironmentSource::Inputs => Ok(None),
        EnvironmentSource::Builtin => site_environment(p).map(Some),
    }
}

/// With `environment = inputs`, the site's environment as the clock of the
/// `local_solar_time` output (the sun and fluxes stay the inputs).
fn attach_clock(sim: &mut Simulation) -> Result<(), String> {
    if sim.params().environment == EnvironmentSource::Inputs {
        let clock = site_environment(sim.params())?;
        sim.attach_clock(Some(clock));
    }
    Ok(())
}

/// How much of `state.values.outputs` is the simulation's at its current time, in
/// increasing order.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Current {
    Nothing,
    /// The outputs that are state components (`Simulation::state_outputs`).
    State,
    All,
}

/// The bit of `e`'s row of the variable table in a `u128` set of rows.
fn row_bit(e: &Entry<ModelValues>) -> u128 {
    TABLE.row(e.value_reference).map_or(0, |row| 1u128 << row)
}

/// The rows of the outputs that are state components: read alone, they need no
/// evaluation of the right-hand side.
fn state_output_rows() -> u128 {
    let state = |e: &&Entry<ModelValues>| {
        e.causality == Causality::Output && aerobot_physics::simulation::is_state_output(e.name)
    };
    table::table().iter().filter(state).fold(0, |rows, e| rows | row_bit(e))
}

/// One FMU instance.
pub struct Aerobot {
    /// The start values (restored by fmi2Reset), variables and GUID.
    design: Arc<Design>,
    state: AerobotState,
    /// Before exitInitializationMode: the initial state computed for outputs read in
    /// initialization mode, reused by exitInitializationMode while nothing was set since.
    provisional: Option<Simulation>,
    /// How much of `state.values.outputs` holds the simulation's outputs at its current
    /// time. A doStep leaves them to be written when the importer first reads an output: a
    /// state output from the state alone, any other by one evaluation that computes them
    /// all (`Simulation::try_outputs`, once per communication point).
    current: Current,
    /// The rows of the state outputs ([`state_output_rows`]).
    state_rows: u128,
    /// The inputs (a bit per variable-table row) whose last set value was outside their
    /// range: a clamp is reported once per excursion, when it begins.
    clamped: u128,
}

impl Aerobot {
    /// The initial state from the values set so far (initialization by free lift, shape
    /// table), computed once and kept until a value is set.
    fn initial_simulation(&mut self) -> Result<&Simulation, String> {
        if self.provisional.is_none() {
            let v = &self.state.values;
            let env = environment_of(&v.params)?;
            let mut sim = Simulation::with_environment(&v.params, &v.inputs, self.state.start_time, env)
                .map_err(|e| e.to_string())?;
            attach_clock(&mut sim)?;
            self.provisional = Some(sim);
        }
        Ok(self.provisional.as_ref().expect("just built"))
    }

    /// Outputs read before the simulation runs are those of the initial state; after a
    /// step, those at its end, written on the first read of the output in the row of
    /// `bit`: the state outputs alone when it is one of them, else all.
    fn refresh_outputs(&mut self, bit: u128) -> Result<(), String> {
        let needed = if self.state_rows & bit != 0 { Current::State } else { Current::All };
        if self.current >= needed {
            return Ok(());
        }
        if let Some(sim) = &self.state.sim {
            // The message names the output or state that cannot be evaluated.
            let at = |e| format!("at t = {} s: {e}", sim.time());
            match needed {
                Current::All => self.state.values.outputs = *sim.try_outputs().map_err(at)?,
                _ => sim.state_outputs(&mut self.state.values.outputs).map_err(at)?,
            }
            self.current = needed;
        } else {
            let outputs = *self
                .initial_simulation()
                .map_err(|e| format!("the initial state cannot be computed: {e}"))?
                .outputs();
            self.state.values.outputs = outputs;
        }
        Ok(())
    }
}

impl TableModel for Aerobot {
    type Values = ModelValues;

    const TABLE: &'static Table<ModelValues> = &TABLE;

    fn values(&self) -> &ModelValues {
        &self.state.values
    }

    fn update_outputs(&mut self, row: usize) -> Result<(), String> {
        self.refresh_outputs(1u128 << row)
    }

    fn write(&mut self, e: &'static Entry<ModelValues>, value: Value) -> Result<SetOutcome, String> {
        let mut outcome = SetOutcome::Ok;
        let value = match value {
            // An input outside its declared range (a command above 1, a negative
            // irradiance) is clamped, and reported when the excursion begins (a master
            // that sets the same command every step gets one warning, not one a step); a
            // parameter outside its range, or any value that is not a number, is an error
            // and changes nothing.
            Value::Real(x) if e.causality == Causality::Input && x.is_finite() => {
                let lo = e.min.unwrap_or(f64::NEG_INFINITY);
                let hi = e.max.unwrap_or(f64::INFINITY);
                let c = x.clamp(lo, hi);
                let bit = row_bit(e);
                if c != x && self.clamped & bit == 0 {
                    outcome = SetOutcome::Clamped(format!(
                        "{} = {x:?} is outside {lo:?}..{hi:?}: clamped to {c:?} (reported once until a value \
                         inside the range is set)",
                        e.name
                    ));
                }
                if c != x {
                    self.clamped |= bit;
                } else {
                    self.clamped &= !bit;
                }
                Value::Real(c)
            }
            v => v,
        };
        e.set(&mut self.state.values, &value)?;
        // Parameters and inputs (the external atmosphere) both shape the initial state.
        self.provisional = None;
        Ok(outcome)
    }
}

/// Logs what a successful step reports. Each kind of message has its status:
///
/// - an input the model clamped (a command outside 0..1 given to the model directly; the
///   FMU's fmi2SetReal already clamps to the declared range and warns there): a warning
///   that makes the step return fmi2Warning, the standard's "not quite right, but the
///   computation can continue" (the caller's value was not used as given);
/// - a flag of the modelled system rising (a rating crossed, the pump stalled, the ZP
///   exhausted): one warning-level message per excursion, naming the values, and the step
///   stays fmi2OK: the model computes the state correctly and reports it in the flag, and an
///   importer that stops at any status but fmi2OK (OMSimulator) must fly on through it;
/// - mode switches, sunrise and sunset, a shape-table widening: info.
fn log_report(
    log: &mut Logger<'_>,
    report: &aerobot_physics::simulation::StepReport,
    t: f64,
    sim: &Simulation,
) {
    if report.warnings.any() {
        log.warning(LOG_EVENTS, format_args!("{}", report.warnings));
    }
    if report.zp_filled.is_some()
        || report.zp_unfilled.is_some()
        || report.sp_went_slack.is_some()
        || report.sp_went_taut.is_some()
        || report.touched_down.is_some()
        || report.lifted_off.is_some()
        || report.sunrise
        || report.sunset
        || report.shape_table_widened.is_some()
    {
        // (the report copied only when it is said: the warnings and the flags' rises are
        // said on their own)
        let events = aerobot_physics::simulation::StepReport {
            warnings: Default::default(),
            sp_overpressure_began: false,
            zp_overpressure_began: false,
            pump_stalled_began: false,
            zp_exhausted_began: false,
            ..*report
        };
        log.info(LOG_EVENTS, format_args!("{events}"));
    }
    // Once per excursion: each flag's rise is reported by the step that raised it. (The
    // outputs are computed only then: they are otherwise left to the first fmi2GetReal.)
    if !(report.sp_overpressure_began
        || report.zp_overpressure_began
        || report.pump_stalled_began
        || report.zp_exhausted_began)
    {
        return;
    }
    let p = sim.params();
    let Ok(o) = sim.try_outputs() else {
        // Outputs that cannot be computed (a corrupt restored state, say) are the next
        // read's error; the crossing is still said, without its values.
        log.warning_event(LOG_EVENTS, format_args!("t = {t} s: {report}"));
        return;
    };
    if report.sp_overpressure_began {
        log.warning_event(
            LOG_EVENTS,
            format_args!(
                "t = {t} s: SP gauge pressure above dP_SP_max: dP_SP = {} Pa > dP_SP_max = {} Pa; \
                 sp_overpressure raised, the flight goes on (the pump's flow falls on its curve)",
                o.dp_sp, p.dp_sp_max
            ),
        );
    }
    if report.zp_overpressure_began {
        log.warning_event(
            LOG_EVENTS,
            format_args!(
                "t = {t} s: ZP superpressure above dP_ZP_max: dP_ZP = {} Pa > dP_ZP_max = {} Pa; \
                 zp_overpressure raised, the flight goes on",
                o.dp_zp, p.dp_zp_max
            ),
        );
    }
    if report.pump_stalled_began {
        log.warning_event(
            LOG_EVENTS,
            format_args!(
                "t = {t} s: the pump stalled: it works against dP_SP = {} Pa, at least 90 % of its \
                 shut-off head dP_pump_shutoff = {} Pa, and delivers under a tenth of its flow; \
                 pump_stalled raised",
                o.dp_sp, p.dp_pump_shutoff
            ),
        );
    }
    if report.zp_exhausted_began {
        log.warning_event(
            LOG_EVENTS,
            format_args!(
                "t = {t} s: the ZP's helium is exhausted (m_ZP = {} kg, its reserve): the pump \
                 starves; zp_exhausted raised",
                o.m_zp
            ),
        );
    }
}

impl Fmi2Model for Aerobot {
    type State = AerobotState;

    fn guid(resources: Option<&Path>) -> Result<String, String> {
        Ok(design(resources)?.guid.clone())
    }

    fn release_process_caches() {
        DESIGNS.release();
        TABLE.release();
        aerobot_physics::shape::store::release_cache();
    }

    fn log_categories() -> &'static [LogCategory] {
        MODEL_LOG_CATEGORIES
    }

    fn instantiate(ctx: &InstantiateContext<'_>, log: &mut Logger<'_>) -> Result<Self, String> {
        let design = design(ctx.resources.as_deref())?;
        log.info(LOG_EVENTS, format_args!("{}", design.extra));
        Ok(Aerobot {
            state: AerobotState { values: design.defaults.clone(), sim: None, start_time: 0.0 },
            design,
            provisional: None,
            current: Current::Nothing,
            state_rows: state_output_rows(),
            clamped: 0,
        })
    }

    fn variables(&self) -> &[Variable] {
        &self.design.variables
    }

    fmi2::table_get_set!();

    fn setup_experiment(&mut self, exp: &Experiment, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state.start_time = exp.start_time;
        // The importer's tolerance tightens (never loosens) the model's own.
        if let Some(tol) = exp.tolerance {
            if tol < self.state.values.params.rtol {
                self.state.values.params.rtol = tol.max(1e-12);
            }
        }
        self.provisional = None;
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &mut Logger<'_>) -> Result<(), String> {
        self.initial_simulation()?;
        let sim = self.provisional.take().expect("built by initial_simulation");
        self.state.values.outputs = *sim.outputs();
        self.current = Current::All;
        let i = &self.state.values.inputs;
        let source = match sim.environment() {
            Some(env) => env.describe(),
            // What it flies in until a master sets the inputs: their start values.
            None => format!(
                "environment from the FMU inputs (E_solar_direct, sun_zenith, E_ir_*, wind_*), held over \
                 each step; until they are set: E_solar_direct = {} W/m2 at sun_zenith = {} rad, \
                 E_solar_down = {} W/m2, E_solar_up = {} W/m2, E_ir_up = {} W/m2, E_ir_down = {} W/m2, \
                 wind = ({}, {}, {}) m/s",
                i.e_solar_direct,
                i.sun_zenith,
                i.e_solar_down,
                i.e_solar_up,
                i.e_ir_up,
                i.e_ir_down,
                i.wind_east,
                i.wind_north,
                i.wind_up
            ),
        };
        log.info(LOG_EVENTS, format_args!("environment: {source}"));
        let o = &self.state.values.outputs;
        log.info(
            LOG_EVENTS,
            format_args!(
                "initialized at z = {:.1} m (thermal_init = {:?}): T_ZP - T_atm = {:+.2} K, T4 = {:.2} K, \
                 m_ZP = {:.4} kg, m_SP = {:.4} kg, V_total = {:.3} m3, free lift {:.4} kg",
                o.z,
                self.state.values.params.thermal_init,
                o.t_zp - o.t_atm,
                o.t4,
                o.m_zp,
                o.m_sp,
                o.v_total,
                o.free_lift
            ),
        );
        self.state.sim = Some(sim);
        Ok(())
    }

    fn do_step(&mut self, step: &Step, log: &mut Logger<'_>) -> StepOutcome {
        let Some(sim) = self.state.sim.as_mut() else {
            return StepOutcome::Error("the simulation has not been initialized".into());
        };
        match sim.step_to(step.t_end, &self.state.values.inputs) {
            Ok(report) => {
                self.current = Current::Nothing;
                log_report(log, &report, step.t_end, sim);
                StepOutcome::Ok
            }
            // Bad inputs and times are the caller's error: fmi2Error, state unchanged.
            Err(e @ (StepError::Input(_) | StepError::InvalidTime { .. })) => {
                StepOutcome::Error(e.to_string())
            }
            // The SP burst: a terminal event, fmi2Discard with fmi2Terminated at the burst
            // time, the outputs there (finite, sp_burst raised).
            Err(e @ StepError::SpBurst { t, .. }) => {
                self.state.values.outputs = *sim.outputs();
                self.current = Current::All;
                StepOutcome::Discard { reason: e.to_string(), terminate: true, reached: Some(t) }
            }
            // The physics could not be integrated: fmi2Discard at the last good time.
            Err(e) => StepOutcome::Discard { reason: e.to_string(), terminate: false, reached: None },
        }
    }

    fn reset(&mut self, _log: &mut Logger<'_>) -> Result<(), String> {
        self.state = AerobotState { values: self.design.defaults.clone(), sim: None, start_time: 0.0 };
        self.provisional = None;
        self.current = Current::Nothing;
        self.clamped = 0;
        Ok(())
    }

    fn get_state(&self) -> Self::State {
        self.state.clone()
    }

    fn set_state(&mut self, state: &Self::State) {
        self.state = state.clone();
        self.provisional = None;
        self.current = Current::Nothing;
    }

    fn serialize_state(state: &Self::State, out: &mut Vec<u8>) {
        // postcard: compact, pointer-free, every f64 as its exact bits. Writing to a Vec
        // cannot fail for these types.
        if let Ok(bytes) = postcard::to_stdvec(state) {
            out.extend_from_slice(&bytes);
        }
    }

    fn deserialize_state(bytes: &[u8]) -> Result<Self::State, String> {
        let (saved, rest): (SavedAerobotState, &[u8]) = postcard::take_from_bytes(bytes)
            .map_err(|e| format!("the saved aerobot state is corrupt: {e}"))?;
        // Bytes after the state are not the FMU's: a state with its simulation's tag
        // patched to None decoded with the simulation's bytes left over (fuzz/README.md).
        if !rest.is_empty() {
            return Err(format!("the saved aerobot state is corrupt: {} bytes after its end", rest.len()));
        }
        // Bytes with a valid checksum can still hold values no fmi2Set* call could have
        // made (found by fuzz/deserialize_state): refuse them, naming the variable.
        let invalid = |e: String| format!("the saved aerobot state is invalid: {e}");
        table::validate(&saved.values).map_err(invalid)?;
        if !saved.start_time.is_finite() {
            return Err(invalid(format!("start time {}", saved.start_time)));
        }
        let sim = match saved.sim {
            None => None,
            Some(s) => {
                let with_its_params = ModelValues { params: s.params().clone(), ..saved.values.clone() };
                table::validate(&with_its_params).map_err(invalid)?;
                aerobot_physics::simulation::validate_params(s.params())
                    .map_err(|e| invalid(e.to_string()))?;
                // the table from the process-wide cache (ShapeModel::shared), else rebuilt
                let mut sim = s
                    .restore(None)
                    .map_err(|e| format!("the saved state's shape table cannot be rebuilt: {e}"))?;
                // The environment is a function of the saved parameters: rebuilt, not stored.
                sim.attach_environment(environment_of(sim.params())?);
                attach_clock(&mut sim)?;
                Some(sim)
            }
        };
        Ok(AerobotState { values: saved.values, sim, start_time: saved.start_time })
    }
}

// Guard against the table drifting from the binary: every variable has an accessor of the
// right kind (a compile-time property of `Access`), checked here once more at test time.
#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Access;

    #[test]
    fn every_input_has_its_own_clamp_bit() {
        // `Aerobot::clamped` keeps a bit per table row.
        assert!(table::table().len() <= 128, "{} rows", table::table().len());
    }

    #[test]
    fn every_table_entry_is_dispatched() {
        for e in table::table() {
            let v = ModelValues::default();
            let got = e.get(&v);
            match (e.access, got) {
                (Access::Real { .. }, Value::Real(_))
                | (Access::Boolean { .. }, Value::Boolean(_))
                | (Access::String { .. }, Value::String(_))
                | (Access::Integer { .. } | Access::Enumeration { .. }, Value::Integer(_)) => {}
                (_, g) => panic!("{}: accessor of type {:?} returned {g:?}", e.name, e.var_type()),
            }
        }
    }

    /// Regression for fuzz/deserialize_state: a state with a valid checksum but a value no
    /// setter accepts is refused with the variable's name.
    #[test]
    fn a_restored_state_with_an_out_of_range_value_is_refused() {
        let mut values = ModelValues::default();
        values.params.cd_top = -1.0;
        let state = AerobotState { values, sim: None, start_time: 0.0 };
        let mut bytes = Vec::new();
        Aerobot::serialize_state(&state, &mut bytes);
        let e = Aerobot::deserialize_state(&bytes).err().expect("refused");
        assert!(e.contains("Cd_top") && e.contains("-1"), "{e}");
        let ok = AerobotState { values: ModelValues::default(), sim: None, start_time: 0.0 };
        let mut bytes = Vec::new();
        Aerobot::serialize_state(&ok, &mut bytes);
        assert!(Aerobot::deserialize_state(&bytes).is_ok());
    }

    /// Regression for fuzz/deserialize_state: a state followed by bytes it does not hold
    /// (a saved simulation whose Option tag was patched to None leaves the simulation's
    /// bytes behind, and reading the outputs of that state then built a shape table for
    /// its patched parameters) is refused.
    #[test]
    fn a_restored_state_with_bytes_after_its_end_is_refused() {
        let state = AerobotState { values: ModelValues::default(), sim: None, start_time: 0.0 };
        let mut bytes = Vec::new();
        Aerobot::serialize_state(&state, &mut bytes);
        assert!(Aerobot::deserialize_state(&bytes).is_ok());
        bytes.extend_from_slice(&[0, 0, 0]);
        let e = Aerobot::deserialize_state(&bytes).err().expect("refused");
        assert!(e.contains("3 bytes after its end"), "{e}");
    }

    #[test]
    fn xml_log_categories_are_the_binarys() {
        let binary: Vec<_> = fmi2::log_categories::<Aerobot>().iter().map(|c| c.name).collect();
        let xml: Vec<_> = table::log_categories().iter().map(|c| c.name).collect();
        let mut b = binary.clone();
        let mut x = xml.clone();
        b.sort();
        x.sort();
        assert_eq!(b, x, "modelDescription.xml's LogCategories must be exactly what the binary accepts");
    }
}

fmi2::export_fmi2!(Aerobot);
