//! The assembled model: state vector, initialization by free lift, envelope and ground
//! events, co-simulation stepping and outputs.
//!
//! # State
//!
//! One [`Dopri5`] over `N = 15` states: `z, v_z, lat, lon, v_east, v_north, T1..T4, T_ZP,
//! T_SP, m_ZP, m_SP, pump_energy` (angles in rad, the longitude continuous; outputs in deg
//! with the longitude wrapped to (-180, 180]). The envelope and ground modes
//! ([`Modes`]) are discrete state next to it.
//!
//! # Stepping (docs/requirements.md section 7)
//!
//! Inputs are constant within a communication step. The integrator keeps its step size
//! across `do_step` calls, and while the inputs do not change an accepted internal step may
//! reach past the communication point: the outputs there come from the dense output, and
//! the next `do_step` continues from where the integrator is. Only a change of an input
//! restarts the integrator, from the state at the communication point, keeping its step
//! size and error history (`Dopri5::resume`); a communication step much shorter than that
//! step is then one Kutta 3(2) step of 3 evaluations where its error estimate allows
//! (docs/performance.md, "Work-precision"). The outputs are computed when first read after
//! a step (`Simulation::try_outputs`; `do_step` computes them, `step_to` leaves them to the
//! reader), once per communication point. In the external
//! atmosphere mode the atmosphere is re-referenced at every communication point
//! (`z_ref` = the altitude there, `p_ref = P_atm_in`, `t_ref = T_atm_in`), so every
//! `do_step` restarts and no step passes the communication point.
//!
//! # Events
//!
//! After every accepted step the signed event functions of the modes (ZP full, SP slack,
//! ground; positive where the current mode is inconsistent) are checked at its end. When
//! one is positive, the integrator locates the earliest root on its dense output
//! (`Dopri5::locate_event`), the step is cut there, the mode switched
//! (touchdown also stops the aerobot) and the integrator restarted. An event located
//! beyond the communication point only cuts the step at the communication point; it is
//! found again in the next `do_step`.

//!
//! # Files
//!
//! The state and its accessors here; `report` (what a step reports), `validate` (the
//! parameter and input checks), `rhs` (the right-hand side, event functions and mode
//! switches), `launch` (the thermal equilibrium of the release and `Simulation::new`),
//! `stepping` (`do_step`, `step_to` and the integration between communication points),
//! `outputs` (the outputs and flags), `saved` (save and restore). The free-lift fill and
//! the launch's shape range are in [`crate::free_lift`], the errors of the launch and the
//! right-hand side in [`crate::errors`].

mod launch;
mod outputs;
mod report;
mod rhs;
mod saved;
mod stepping;
mod validate;

pub use crate::errors::{ModelError, RhsError};
pub use launch::shape_table_for;
pub use outputs::is_state_output;
pub use report::{InputWarnings, StepError, StepReport, TableWidening};
pub use saved::SavedSimulation;
use validate::same_inputs;
pub use validate::{validate_inputs, validate_params};

use serde::{Deserialize, Serialize};
use std::cell::Cell;
use std::fmt;
use std::sync::{Arc, OnceLock};

use crate::atmosphere::{AtmState, Atmosphere};
use crate::dynamics;
use crate::environment::{write_inputs, EnvironmentModel};
use crate::free_lift::{fill, start, start_in, Fixed, Start, GAS};
use crate::gas::Gas;
use crate::heat::{self, GasProps, HeatInput, Irradiance};
use crate::integrator::{Dopri5, IntegratorError, Options, ShortMethod};
use crate::shape::{ShapeDesign, ShapeError, ShapeFields, ShapeLoad, ShapeModel, ShapeOutput, ShapeRange};
use crate::thermal::{self, GasFlows, GasInventory, GasState, Modes};
use crate::transfer::{self, GasTransfer, TransferHardware, TransferState};
use crate::vars::{Inputs, Outputs, Params, ShapeRegime, ThermalInit};

