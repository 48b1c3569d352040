//! The outputs and the reported flags at a communication point.

use super::*;

/// The state's components by name: the outputs they are ([`write_state_outputs`]).
const STATE_NAMES: [&str; N] = [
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

/// Whether the output `name` is a component of the state, written from it alone
/// ([`Simulation::state_outputs`]).
pub fn is_state_output(name: &str) -> bool {
    STATE_NAMES.contains(&name)
}

/// A state that is not finite is an error naming the component.
fn check_finite(y: &[f64; N]) -> Result<(), RhsError> {
    // (the common case in one pass without a search: every communication point checks)
    if y.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    let i = (0..N).find(|&i| !y[i].is_finite()).unwrap_or_default();
    Err(RhsError::NotFinite { name: STATE_NAMES[i], value: y[i] })
}

/// The outputs that are the state's components (angles in degrees, the longitude wrapped),
/// written once for [`Simulation::compute_outputs`] and [`Simulation::state_outputs`].
fn write_state_outputs(y: &[f64; N], o: &mut Outputs) {
    o.z = y[Z];
    o.v_z = y[VZ];
    o.lat = y[LAT].to_degrees();
    o.lon = wrap_lon_deg(y[LON]);
    o.v_east = y[VE];
    o.v_north = y[VN];
    o.t1 = y[T1];
    o.t2 = y[T1 + 1];
    o.t3 = y[T1 + 2];
    o.t4 = y[T1 + 3];
    o.t_zp = y[TZP];
    o.t_sp = y[TSP];
    o.m_zp = y[MZP];
    o.m_sp = y[MSP];
    o.pump_energy = y[EPUMP];
}

impl Simulation {
    /// The reported Boolean outputs at the current state ([`Flags`]): the gas state, the
    /// pump's flow and (with the built-in environment) the sun, without the shape or the heat
    /// flows. A state that is not finite is an error naming the component.
    pub(super) fn flags(&self, memo: Option<&Memo>) -> Result<Flags, RhsError> {
        let y = &self.core.y;
        check_finite(y)?;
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

    /// Writes into `o` the outputs that are the state's components ([`is_state_output`]),
    /// the same bits [`try_outputs`](Self::try_outputs) gives them, without evaluating the
    /// right-hand side; the others are left as they are. A state that is not finite, or
    /// that no evaluation accepts (a mass or temperature not positive), is an error.
    pub fn state_outputs(&self, o: &mut Outputs) -> Result<(), RhsError> {
        let y = &self.core.y;
        check_finite(y)?;
        self.ctx().check_state(y)?;
        write_state_outputs(y, o);
        // A finite state can still give an infinite angle in degrees (a corrupt restored
        // state); as with every output, that is an error, never a value handed out.
        for (name, value) in [("lat", o.lat), ("lon", o.lon)] {
            if !value.is_finite() {
                return Err(RhsError::NotFinite { name, value });
            }
        }
        Ok(())
    }

    pub(super) fn compute_outputs(&self) -> Result<Outputs, RhsError> {
        let y = &self.core.y;
        let modes = self.core.modes;
        let e = self.ctx().evaluate_with(modes, y, self.core.t, Purpose::Outputs)?;
        let gs = e.gas;
        let (dp_sp, dp_zp) = gauge_pressures(&gs, e.atm.p);
        let mut o = Outputs {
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
            ..Outputs::default()
        };
        write_state_outputs(y, &mut o);
        // An output is never handed out infinite or NaN: the step fails instead.
        for (name, value) in o.reals() {
            if !value.is_finite() {
                return Err(RhsError::NotFinite { name, value });
            }
        }
        Ok(o)
    }
}
