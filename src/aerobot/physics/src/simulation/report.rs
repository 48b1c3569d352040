//! What a step reports: its errors, the input warnings and the report of its events.

use super::*;

/// Why a `do_step` failed. The simulation is left at its state before the call
/// (`last_successful_time`), so the caller can report fmi2Discard / fmi2Error and go on.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// `t_end` is not finite or not after the current time.
    InvalidTime { t: f64, t_end: f64 },
    /// An input was rejected.
    Input(ModelError),
    /// The integration failed (right-hand side, step size underflow, ...).
    Integration { t: f64, error: IntegratorError<RhsError> },
    /// The modes switched more than `MAX_EVENTS_PER_STEP` times in one step.
    TooManyEvents { t: f64 },
    /// More than `MAX_INTERNAL_STEPS_PER_STEP` integrator steps in one step.
    TooManyInternalSteps { t: f64, t_end: f64, h_max: f64 },
    /// The SP gauge pressure reached the burst pressure `sp_burst_factor * dP_SP_max` at
    /// `t`: a terminal event. Unlike the other errors the simulation is left at `t` (its
    /// outputs there, `sp_burst` raised) and refuses every later step.
    SpBurst { t: f64, burst_pressure: f64 },
}

impl StepError {
    /// The time the simulation is at (the start of the failed step).
    pub fn last_successful_time(&self, sim: &Simulation) -> f64 {
        sim.time()
    }

    /// Whether the simulation cannot go on (the SP burst): the importer must stop.
    pub fn is_terminal(&self) -> bool {
        matches!(self, StepError::SpBurst { .. })
    }
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::InvalidTime { t, t_end } => write!(
                f,
                "communication point t_end = {t_end} s must be finite and after the current time {t} s"
            ),
            StepError::Input(e) => e.fmt(f),
            StepError::Integration { t, error } => {
                write!(f, "integration failed (last good time {t} s): {error}")
            }
            StepError::TooManyEvents { t } => write!(
                f,
                "more than {MAX_EVENTS_PER_STEP} envelope/ground mode switches in one step near t = {t} s"
            ),
            StepError::TooManyInternalSteps { t, t_end, h_max } => write!(
                f,
                "more than {MAX_INTERNAL_STEPS_PER_STEP} internal steps in the step from t = {t} s to \
                 {t_end} s (h_max = {h_max:e} s): use shorter communication steps or a larger h_max"
            ),
            StepError::SpBurst { t, burst_pressure } => write!(
                f,
                "the SP burst at t = {t} s: its gauge pressure dP_SP reached sp_burst_factor * dP_SP_max \
                 = {burst_pressure} Pa; the flight is over (outputs at the burst, no further steps)"
            ),
        }
    }
}

impl std::error::Error for StepError {}

/// Inputs that were accepted after clamping (each is a warning for the FMU log).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputWarnings {
    /// The given pump command, if it was outside 0..1 and clamped.
    pub pump_cmd: Option<f64>,
    /// The given vent command, if it was outside 0..1 and clamped.
    pub vent_cmd: Option<f64>,
}

impl InputWarnings {
    pub fn any(&self) -> bool {
        self.pump_cmd.is_some() || self.vent_cmd.is_some()
    }
}

impl fmt::Display for InputWarnings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut sep = "";
        for (name, v) in [("pump_cmd", self.pump_cmd), ("vent_cmd", self.vent_cmd)] {
            if let Some(v) = v {
                write!(f, "{sep}{name} = {v} is outside 0..1, clamped to {}", v.clamp(0.0, 1.0))?;
                sep = "; ";
            }
        }
        Ok(())
    }
}

/// What happened during a `do_step` besides the integration (for the FMU log).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    pub warnings: InputWarnings,
    /// Mode switches during the step: time of the last one of each kind.
    pub zp_filled: Option<f64>,
    pub zp_unfilled: Option<f64>,
    pub sp_went_slack: Option<f64>,
    pub sp_went_taut: Option<f64>,
    pub touched_down: Option<f64>,
    pub lifted_off: Option<f64>,
    /// The SP gauge pressure exceeds `dP_SP_max` at the end of the step, and did not before.
    pub sp_overpressure_began: bool,
    /// The ZP superpressure exceeds `dP_ZP_max` at the end of the step, and did not before.
    pub zp_overpressure_began: bool,
    /// The pump stalled against the SP (the `pump_stalled` output rose) in this step.
    pub pump_stalled_began: bool,
    /// The pump ran the ZP out of helium (the `zp_exhausted` output rose) in this step.
    pub zp_exhausted_began: bool,
    /// The sun rose or set at the aerobot in this step (the `sun_up` output changed).
    pub sunrise: bool,
    pub sunset: bool,
    /// Number of accepted internal steps taken in this call.
    pub internal_steps: u32,
    /// The flight left the shape table's load range in this step and the table was rebuilt
    /// over a wider one (docs/model.md, "Shape table range"): the last widening.
    pub shape_table_widened: Option<TableWidening>,
}

/// A widening of the shape table's load range during a step: the load group that left the
/// range, its value, and the new range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TableWidening {
    pub name: &'static str,
    pub value: f64,
    pub rho_diff: [f64; 2],
    pub m_net: [f64; 2],
}

impl fmt::Display for StepReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut sep = "";
        if self.warnings.any() {
            write!(f, "{}", self.warnings)?;
            sep = "; ";
        }
        let items = [
            (self.zp_filled, "the ZP became fully inflated (it now holds superpressure)"),
            (self.zp_unfilled, "the ZP is no longer fully inflated"),
            (self.sp_went_slack, "the SP went slack (its pressure fell to the ZP pressure)"),
            (self.sp_went_taut, "the SP is taut again"),
            (self.touched_down, "ground contact: the aerobot rests on the ground"),
            (self.lifted_off, "lift-off from the ground"),
        ];
        for (t, msg) in items {
            if let Some(t) = t {
                write!(f, "{sep}t = {t} s: {msg}")?;
                sep = "; ";
            }
        }
        let began = [
            (self.sp_overpressure_began, "SP gauge pressure above dP_SP_max"),
            (self.zp_overpressure_began, "ZP superpressure above dP_ZP_max"),
            (
                self.pump_stalled_began,
                "the pump stalled: it works against 90 % of its shut-off head dP_pump_shutoff",
            ),
            (self.zp_exhausted_began, "the ZP's helium is exhausted: the pump starves"),
            (self.sunrise, "sunrise at the aerobot"),
            (self.sunset, "sunset at the aerobot"),
        ];
        for (_, msg) in began.into_iter().filter(|(on, _)| *on) {
            write!(f, "{sep}{msg}")?;
            sep = "; ";
        }
        if let Some(w) = self.shape_table_widened {
            write!(
                f,
                "{sep}the flight left the shape table's load range ({} = {}): table rebuilt over \
                 rho_diff [{}, {}] kg/m3, M_net [{}, {}] kg",
                w.name, w.value, w.rho_diff[0], w.rho_diff[1], w.m_net[0], w.m_net[1]
            )?;
        }
        Ok(())
    }
}