/// Number of continuous states.
pub const N: usize = 15;
const Z: usize = 0;
const VZ: usize = 1;
const LAT: usize = 2;
const LON: usize = 3;
const VE: usize = 4;
const VN: usize = 5;
const T1: usize = 6;
const TZP: usize = 10;
const TSP: usize = 11;
const MZP: usize = 12;
const MSP: usize = 13;
const EPUMP: usize = 14;

/// The index of the SP burst among the located events (after the three mode switches).
const BURST_EVENT: usize = 3;

/// The `pump_stalled` flag rises when the pump runs with the SP gauge at this fraction of
/// its shut-off head `dP_pump_shutoff` (docs/robustness.md).
const PUMP_STALL_FRACTION: f64 = 0.9;
/// Most events handled within one communication step before giving up (chattering guard).
const MAX_EVENTS_PER_STEP: u32 = 200;

/// Widenings of the shape table's range allowed in one step (a step can leave it in
/// rho_diff and in M_net, each possibly past a first widening).
const MAX_TABLE_WIDENINGS: u32 = 4;

/// How far past a load that left the shape table's range the rebuilt range reaches, as a
/// fraction of the old span: a quarter, so that a steady descent rebuilds seldom.
const TABLE_WIDENING: f64 = 0.25;
/// Most accepted integrator steps within one communication step, dopri5.f's NMAX: about a
/// second of computing. A 1-day step at the default h_max of 60 s takes 1 440; a tiny h_max
/// (or a corrupt restored state) would otherwise keep one step running for hours.
pub const MAX_INTERNAL_STEPS_PER_STEP: u32 = 100_000;
/// Bisection iterations for an event time (resolves the step to 2^-60 of its length).
const EVENT_BISECTIONS: u32 = 60;
/// After an input change, a communication step no longer than this fraction of the
/// integrator's proposed step is taken as one low-order step (`Dopri5::step_short`, 2
/// or 3 evaluations) instead of a DOPRI5 step (7 evaluations, most of its reach thrown away at
/// the next change); its embedded estimate at the same tolerance decides, else DOPRI5
/// steps follow (docs/performance.md, "Work-precision").
const SHORT_STEP_FRACTION: f64 = 0.25;
/// The default low-order pair of those steps (docs/performance.md, "Work-precision").
pub const DEFAULT_SHORT_METHOD: Option<ShortMethod> = Some(ShortMethod::Kutta);

/// Everything one right-hand-side evaluation produces.
#[derive(Clone, Copy, Debug)]
pub struct Evaluation {
    pub dy: [f64; N],
    pub atm: AtmState,
    pub g: f64,
    pub gas: GasState,
    pub shape: ShapeOutput,
    pub transfer: GasTransfer,
    pub f_buoyancy: f64,
    /// The paper's drag vector (subtracted in Eq. 1) [N], east/north/up.
    pub f_drag: [f64; 3],
    pub m_total: f64,
    pub v_total: f64,
    /// The environment inputs the evaluation used (the built-in environment's at this time
    /// and place, or the held inputs).
    pub inputs: Inputs,
    /// Local solar time at the aerobot [h] (0 without a built-in environment).
    pub local_solar_time: f64,
    /// The outside convection of the envelope nodes (Eq. 25 with the model's external
    /// relation; docs/model.md).
    pub external_films: [heat::ExternalFilm; 4],
}

/// What a right-hand-side evaluation computes beyond the forces, the gas state and the flows.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Purpose {
    /// Everything, every shape output included ([`Simulation::evaluation`]).
    Full,
    /// The state's rates (the integrator, the steady state, the force at rest): of the
    /// shape only what the heat balance and the drag read ([`ShapeFields::Thermal`]; the
    /// others are NaN in this private evaluation).
    Rates,
    /// The outputs, which read the forces, gas state, flows and A_top, A_side: the shape as
    /// for `Rates`, no heat flows (Eqs. 19-25); the six temperature rates of `dy` are NaN.
    Outputs,
}

