//! The outputs and the reported flags at a communication point.

use super::*;

impl Simulation {
    /// The reported Boolean outputs at the current state ([`Flags`]): the gas state, the
    /// pump's flow and (with the built-in environment) the sun, without the shape or the heat
    /// flows. A state that is not finite is an error naming the component.
    pub(super) fn flags(&self, memo: Option<&Memo>) -> Result<Flags, RhsError> {
        const NAMES: [&str; N] = [
            "z",
            "v_z",
            "lat",
            "lon",
            "v_east",
            "v_north",
            "T1",
            "T2",
            "T3",
            "T4",
            "T_ZP",
            "T_SP",
            "m_ZP",
            "m_SP",
            "pump_energy",
        ];
        let y = &self.core.y;
        if let Some(i) = (0..N).find(|&i| !y[i].is_finite()) {
            return Err(RhsError::NotFinite { name: NAMES[i], value: y[i] });
        }
        let ctx = Ctx { memo, ..self.ctx() };
        ctx.check_state(y)?;
        let (inputs, atm) = match ctx.env {
            Some(_) => {
                let s = ctx.sample(self.core.t, y)?;
                (s.inputs, s.air)
            }
            None => (self.core.inputs, ctx.air(self.core.t, y)?),
        };
        let gs = thermal::gas_state(self.core.modes, &ctx.inventory(y, atm.p));
        let (dp_sp, dp_zp) = gauge_pressures(&gs, atm.p);
        Ok(Flags {
            sp_overpressure: dp_sp > self.params.dp_sp_max,
            zp_overpressure: dp_zp > self.params.dp_zp_max,
            pump_stalled: inputs.pump_cmd > 0.0 && dp_sp >= PUMP_STALL_FRACTION * self.params.dp_pump_shutoff,
            // (the pump's flow alone: the flags need neither the vent nor the enthalpies)
            zp_exhausted: {
                let (state, hardware) = ctx.transfer_args(&inputs, &gs, y);
                transfer::pump_flow(&state, &hardware).1
            },
            // The direct sun is on while it is above the horizon (paper Eq. 21).
            sun_up: inputs.sun_zenith < std::f64::consts::FRAC_PI_2,
            sp_burst: self.core.flags.sp_burst,
        })
    }

    pub(super) fn compute_outputs(&self) -> Result<Outputs, RhsError> {
        let y = &self.core.y;
        let modes = self.core.modes;
        let e = self.ctx().evaluate_with(modes, y, self.core.t, Purpose::Outputs)?;
        let gs = e.gas;
        let (dp_sp, dp_zp) = gauge_pressures(&gs, e.atm.p);
        let o = Outputs {
            z: y[Z],
            v_z: y[VZ],
            lat: y[LAT].to_degrees(),
            lon: wrap_lon_deg(y[LON]),
            v_east: y[VE],
            v_north: y[VN],
            t1: y[T1],
            t2: y[T1 + 1],
            t3: y[T1 + 2],
            t4: y[T1 + 3],
            t_zp: y[TZP],
            t_sp: y[TSP],
            m_zp: y[MZP],
            m_sp: y[MSP],
            p_sp: gs.p_sp,
            dp_sp,
            dp_zp,
            dp_sp_atm: gs.p_sp - e.atm.p,
            v_zp: gs.v_zp,
            v_total: e.v_total,
            p_atm: e.atm.p,
            t_atm: e.atm.t,
            rho_atm: e.atm.rho,
            free_lift: (e.f_buoyancy - e.m_total * e.g) / e.g,
            f_buoyancy: e.f_buoyancy,
            // Force on the aerobot, upward positive (the paper's F_drag is subtracted).
            f_drag_z: -e.f_drag[2],
            mdot_pump: e.transfer.mdot_pump,
            mdot_vent: e.transfer.mdot_vent,
            pump_power: e.transfer.pump_power,
            pump_energy: y[EPUMP],
            a_top: e.shape.a_top,
            a_side: e.shape.a_side,
            shape_regime: ShapeRegime::of(&e.shape),
            zp_full: modes.zp_full,
            sp_slack: modes.sp_slack,
            sp_overpressure: self.core.flags.sp_overpressure,
            zp_overpressure: self.core.flags.zp_overpressure,
            on_ground: modes.on_ground,
            pump_stalled: self.core.flags.pump_stalled,
            zp_exhausted: self.core.flags.zp_exhausted,
            sun_up: self.core.flags.sun_up,
            sp_burst: self.core.flags.sp_burst,
            local_solar_time: match (&self.env, &self.clock) {
                (None, Some(clock)) => {
                    clock.local_solar_time(self.core.t, y[LAT].to_degrees(), wrap_lon_deg(y[LON]))
                }
                _ => e.local_solar_time,
            },
            // Node 4, the ZP film above the widest radius (docs/model.md, "Outputs").
            h_ext: e.external_films[3].h,
            ra_ext: e.external_films[3].ra,
            re_ext: e.external_films[3].re,
        };
        // An output is never handed out infinite or NaN: the step fails instead.
        for (name, value) in o.reals() {
            if !value.is_finite() {
                return Err(RhsError::NotFinite { name, value });
            }
        }
        Ok(o)
    }
}
