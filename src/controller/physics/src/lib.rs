//! # controller-physics: altitude hold for the variable-altitude aerobot
//!
//! The control law behind `controller.fmu` (docs/controller.md), as plain Rust: no FFI, no
//! FMI. Venting (SP -> ZP) adds ZP volume and so buoyancy: the aerobot rises; pumping
//! (ZP -> SP) takes it away: the aerobot sinks (paper Eqs. 1, 3-4).
//!
//! The plant is slow and nearly integrating: a vent changes the buoyancy at once, but the
//! altitude reaches its new equilibrium only over minutes (tens of minutes on Venus), and
//! helium moved cannot be moved back for free. A law that acts on the altitude error
//! alone keeps venting until the error is gone, by which time the aerobot is still
//! climbing and overshoots into a pump, and so on: a limit cycle. This law therefore
//!
//! - acts on the *predicted* error `e_p = (z - z_target) + lead_time * dz/dt`, the error
//!   the aerobot will have `lead_time` seconds from now if it keeps its rate, so a
//!   transfer stops while the aerobot is still moving towards the target;
//! - starts a transfer only when `|e_p|` exceeds the hold band `hold_fraction * deadband`
//!   (smaller than the deadband, so the aerobot is put back well inside it) and stops it
//!   when `e_p` has crossed zero (hysteresis: no chattering at a threshold);
//! - commands in proportion to the predicted error (full command from one deadband out),
//!   so small corrections are small;
//! - never vents while the SP gauge is at or below `dP_SP_min` (the SP must stay taut) and
//!   never pumps while it is at or above `dP_SP_max` (its rating).
//!
//! The rate is the finite difference of `z` between successive updates, smoothed by a
//! first-order filter of time constant `rate_time_constant` (seconds, not steps, so the
//! estimate does not depend on the communication step). The one-step difference alone
//! differentiates every step's kick of a transfer, and `lead_time` multiplies it: with a
//! master that delivers the commands a step late (Jacobi) the prediction then swings
//! across the hold band every few steps, a pump/vent limit cycle (docs/controller.md).
//! A sample that implies a speed above `max_rate` (a master's initial zero, a restart)
//! restarts the estimate instead of being believed.

use serde::{Deserialize, Serialize};

/// The controller's parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Half-width of the band around `z_target` the aerobot is to be kept in [m].
    pub deadband: f64,
    /// The hold band, as a fraction of the deadband: a transfer starts when the predicted
    /// error leaves `hold_fraction * deadband` (0 < hold_fraction <= 1).
    pub hold_fraction: f64,
    /// How far ahead the error is predicted from the rate [s].
    pub lead_time: f64,
    /// No venting at or below this SP gauge pressure [Pa].
    pub dp_sp_min: f64,
    /// No pumping at or above this SP gauge pressure [Pa].
    pub dp_sp_max: f64,
    /// A rate estimate above this speed [m/s] is not believed (restarts the estimate).
    pub max_rate: f64,
    /// Time constant of the first-order filter on the rate estimate [s]; 0 takes the
    /// one-step finite difference as it is.
    pub rate_time_constant: f64,
}

impl Params {
    /// The limits of an aerobot design: pumping stops at its SP rating `dp_sp_max`; venting
    /// stops at `dp_vent_linear`, the gauge below which the model's vent flow has already
    /// left the orifice law for its vanishing linear branch (paper Eq. 4): the SP is then
    /// near slack and venting no longer moves helium.
    pub fn for_aerobot(aerobot: &aerobot_physics::Params) -> Self {
        Params {
            deadband: 100.0,
            hold_fraction: 0.5,
            lead_time: 600.0,
            dp_sp_min: aerobot.dp_vent_linear,
            dp_sp_max: aerobot.dp_sp_max,
            max_rate: 50.0,
            rate_time_constant: 300.0,
        }
    }