/// The read-only context of a right-hand-side evaluation.
struct Ctx<'a> {
    p: &'a Params,
    fixed: &'a Fixed,
    shape: &'a ShapeModel,
    atmosphere: &'a Atmosphere,
    inputs: &'a Inputs,
    env: Option<&'a dyn EnvironmentModel>,
    /// The last sample at a communication point ([`Sample`]), when the caller keeps one.
    memo: Option<&'a Memo>,
}

/// What one `step_to` keeps of the air at its communication points: the built-in
/// environment's last [`Sample`], or the atmosphere's last air (z and the air there; the
/// model's atmosphere is a function of z alone).
struct Memo {
    sample: Cell<Option<Sample>>,
    air: Cell<Option<(f64, AtmState)>>,
    /// The last solar zenith angle the right-hand side met and its (cos, sin): with the
    /// inputs held over a step every evaluation has the same sun.
    sun: Cell<Option<(f64, (f64, f64))>>,
    /// The last latitude and its cosine: without a meridional wind the latitude holds.
    lat: Cell<Option<(f64, f64)>>,
}

/// `f(x)`, from `cell` when it holds the value for the same bits of `x`, else computed and
/// kept there (no cell: computed).
fn memoized<T: Copy>(cell: Option<&Cell<Option<(f64, T)>>>, x: f64, f: impl FnOnce(f64) -> T) -> T {
    if let Some((key, value)) = cell.and_then(Cell::get) {
        if key.to_bits() == x.to_bits() {
            return value;
        }
    }
    let value = f(x);
    if let Some(c) = cell {
        c.set(Some((x, value)));
    }
    value
}

/// The inputs and the air at one time and place as the event functions and the flags read
/// them: the built-in environment's sample written onto the held inputs `base`, or the held
/// inputs and the atmosphere's air. The event functions at the end of a step, the flags at
/// the communication point and, after an input change, the next step's settle all read it
/// at the same (t, position): kept from one to the next (not with an external atmosphere,
/// which the inputs rebuild). The environment and the atmosphere are functions of (t,
/// position) alone, so a sample of the same point is the same sample.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    /// z, latitude, longitude (the state's).
    at: [f64; 3],
    /// The held inputs the environment wrote onto, and the result.
    base: Inputs,
    inputs: Inputs,
    air: AtmState,
}

impl Sample {
    fn is_at(&self, t: f64, y: &[f64; N]) -> bool {
        self.t == t && self.at == [y[Z], y[LAT], y[LON]]
    }
}

/// The dynamic part of the simulation (copied before a step, restored on failure).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Core {
    /// Communication time and the state there.
    t: f64,
    y: [f64; N],
    /// Modes at `t`; also the modes of the integrator's last step, which contains `t`.
    modes: Modes,
    ode: Dopri5<N>,
    inputs: Inputs,
    atmosphere: Atmosphere,
    /// The Boolean outputs a step reports the rise of ("began", logged once), at `t`.
    flags: Flags,
}

impl Core {
    /// To `t` within (or at the end of) the integrator's last step: its dense output.
    fn move_to(&mut self, t: f64) {
        self.y = if self.ode.t() == t { *self.ode.y() } else { self.ode.dense(t) };
        self.t = t;
    }
}

/// The Boolean outputs whose changes a step reports (logged once per occurrence,
/// docs/robustness.md), kept at each communication point without computing the outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Flags {
    sp_overpressure: bool,
    zp_overpressure: bool,
    pump_stalled: bool,
    zp_exhausted: bool,
    sun_up: bool,
    /// Raised once, by the step that located the burst (`advance`); terminal.
    sp_burst: bool,
}

