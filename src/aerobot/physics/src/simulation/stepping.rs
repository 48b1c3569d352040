//! Co-simulation stepping: `do_step`, `step_to`, the shape table widening, and the
//! integration between communication points with its events.

use super::*;

impl Simulation {
    /// Advances to `t_end` with `inputs` held constant and computes the outputs there. On
    /// error the simulation keeps its state at the start of the call.
    pub fn do_step(&mut self, t_end: f64, inputs: &Inputs) -> Result<StepReport, StepError> {
        let backup = self.core.clone();
        let mut report = self.step_to(t_end, inputs)?;
        let mut outputs = self.try_outputs().map(|_| ());
        if let Err(RhsError::Shape(e)) = &outputs {
            if let Some(w) = self.widen_shape_table(e) {
                report.shape_table_widened = Some(w);
                outputs = self.try_outputs().map(|_| ());
            }
        }
        match outputs {
            Ok(()) => Ok(report),
            Err(error) => {
                let t = backup.t;
                self.core = backup;
                self.outputs = OnceLock::new();
                Err(StepError::Integration { t, error: IntegratorError::Rhs { t: self.core.t, error } })
            }
        }
    }

    /// Advances to `t_end` with `inputs` held constant, leaving the outputs to be computed
    /// when asked for ([`try_outputs`](Self::try_outputs)): what a co-simulation step
    /// costs when the master reads no output, or reads them later. On error the simulation
    /// keeps its state at the start of the call.
    ///
    /// A step that takes the load outside the shape table's range (a descent far below the
    /// design range, say) is retried with the table rebuilt over a wider range
    /// ([`StepReport::shape_table_widened`]; up to `MAX_TABLE_WIDENINGS` times per call).
    pub fn step_to(&mut self, t_end: f64, inputs: &Inputs) -> Result<StepReport, StepError> {
        let mut widened = None;
        let mut tries = 0;
        loop {
            match self.step_once(t_end, inputs) {
                Ok(mut report) => {
                    report.shape_table_widened = widened;
                    return Ok(report);
                }
                Err(e) => {
                    let StepError::Integration {
                        error: IntegratorError::Rhs { error: RhsError::Shape(s), .. },
                        ..
                    } = &e
                    else {
                        return Err(e);
                    };
                    if tries == MAX_TABLE_WIDENINGS {
                        return Err(e);
                    }
                    tries += 1;
                    widened = Some(self.widen_shape_table(s).ok_or(e)?);
                    // the integrator's FSAL stage and dense output came from the old table
                    self.core.ode.restart(self.core.t, self.core.y);
                }
            }
        }
    }

    /// Rebuilds the shape table over a range widened past a load that left it (`error`
    /// an [`ShapeError::OutOfTableRange`]): the range's end beyond the load moves past it by
    /// up to `TABLE_WIDENING` of the span. None when `error` is another error or the wider
    /// table cannot be built (the step then fails with its own error).
    pub(super) fn widen_shape_table(&mut self, error: &ShapeError) -> Option<TableWidening> {
        let ShapeError::OutOfTableRange { name, value, min, max } = *error else {
            return None;
        };
        let mut range = self.shape.range().clone();
        let span = match name {
            "rho_diff" => &mut range.rho_diff,
            "M_net" => &mut range.m_net,
            _ => return None,
        };
        // in whole steps of the padding, so that runs leaving the range alike get the same
        // table (built once per process, [`ShapeModel::shared`]); by at most the old span
        // at a time, so that one widening's build stays as cheap as the first table's (a
        // load far out, a corrupt state say, takes several widenings and then fails)
        let pad = TABLE_WIDENING * (max - min);
        let steps = |d: f64| pad * ((d / pad).floor() + 1.0).min(1.0 / TABLE_WIDENING);
        if value > max {
            span[1] = max + steps(value - max);
        } else if value < min {
            span[0] = min - steps(min - value);
        } else {
            return None;
        }
        if name == "rho_diff" {
            // a density difference is positive: widen towards zero by halving at most
            span[0] = span[0].max(0.5 * min);
        }
        let shape = ShapeModel::shared(self.shape.design(), &range).ok()?;
        self.shape = Arc::new(shape);
        self.outputs = OnceLock::new();
        Some(TableWidening { name, value, rho_diff: range.rho_diff, m_net: range.m_net })
    }