    /// Every parameter finite and in its range; the message names the parameter and value.
    pub fn check(&self) -> Result<(), String> {
        let positive = [("deadband", self.deadband), ("max_rate", self.max_rate)];
        for (name, x) in positive {
            if !(x > 0.0) || !x.is_finite() {
                return Err(format!("{name} = {x:?}: must be a positive finite number"));
            }
        }
        if !(self.hold_fraction > 0.0 && self.hold_fraction <= 1.0) {
            return Err(format!("hold_fraction = {:?}: must be in (0, 1]", self.hold_fraction));
        }
        for (name, x) in [("lead_time", self.lead_time), ("rate_time_constant", self.rate_time_constant)] {
            if !(x >= 0.0) || !x.is_finite() {
                return Err(format!("{name} = {x:?}: must be a finite number >= 0"));
            }
        }
        for (name, x) in [("dP_SP_min", self.dp_sp_min), ("dP_SP_max", self.dp_sp_max)] {
            if !x.is_finite() {
                return Err(format!("{name} = {x:?}: not a finite number"));
            }
        }
        if !(self.dp_sp_min < self.dp_sp_max) {
            return Err(format!(
                "dP_SP_min = {:?} must be below dP_SP_max = {:?}",
                self.dp_sp_min, self.dp_sp_max
            ));
        }
        Ok(())
    }
}

impl Default for Params {
    /// The limits of the model's default aerobot (the Nevada prototype).
    fn default() -> Self {
        Params::for_aerobot(&aerobot_physics::Params::default())
    }
}

/// What the controller reads at each update.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Altitude [m].
    pub z: f64,
    /// SP gauge pressure [Pa].
    pub dp_sp: f64,
    /// Target altitude [m].
    pub z_target: f64,
}

/// What the controller is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    Hold = 0,
    Vent = 1,
    Pump = 2,
}

/// The controller's outputs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    pub pump_cmd: f64,
    pub vent_cmd: f64,
    pub mode: Mode,
    /// The estimated vertical rate [m/s] (0 until two samples).
    pub rate: f64,
    /// The predicted error `z - z_target + lead_time * rate` [m].
    pub predicted_error: f64,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs { pump_cmd: 0.0, vent_cmd: 0.0, mode: Mode::Hold, rate: 0.0, predicted_error: 0.0 }
    }
}

/// Every value of the controller FMU (what its variable table reads and writes).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Values {
    pub params: Params,
    pub inputs: Inputs,
    pub outputs: Outputs,
}

impl Default for Inputs {
    /// At rest on the target (both 0): the controller holds until a master sets them.
    fn default() -> Self {
        Inputs { z: 0.0, dp_sp: 0.0, z_target: 0.0 }
    }
}

/// The controller's state between updates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    mode: Option<Mode>,
    last: Option<(f64, f64)>,
    rate: f64,
    /// A believed difference has started the filter.
    rate_started: bool,
    outputs: Outputs,
}

impl Controller {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// The outputs at `t` for these inputs without committing them: what [`update`]
    /// would return. A master may set the inputs at one time several times (iterating)
    /// before the step; only the update at the step is kept.
    ///
    /// [`update`]: Controller::update
    pub fn evaluate(&self, p: &Params, t: f64, u: &Inputs) -> Result<Outputs, String> {
        self.clone().update(p, t, u)
    }