/// The FLOATS aerobot model, ready to step.
///
/// Cloning is cheap: the shape table (tens to hundreds of kB, immutable once built) is
/// shared between clones. Serialization leaves the table out and records what it was built
/// from (design and range); deserialization takes it from the process-wide cache or
/// rebuilds it ([`SavedSimulation::restore`]). The table is a
/// deterministic function of the two, so a restored simulation continues bit for bit.
#[derive(Clone, Debug)]
pub struct Simulation {
    params: Params,
    fixed: Fixed,
    shape: Arc<ShapeModel>,
    core: Core,
    /// The built-in environment, if any (shared, immutable; not serialized: see
    /// [`Simulation::attach_environment`]).
    env: Option<Arc<dyn EnvironmentModel>>,
    /// Without `env`, the environment whose clock gives the `local_solar_time` output when
    /// the sun and fluxes come from the inputs ([`Simulation::attach_clock`]).
    clock: Option<Arc<dyn EnvironmentModel>>,
    /// The outputs at `core.t`, computed when first asked for (not serialized: a function
    /// of the state).
    outputs: OnceLock<Outputs>,
    /// The low-order pair for short steps after an input change (`None`: DOPRI5 only); a
    /// numerical setting, not serialized.
    short: Option<ShortMethod>,
    /// The last [`Sample`] of the built-in environment at a communication point (not
    /// serialized: a function of the time and place it was taken at).
    sample: Option<Sample>,
    /// The atmosphere's last air at a communication point without the built-in
    /// environment ([`Memo`]; not serialized).
    air_at: Option<(f64, AtmState)>,
}

/// Per-state absolute tolerance scales (multiplied by `rtol`): 1 km, 1 m/s, 0.01 rad,
/// 1 m/s, 300 K, the initial helium masses, 1 kJ.
fn atol(rtol: f64, m_zp: f64, m_sp: f64) -> [f64; N] {
    let mut s = [0.0; N];
    s[Z] = 1000.0;
    s[VZ] = 1.0;
    s[LAT] = 0.01;
    s[LON] = 0.01;
    s[VE] = 1.0;
    s[VN] = 1.0;
    s[T1..=TSP].fill(300.0);
    s[MZP] = m_zp.max(1e-3);
    s[MSP] = m_sp.max(1e-3);
    s[EPUMP] = 1000.0;
    s.map(|x| x * rtol)
}

/// The SP gauge pressure against the ZP gas and the ZP superpressure [Pa]. The model's gas
/// pressures are uniform and P_atm is taken at z, the ZP's base (its zero-pressure point
/// while slack): dP_ZP = 0 slack, the gas law's excess when full.
fn gauge_pressures(gs: &GasState, p_atm: f64) -> (f64, f64) {
    (gs.p_sp - gs.p_zp, gs.p_zp - p_atm)
}

fn wrap_lon_deg(lon_rad: f64) -> f64 {
    let d = lon_rad.to_degrees();
    d + 360.0 * ((180.0 - d) / 360.0).floor()
}