    pub(super) fn step_once(&mut self, t_end: f64, inputs: &Inputs) -> Result<StepReport, StepError> {
        if !(t_end.is_finite() && t_end > self.core.t) {
            return Err(StepError::InvalidTime { t: self.core.t, t_end });
        }
        if self.core.flags.sp_burst {
            let burst_pressure = self.params.sp_burst_factor * self.params.dp_sp_max;
            return Err(StepError::SpBurst { t: self.core.t, burst_pressure });
        }
        let (inputs, warnings) = validate_inputs(inputs, &self.params).map_err(StepError::Input)?;
        let was = self.core.flags;
        // The last sample, kept in the simulation between steps (a `Cell` there would not
        // be `Sync`); only the built-in environment's is worth copying.
        let memo = Memo {
            sample: Cell::new(None),
            air: Cell::new(self.air_at),
            sun: Cell::new(None),
            lat: Cell::new(None),
        };
        if self.env.is_some() {
            memo.sample.set(self.sample.take());
        }
        // With the inputs held, a step that ends inside the integrator's last step is served
        // by its dense output (that step's events were located when it was taken).
        let dense_only = !self.params.external_atmosphere
            && same_inputs(&inputs, &self.core.inputs, self.env.is_none())
            && t_end <= self.core.ode.t();
        let mut report =
            if dense_only { self.interpolate(t_end, &memo)? } else { self.integrate(t_end, &inputs, &memo)? };
        self.air_at = memo.air.get();
        if self.env.is_some() {
            self.sample = memo.sample.into_inner();
        }
        self.outputs = OnceLock::new();
        let now = self.core.flags;
        report.warnings = warnings;
        report.sp_overpressure_began = now.sp_overpressure && !was.sp_overpressure;
        report.zp_overpressure_began = now.zp_overpressure && !was.zp_overpressure;
        report.pump_stalled_began = now.pump_stalled && !was.pump_stalled;
        report.zp_exhausted_began = now.zp_exhausted && !was.zp_exhausted;
        report.sunrise = now.sun_up && !was.sun_up;
        report.sunset = !now.sun_up && was.sun_up;
        Ok(report)
    }

    /// A step to `t_end` within the integrator's last step: only t, y and the flags move,
    /// so only t and y are restored on failure (no copy of the integrator).
    fn interpolate(&mut self, t_end: f64, memo: &Memo) -> Result<StepReport, StepError> {
        let (t0, y0) = (self.core.t, self.core.y);
        self.core.move_to(t_end);
        match self.flags(Some(memo)) {
            Ok(now) => {
                self.core.flags = now;
                Ok(StepReport::default())
            }
            Err(error) => {
                (self.core.t, self.core.y) = (t0, y0);
                Err(StepError::Integration { t: t0, error: IntegratorError::Rhs { t: t_end, error } })
            }
        }
    }

    /// A step to `t_end` that integrates: on failure the simulation is restored to its state
    /// at the start, except at the SP burst (terminal: `advance` leaves it there).
    fn integrate(&mut self, t_end: f64, inputs: &Inputs, memo: &Memo) -> Result<StepReport, StepError> {
        let backup = self.core.clone();
        let t0 = self.core.t;
        let result = self.advance(t_end, inputs, memo).and_then(|report| {
            let now = self.flags(Some(memo)).map_err(|error| StepError::Integration {
                t: t0,
                error: IntegratorError::Rhs { t: t_end, error },
            })?;
            self.core.flags = now;
            Ok(report)
        });
        if let Err(e) = &result {
            if !matches!(e, StepError::SpBurst { .. }) {
                self.core = backup;
            }
        }
        result
    }