    /// The commands for time `t` from the inputs sampled at `t`. Rejects a non-finite
    /// input by name (the state is then unchanged).
    pub fn update(&mut self, p: &Params, t: f64, u: &Inputs) -> Result<Outputs, String> {
        for (name, x) in [("time", t), ("z", u.z), ("dP_SP", u.dp_sp), ("z_target", u.z_target)] {
            if !x.is_finite() {
                return Err(format!("{name} = {x:?}: not a finite number"));
            }
        }
        // Rate from the last sample, filtered; an implausible speed restarts the estimate.
        match self.last {
            Some((t0, z0)) if t > t0 => {
                let r = (u.z - z0) / (t - t0);
                if r.abs() > p.max_rate {
                    self.rate = 0.0;
                    self.rate_started = false;
                } else if !self.rate_started || p.rate_time_constant == 0.0 {
                    self.rate = r;
                    self.rate_started = true;
                } else {
                    // Exact first-order filter over the interval: the same time constant
                    // whatever the step.
                    let a = 1.0 - (-(t - t0) / p.rate_time_constant).exp();
                    self.rate += a * (r - self.rate);
                }
            }
            _ => {}
        }
        self.last = Some((t, u.z));

        let e_p = u.z - u.z_target + p.lead_time * self.rate;
        let hold = p.hold_fraction * p.deadband;
        let mode = self.mode.unwrap_or(Mode::Hold);
        let mut next = match mode {
            // Hysteresis: start beyond the hold band, stop once the prediction crossed 0.
            Mode::Hold if e_p < -hold => Mode::Vent,
            Mode::Hold if e_p > hold => Mode::Pump,
            Mode::Vent if e_p >= 0.0 => Mode::Hold,
            Mode::Pump if e_p <= 0.0 => Mode::Hold,
            m => m,
        };
        // The SP gauge limits override the law.
        if (next == Mode::Vent && u.dp_sp <= p.dp_sp_min) || (next == Mode::Pump && u.dp_sp >= p.dp_sp_max) {
            next = Mode::Hold;
        }
        // Proportional to the predicted error, full from one deadband out.
        let cmd = (e_p.abs() / p.deadband).min(1.0);
        self.mode = Some(next);
        self.outputs = Outputs {
            pump_cmd: if next == Mode::Pump { cmd } else { 0.0 },
            vent_cmd: if next == Mode::Vent { cmd } else { 0.0 },
            mode: next,
            rate: self.rate,
            predicted_error: e_p,
        };
        Ok(self.outputs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> Params {
        Params {
            deadband: 100.0,
            hold_fraction: 0.5,
            lead_time: 100.0,
            dp_sp_min: 10.0,
            dp_sp_max: 1000.0,
            max_rate: 20.0,
            rate_time_constant: 0.0,
        }
    }

    fn u(z: f64, z_target: f64) -> Inputs {
        Inputs { z, dp_sp: 500.0, z_target }
    }

    #[test]
    fn defaults_are_the_aerobots_limits() {
        let a = aerobot_physics::Params::default();
        let c = Params::default();
        assert_eq!(c.dp_sp_max, a.dp_sp_max);
        assert_eq!(c.dp_sp_min, a.dp_vent_linear);
        c.check().unwrap();
    }

    #[test]
    fn vents_below_pumps_above_holds_inside() {
        let mut c = Controller::new();
        let o = c.update(&p(), 0.0, &u(800.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Vent);
        assert_eq!((o.vent_cmd, o.pump_cmd), (1.0, 0.0));
        let mut c = Controller::new();
        let o = c.update(&p(), 0.0, &u(1200.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Pump);
        assert_eq!((o.vent_cmd, o.pump_cmd), (0.0, 1.0));
        let mut c = Controller::new();
        let o = c.update(&p(), 0.0, &u(1040.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Hold);
        assert_eq!((o.vent_cmd, o.pump_cmd), (0.0, 0.0));
    }

    #[test]
    fn hysteresis_keeps_venting_until_the_prediction_crosses_zero() {
        let mut c = Controller::new();
        c.update(&p(), 0.0, &u(900.0, 1000.0)).unwrap();
        // Still 30 m low, rising 0.1 m/s: predicted -20 m, inside the hold band, but venting
        // continues until the prediction reaches the target.
        let o = c.update(&p(), 700.0, &u(970.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Vent);
        assert!((o.vent_cmd - 0.2).abs() < 1e-12, "{o:?}");
        let o = c.update(&p(), 800.0, &u(990.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Hold, "{o:?}");
    }

    #[test]
    fn the_rate_lead_stops_a_transfer_early() {
        let mut c = Controller::new();
        c.update(&p(), 0.0, &u(700.0, 1000.0)).unwrap();
        // 200 m low but climbing at 2 m/s: predicted +0 -> stop venting.
        let o = c.update(&p(), 50.0, &u(800.0, 1000.0)).unwrap();
        assert_eq!(o.mode, Mode::Hold, "{o:?}");
        assert!((o.rate - 2.0).abs() < 1e-12);
    }

    #[test]
    fn an_implausible_jump_is_not_a_rate() {
        // fmpy's SSP master starts connectors at 0: z = 0 at t = 0, then the real altitude.
        let mut c = Controller::new();
        c.update(&p(), 0.0, &Inputs { z: 0.0, dp_sp: 0.0, z_target: 0.0 }).unwrap();
        let o = c.update(&p(), 1.0, &u(1300.0, 1300.0)).unwrap();
        assert_eq!(o.rate, 0.0);
        assert_eq!(o.mode, Mode::Hold);
    }

    #[test]
    fn gauge_limits_override_the_law() {
        let mut c = Controller::new();
        let o = c.update(&p(), 0.0, &Inputs { z: 500.0, dp_sp: 10.0, z_target: 1000.0 }).unwrap();
        assert_eq!((o.mode, o.vent_cmd), (Mode::Hold, 0.0));
        let mut c = Controller::new();
        let o = c.update(&p(), 0.0, &Inputs { z: 1500.0, dp_sp: 1000.0, z_target: 1000.0 }).unwrap();
        assert_eq!((o.mode, o.pump_cmd), (Mode::Hold, 0.0));
    }

    #[test]
    fn bad_values_are_refused_by_name() {
        let mut c = Controller::new();
        let e = c.update(&p(), 0.0, &Inputs { z: f64::NAN, dp_sp: 0.0, z_target: 0.0 }).unwrap_err();
        assert!(e.starts_with("z = NaN"), "{e}");
        assert_eq!(c, Controller::new());
        let e = Params { deadband: -1.0, ..p() }.check().unwrap_err();
        assert!(e.starts_with("deadband = -1.0"), "{e}");
        let e = Params { dp_sp_min: 2000.0, ..p() }.check().unwrap_err();
        assert!(e.contains("dP_SP_min = 2000.0"), "{e}");
    }

    /// A toy plant with the aerobot's character: the command moves the equilibrium altitude
    /// (integrating), the altitude follows it with a first-order lag. The law settles inside
    /// the deadband, without a limit cycle, for a lag shorter than its lead.
    #[test]
    fn settles_on_a_lagging_integrating_plant() {
        let p = Params { deadband: 100.0, hold_fraction: 0.5, lead_time: 300.0, ..p() };
        for (tau, speed) in [(120.0, 1.0), (300.0, 2.0)] {
            let mut c = Controller::new();
            let (mut z, mut z_eq, dt) = (0.0f64, 0.0f64, 5.0);
            let mut switches = 0;
            let mut last_mode = Mode::Hold;
            for k in 0..4000 {
                let t = k as f64 * dt;
                let o = c.update(&p, t, &u(z, 2000.0)).unwrap();
                if o.mode != last_mode {
                    switches += 1;
                    last_mode = o.mode;
                }
                z_eq += speed * (o.vent_cmd - o.pump_cmd) * dt;
                z += (z_eq - z) / tau * dt;
                if t > 12000.0 {
                    assert!((z - 2000.0).abs() <= p.deadband, "tau {tau}: z = {z} at t = {t}");
                }
            }
            assert!(switches < 12, "tau {tau}: {switches} mode switches");
        }
    }

    #[test]
    fn the_rate_filter_has_a_time_constant_in_seconds_not_steps() {
        // From rest, the aerobot starts climbing at 1 m/s at t = 0: after one time constant
        // the estimate has 1 - 1/e of it, at a 10 s and at a 60 s step alike.
        let p = Params { rate_time_constant: 300.0, lead_time: 0.0, ..p() };
        for dt in [10.0, 60.0] {
            let mut c = Controller::new();
            c.update(&p, -dt, &u(1000.0, 1000.0)).unwrap();
            c.update(&p, 0.0, &u(1000.0, 1000.0)).unwrap();
            let mut t = 0.0;
            let mut rate = 0.0;
            while t < 300.0 - 1e-9 {
                t += dt;
                rate = c.update(&p, t, &u(1000.0 + t, 1000.0)).unwrap().rate;
            }
            assert!((rate - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "dt {dt}: rate {rate}");
        }
    }

    #[test]
    fn a_one_step_kick_is_not_taken_for_a_rate() {
        // One 60 s step of 60 m (a transfer's kick) among steps at rest: the one-step
        // difference reads 1 m/s, the filter a fraction 1 - exp(-60/300) of it.
        let p = Params { rate_time_constant: 300.0, ..p() };
        let mut c = Controller::new();
        c.update(&p, 0.0, &u(1000.0, 1000.0)).unwrap();
        c.update(&p, 60.0, &u(1000.0, 1000.0)).unwrap();
        let o = c.update(&p, 120.0, &u(1060.0, 1000.0)).unwrap();
        assert!((o.rate - (1.0 - (-0.2f64).exp())).abs() < 1e-12, "{o:?}");
        let mut c = Controller::new();
        let p0 = Params { rate_time_constant: 0.0, ..p };
        c.update(&p0, 60.0, &u(1000.0, 1000.0)).unwrap();
        assert_eq!(c.update(&p0, 120.0, &u(1060.0, 1000.0)).unwrap().rate, 1.0);
    }

    #[test]
    fn an_implausible_jump_restarts_the_filter() {
        let p = Params { rate_time_constant: 300.0, ..p() };
        let mut c = Controller::new();
        c.update(&p, 0.0, &Inputs { z: 0.0, dp_sp: 0.0, z_target: 0.0 }).unwrap();
        assert_eq!(c.update(&p, 1.0, &u(1300.0, 1300.0)).unwrap().rate, 0.0);
        // The next believed difference starts the estimate afresh, unfiltered.
        assert_eq!(c.update(&p, 2.0, &u(1302.0, 1300.0)).unwrap().rate, 2.0);
    }

    #[test]
    fn the_filter_time_constant_is_checked_by_name() {
        let e = Params { rate_time_constant: -1.0, ..p() }.check().unwrap_err();
        assert!(e.starts_with("rate_time_constant = -1.0"), "{e}");
        let e = Params { rate_time_constant: f64::INFINITY, ..p() }.check().unwrap_err();
        assert!(e.starts_with("rate_time_constant = inf"), "{e}");
    }

    /// The toy plant again, with a fast lag (60 s, the rate follows a transfer within a
    /// step) and the commands applied a step late (a Jacobi master). The one-step
    /// difference times the 1200 s lead then swings the prediction across the hold band:
    /// a limit cycle beyond the deadband (887 m at 60 s steps, 721 m at 30 s). The filtered
    /// rate keeps it inside (260 m, 217 m).
    #[test]
    fn a_one_step_command_delay_stays_in_the_deadband_with_the_filtered_rate() {
        let run = |rate_time_constant: f64, dt: f64| {
            let p =
                Params { deadband: 500.0, hold_fraction: 0.5, lead_time: 1200.0, rate_time_constant, ..p() };
            let (tau, speed) = (60.0, 3.0);
            let mut c = Controller::new();
            let (mut z, mut z_eq) = (0.0f64, 0.0f64);
            let mut late = (0.0, 0.0);
            let mut worst = 0.0f64;
            for k in 0..(40000.0 / dt) as usize {
                let t = k as f64 * dt;
                let o = c.update(&p, t, &u(z, 2000.0)).unwrap();
                let (vent, pump) = late;
                late = (o.vent_cmd, o.pump_cmd);
                z_eq += speed * (vent - pump) * dt;
                z += (z_eq - z) * (1.0 - (-dt / tau).exp());
                if t > 20000.0 {
                    worst = worst.max((z - 2000.0).abs());
                }
            }
            worst
        };
        for dt in [30.0, 60.0] {
            let (filtered, unfiltered) = (run(300.0, dt), run(0.0, dt));
            assert!(filtered <= 500.0, "filtered, dt {dt}: {filtered} m");
            assert!(unfiltered > 500.0, "unfiltered, dt {dt}: {unfiltered} m");
        }
    }
}