impl Simulation {
    fn ctx(&self) -> Ctx<'_> {
        Ctx {
            p: &self.params,
            fixed: &self.fixed,
            shape: &self.shape,
            atmosphere: &self.core.atmosphere,
            inputs: &self.core.inputs,
            env: self.env.as_deref(),
            memo: None,
        }
    }

    /// Attaches the built-in environment to a simulation restored from a saved state
    /// (serialization leaves it out): the same environment the saved simulation ran with,
    /// so that it continues bit for bit.
    pub fn attach_environment(&mut self, env: Option<Arc<dyn EnvironmentModel>>) {
        self.env = env;
    }

    /// The clock of the `local_solar_time` output when the simulation has no built-in
    /// environment (its sun and fluxes are the inputs): the environment the aerobot would
    /// fly in, asked only for the local solar time at the aerobot's own time and position.
    /// Not serialized: attached again after a restore, as the environment is.
    pub fn attach_clock(&mut self, clock: Option<Arc<dyn EnvironmentModel>>) {
        self.clock = clock;
        self.outputs = OnceLock::new();
    }

    /// The built-in environment, if the simulation has one.
    pub fn environment(&self) -> Option<&dyn EnvironmentModel> {
        self.env.as_deref()
    }

    /// Current (communication) time [s].
    pub fn time(&self) -> f64 {
        self.core.t
    }

    /// Outputs at the current time, computed on the first call after a step (one
    /// right-hand-side evaluation) and kept until the next. After [`do_step`](Self::do_step)
    /// and [`new`](Self::new) they are already computed.
    ///
    /// # Panics
    ///
    /// After [`step_to`](Self::step_to), if an output is not finite or the state cannot be
    /// evaluated: use [`try_outputs`](Self::try_outputs) there.
    pub fn outputs(&self) -> &Outputs {
        match self.try_outputs() {
            Ok(o) => o,
            Err(e) => panic!("the outputs at t = {} s cannot be computed: {e}", self.core.t),
        }
    }

    /// Outputs at the current time, computed on the first call after a step and kept until
    /// the next (no allocation). An output that is not finite, or a state that cannot be
    /// evaluated, is an error naming it.
    pub fn try_outputs(&self) -> Result<&Outputs, RhsError> {
        if let Some(o) = self.outputs.get() {
            return Ok(o);
        }
        let o = self.compute_outputs()?;
        Ok(self.outputs.get_or_init(|| o))
    }

    /// The low-order pair used for short steps after an input change ([`DEFAULT_SHORT_METHOD`]).
    pub fn short_method(&self) -> Option<ShortMethod> {
        self.short
    }

    /// Selects the low-order pair for short steps after an input change (`None`: DOPRI5
    /// steps only, no short step). A numerical setting for measurements; it is not
    /// saved with the state (a restored simulation has the default).
    pub fn set_short_method(&mut self, method: Option<ShortMethod>) {
        self.short = method;
    }

    /// The parameters the simulation was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The inputs in effect (clamped) since the last `do_step`.
    pub fn inputs(&self) -> &Inputs {
        &self.core.inputs
    }

    /// The continuous state at the current time (see the module docs for the order).
    pub fn state(&self) -> &[f64; N] {
        &self.core.y
    }

    /// The envelope and ground modes at the current time.
    pub fn modes(&self) -> Modes {
        self.core.modes
    }

    /// The integrator (step size, counters).
    pub fn integrator(&self) -> &Dopri5<N> {
        &self.core.ode
    }

    /// The shape model.
    pub fn shape(&self) -> &ShapeModel {
        &self.shape
    }

    /// The shape table as shared between clones (to re-share it when restoring a
    /// [`SavedSimulation`] built with the same design and range).
    pub fn shared_shape(&self) -> &Arc<ShapeModel> {
        &self.shape
    }

    /// The full right-hand-side evaluation at the current time (forces, flows, shape).
    pub fn evaluation(&self) -> Result<Evaluation, RhsError> {
        self.ctx().evaluate_with(self.core.modes, &self.core.y, self.core.t, Purpose::Full)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression for the fuzz finding of fuzz/deserialize_state: a restored state that
    /// the integrator stepped gave F_drag_z = -inf with fmi2OK. A non-finite output is now
    /// an error of the step, which leaves the simulation where it was.
    #[test]
    fn a_non_finite_output_fails_the_step_and_keeps_the_state() {
        let inputs = Inputs::default();
        let mut sim = Simulation::new(&Params::nevada(), &inputs, 0.0).expect("Nevada defaults initialize");
        // A vertical speed whose square overflows: the drag is infinite.
        sim.core.y[VZ] = 1e200;
        match sim.compute_outputs() {
            Err(RhsError::NotFinite { name, value }) => {
                assert!(!value.is_finite(), "{name} = {value}");
                let msg = RhsError::NotFinite { name, value }.to_string();
                assert!(msg.contains(name) && msg.contains("not finite"), "{msg}");
            }
            other => panic!("expected NotFinite, got {other:?}"),
        }
        // Stepping from there fails too (whichever check sees it first), and keeps the state.
        let (t, y) = (sim.time(), sim.core.y);
        sim.core.ode.restart(t, y);
        assert!(sim.do_step(t + 1.0, &inputs).is_err());
        assert_eq!(sim.time(), t);
        assert_eq!(sim.core.y, y);
    }
}