    pub(super) fn advance(
        &mut self,
        t_end: f64,
        inputs: &Inputs,
        memo: &Memo,
    ) -> Result<StepReport, StepError> {
        let mut report = StepReport::default();
        let external = self.params.external_atmosphere;
        let t0 = self.core.t;
        let integration = |error| StepError::Integration { t: t0, error };
        let rhs_err =
            |error: RhsError| StepError::Integration { t: t0, error: IntegratorError::Rhs { t: t0, error } };
        let mut resumed = false;
        if external || !same_inputs(inputs, &self.core.inputs, self.env.is_none()) {
            self.core.inputs = *inputs;
            if external {
                self.core.atmosphere = Atmosphere::external(
                    self.params.site.planet,
                    self.core.y[Z],
                    inputs.p_atm_in,
                    inputs.t_atm_in,
                    inputs.lapse_rate_in,
                )
                .map_err(|e| StepError::Input(ModelError::Atmosphere(e)))?;
            }
            // Restart from the communication point (the step past it used the old inputs).
            let mut y = self.core.y;
            let mut modes = self.core.modes;
            Ctx { memo: Some(memo), ..self.ctx() }
                .settle(&mut modes, &mut y, t0, &mut report)
                .map_err(rhs_err)?;
            if modes == self.core.modes && y == self.core.y {
                // The solution is continuous across an input change: keep the step size
                // and the controller's error history (`Dopri5::resume`).
                self.core.ode.resume(t0, y);
                resumed = true;
            } else {
                self.core.ode.restart(t0, y);
            }
            self.core.modes = modes;
            self.core.y = y;
        }
        // Later restarts invalidate the FSAL stage anyway; the inputs are fixed from here.
        let t_max = if external { t_end } else { f64::INFINITY };
        let mut events = 0u32;
        let Simulation { params, fixed, shape, core, env, short, .. } = &mut *self;
        let ctx = Ctx {
            p: params,
            fixed,
            shape,
            atmosphere: &core.atmosphere,
            inputs: &core.inputs,
            env: env.as_deref(),
            memo: Some(memo),
        };
        // A short communication step right after an input change: one low-order step to
        // t_end if its estimate allows (see SHORT_STEP_FRACTION).
        let mut short_step = short.filter(|_| resumed && t_end - t0 <= SHORT_STEP_FRACTION * core.ode.h());
        while core.ode.t() < t_end {
            let modes = core.modes;
            let mut f = |t: f64, y: &[f64; N], dy: &mut [f64; N]| -> Result<(), RhsError> {
                *dy = ctx.evaluate(modes, y, t)?.dy;
                Ok(())
            };
            if report.internal_steps >= MAX_INTERNAL_STEPS_PER_STEP {
                return Err(StepError::TooManyInternalSteps { t: t0, t_end, h_max: params.h_max });
            }
            let took_short = match short_step.take() {
                Some(method) => core.ode.step_short(&mut f, t_end, method).map_err(integration)?.is_some(),
                None => false,
            };
            if !took_short {
                core.ode.step(&mut f, t_max).map_err(integration)?;
            }
            report.internal_steps += 1;
            // Events of the accepted step: the earliest root of the modes' event functions,
            // located on the dense output (the upper end of the bracket, where the mode is
            // already inconsistent, is the event time).
            // The three mode switches and the SP burst (BURST_EVENT).
            let Some(event) = core
                .ode
                .locate_event(|t, y| ctx.event_functions(modes, y, t), EVENT_BISECTIONS)
                .map_err(rhs_err)?
            else {
                continue;
            };
            let (te, k) = (event.t, event.index);
            if k == BURST_EVENT && te <= t_end {
                // Terminal: the state at the burst, its outputs, no further steps.
                core.ode.cut(te).map_err(|e| integration(IntegratorError::InvalidInput(e)))?;
                core.y = *core.ode.y();
                core.t = te;
                self.core.flags = Flags { sp_burst: true, ..self.flags(Some(memo)).map_err(rhs_err)? };
                self.outputs = OnceLock::new();
                let burst_pressure = self.params.sp_burst_factor * self.params.dp_sp_max;
                return Err(StepError::SpBurst { t: te, burst_pressure });
            }
            if te > t_end {
                // The switch lies past the communication point: stop there in the old mode
                // (valid up to te) and find the event again in the next step.
                core.ode.cut(t_end).map_err(|e| integration(IntegratorError::InvalidInput(e)))?;
                break;
            }
            core.ode.cut(te).map_err(|e| integration(IntegratorError::InvalidInput(e)))?;
            let mut y = *core.ode.y();
            let mut m = modes;
            ctx.switch(k, &mut m, &mut y, te, &mut report).map_err(rhs_err)?;
            ctx.settle(&mut m, &mut y, te, &mut report).map_err(rhs_err)?;
            core.modes = m;
            core.ode.restart(te, y);
            events += 1;
            if events > MAX_EVENTS_PER_STEP {
                return Err(StepError::TooManyEvents { t: te });
            }
        }
        core.move_to(t_end);
        Ok(report)
    }
}
