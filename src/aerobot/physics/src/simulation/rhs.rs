//! The right-hand side, the event functions and the mode switches.

use super::*;

impl Ctx<'_> {
    /// `(cos, sin)` of the sun's zenith angle `zenith`, from the memo when the last
    /// evaluation had the same sun (bit for bit what [`Irradiance::sun_trig`] gives).
    pub(super) fn sun_trig(&self, zenith: f64) -> (f64, f64) {
        memoized(self.memo.map(|m| &m.sun), zenith, Irradiance::sun_trig)
    }

    /// `cos(lat)`, from the memo when the last evaluation had the same latitude.
    pub(super) fn cos_lat(&self, lat: f64) -> f64 {
        memoized(self.memo.map(|m| &m.lat), lat, f64::cos)
    }

    pub(super) fn inventory(&self, y: &[f64; N], p_atm: f64) -> GasInventory {
        GasInventory {
            m_zp: y[MZP],
            t_zp: y[TZP],
            m_sp: y[MSP],
            t_sp: y[TSP],
            r_gas: GAS.r_specific,
            p_atm,
            v_sphere: self.fixed.v_sphere,
            v_max: self.fixed.v_max,
        }
    }

    pub(super) fn check_state(&self, y: &[f64; N]) -> Result<(), RhsError> {
        for (name, i) in [("m_ZP", MZP), ("m_SP", MSP)] {
            if !(y[i] > 0.0) {
                return Err(RhsError::MassNotPositive { name, value: y[i] });
            }
        }
        const NAMES: [&str; 6] = ["T1", "T2", "T3", "T4", "T_ZP", "T_SP"];
        for (k, name) in NAMES.iter().enumerate() {
            if !(y[T1 + k] > 0.0) {
                return Err(RhsError::TemperatureNotPositive { name, value: y[T1 + k] });
            }
        }
        Ok(())
    }

    /// The air at the aerobot at time `t`: the built-in environment's (unless the
    /// atmosphere is external), else the model's atmosphere.
    /// Pump and vent flows (Eqs. 3-5, 16-18; Eq. 17 with P_SP/P_ZP, module docs of
    /// transfer) for the commands in `inp` at the gas state `gs`.
    pub(super) fn transfer(&self, inp: &Inputs, gs: &GasState, y: &[f64; N]) -> transfer::GasTransfer {
        let (state, hardware) = self.transfer_args(inp, gs, y);
        transfer::gas_transfer(&state, &hardware)
    }

    /// The arguments of [`transfer::gas_transfer`] for [`Ctx::transfer`].
    pub(super) fn transfer_args(
        &self,
        inp: &Inputs,
        gs: &GasState,
        y: &[f64; N],
    ) -> (TransferState, TransferHardware) {
        let p = self.p;
        (
            TransferState {
                pump_cmd: inp.pump_cmd,
                vent_cmd: inp.vent_cmd,
                p_zp: gs.p_zp,
                t_zp: y[TZP],
                p_sp: gs.p_sp,
                t_sp: y[TSP],
                m_zp: y[MZP],
                m_zp_reserve: gs.rho_zp
                    * transfer::ZP_RESERVE_FRACTION
                    * (self.fixed.v_max - self.fixed.v_sphere),
            },
            TransferHardware {
                v_dot_pump: p.v_dot_pump,
                d_vent: p.d_vent,
                cd_vent: p.cd_vent,
                dp_vent_linear: p.dp_vent_linear,
                dp_pump_rated: p.dp_sp_max,
                dp_pump_shutoff: p.dp_pump_shutoff,
                r_gas: GAS.r_specific,
                cp: GAS.cp,
            },
        )
    }

    pub(super) fn air(&self, t: f64, y: &[f64; N]) -> Result<AtmState, RhsError> {
        if self.p.external_atmosphere {
            return Ok(self.atmosphere.at(y[Z])?);
        }
        if self.env.is_none() {
            if let Some((_, air)) = self.memo.and_then(|m| m.air.get()).filter(|a| a.0 == y[Z]) {
                return Ok(air);
            }
            let air = self.atmosphere.at(y[Z])?;
            if let Some(m) = self.memo {
                m.air.set(Some((y[Z], air)));
            }
            return Ok(air);
        }
        if let Some(s) = self.memo.and_then(|m| m.sample.get()).filter(|s| s.is_at(t, y)) {
            return Ok(s.air);
        }
        Ok(self.sample(t, y)?.air)
    }

    /// The [`Sample`] at (t, y) for the held inputs: the memo's when it holds this point
    /// and these inputs, else a new one (then kept in the memo). Without the built-in
    /// environment the callers read the atmosphere directly: its air alone costs less
    /// than keeping it.
    pub(super) fn sample(&self, t: f64, y: &[f64; N]) -> Result<Sample, RhsError> {
        if let Some(s) =
            self.memo.and_then(|m| m.sample.get()).filter(|s| s.is_at(t, y) && s.base == *self.inputs)
        {
            return Ok(s);
        }
        let mut inputs = *self.inputs;
        let air = match self.env {
            Some(env) => {
                let point =
                    write_inputs(env, (t, y[Z], y[LAT].to_degrees(), y[LON].to_degrees()), &mut inputs)
                        .map_err(RhsError::Environment)?;
                if self.p.external_atmosphere {
                    self.atmosphere.at(y[Z])?
                } else {
                    point.air
                }
            }
            None => self.atmosphere.at(y[Z])?,
        };
        let s = Sample { t, at: [y[Z], y[LAT], y[LON]], base: *self.inputs, inputs, air };
        if let Some(m) = self.memo.filter(|_| !self.p.external_atmosphere) {
            m.sample.set(Some(s));
        }
        Ok(s)
    }

    /// The right-hand side for the state's rates ([`Purpose::Rates`]).
    pub(super) fn evaluate(&self, modes: Modes, y: &[f64; N], t: f64) -> Result<Evaluation, RhsError> {
        self.evaluate_with(modes, y, t, Purpose::Rates)
    }

    /// The right-hand side with everything derived on the way that `purpose` needs.
    pub(super) fn evaluate_with(
        &self,
        modes: Modes,
        y: &[f64; N],
        t: f64,
        purpose: Purpose,
    ) -> Result<Evaluation, RhsError> {
        self.check_state(y)?;
        let p = self.p;
        let z = y[Z];
        // The built-in environment at the aerobot's own time and place (no allocation),
        // with its air unless the atmosphere is external.
        let mut local = *self.inputs;
        let mut local_solar_time = 0.0;
        let mut env_air = None;
        if let Some(env) = self.env {
            let point = write_inputs(env, (t, z, y[LAT].to_degrees(), y[LON].to_degrees()), &mut local)
                .map_err(RhsError::Environment)?;
            local_solar_time = point.local_solar_time;
            env_air = (!p.external_atmosphere).then_some((point.air, point.dpdz));
        }
        let inp = &local;
        // The air and its dp/dz: the environment's, or the atmosphere's in closed form.
        let (atm, dpdz) = match env_air {
            Some(air) => air,
            None => self.atmosphere.at_with_dpdz(z)?,
        };
        let g = self.atmosphere.gravity(z);
        let air = self.atmosphere.gas();
        let inv = self.inventory(y, atm.p);
        let gs = thermal::gas_state(modes, &inv);
        let v_total = gs.v_zp + gs.v_sp;
        let shape = if modes.zp_full || v_total >= self.fixed.v_max {
            // Fully inflated: the fabricated geometry, whatever the load. (The not-full
            // mode may overshoot V_max by the event tolerance within a step.)
            self.shape.full_output()
        } else {
            let load = ShapeLoad { v_total, rho_atm: atm.rho, rho_zp_gas: gs.rho_zp, m_sp_gas: y[MSP], g };
            let fields = if purpose == Purpose::Full { ShapeFields::All } else { ShapeFields::Thermal };
            self.shape.eval_fields(&load, fields)?
        };

        // Pump and vent (Eqs. 3-5, 16-18). Eq. 17 with P_SP/P_ZP (module docs of transfer).
        let tr = self.transfer(inp, &gs, y);

        // Velocities; on the ground the aerobot is held (v = 0).
        let v = if modes.on_ground { [0.0; 3] } else { [y[VE], y[VN], y[VZ]] };
        let v_rel = [v[0] - inp.wind_east, v[1] - inp.wind_north, v[2] - inp.wind_up];
        let speed = (v_rel[0] * v_rel[0] + v_rel[1] * v_rel[1] + v_rel[2] * v_rel[2]).sqrt();

        let mut dy = [0.0; N];
        // Heat transfer (Eqs. 20-25).
        let props = |gas: &Gas, t: f64, rho: f64| {
            let (mu, k) = gas.transport_at(t);
            GasProps { t, rho, mu, k, cp: gas.cp }
        };
        let area = shape.node_area;
        let temps = [y[T1], y[T1 + 1], y[T1 + 2], y[T1 + 3], y[TZP], y[TSP]];
        let (cos_zenith, sin_zenith) = self.sun_trig(inp.sun_zenith);
        let heat_input = HeatInput {
            area,
            t: temps,
            irradiance: Irradiance {
                solar_direct: inp.e_solar_direct,
                solar_up: inp.e_solar_up,
                solar_down: inp.e_solar_down,
                ir_up: inp.e_ir_up,
                ir_down: inp.e_ir_down,
                cos_zenith,
                sin_zenith,
            },
            alpha_zp: p.alpha_zp,
            eps_zp: p.eps_zp,
            eps_sp: p.eps_sp,
            eps_gas: p.gas_ir_emissivity,
            atm: props(&air, atm.t, atm.rho),
            zp_gas: props(&GAS, y[TZP], gs.rho_zp),
            sp_gas: props(&GAS, y[TSP], gs.rho_sp),
            l_outer: shape.l_outer,
            l_zp: shape.l_zp,
            l_sp: shape.l_sp,
            v_rel: speed,
            g,
            convection_scale: p.convection_scale,
            external: p.external_convection,
        };
        let external_films;
        if purpose != Purpose::Outputs {
            let hf = heat::heat_flows(&heat_input);
            external_films = hf.external;

            // Envelope nodes (Eq. 19). Film masses from the shape model: the ZP material keeps
            // its arc-length coordinate, node 1 holds the ZP film below s0 and the SP cap under
            // it (docs/model.md).
            let fm = shape.node_film_mass;
            let m1_sp = p.areal_density_sp * area[0];
            let capacity = [
                (fm[0] - m1_sp).max(0.0) * p.c_zp + m1_sp * p.c_sp,
                fm[1] * p.c_sp,
                fm[2] * p.c_zp,
                fm[3] * p.c_zp,
            ];
            for k in 0..4 {
                // A node without film has neither heat capacity nor heat flow: hold its temperature.
                dy[T1 + k] = if capacity[k] > 0.0 {
                    thermal::node_temperature_rate(hf.q[k], capacity[k])
                } else {
                    0.0
                };
            }

            // Gas nodes (Eqs. 13, 15 with the boundary work resolved; thermal module docs).
            // With the environment's air, the air's slow change with time at a fixed height is
            // left out of the boundary work (docs/environment.md, "Air").
            let dpatm_dt = if modes.on_ground { 0.0 } else { dpdz * y[VZ] };
            let (dtzp, dtsp) = thermal::gas_temperature_rates(
                modes,
                &inv,
                &gs,
                &GasFlows {
                    q_zp: hf.q[4],
                    q_sp: hf.q[5],
                    dh_zp: tr.dh_zp,
                    dh_sp: tr.dh_sp,
                    dm_zp: tr.dm_zp,
                    dm_sp: tr.dm_sp,
                },
                GAS.cp,
                dpatm_dt,
            );
            dy[TZP] = dtzp;
            dy[TSP] = dtsp;
        } else {
            // Not computed: the outputs need neither the heat flows nor these rates, only
            // the outside films.
            external_films = heat::external_films(&heat_input);
            dy[T1..=TSP].fill(f64::NAN);
        }
        dy[MZP] = tr.dm_zp;
        dy[MSP] = tr.dm_sp;
        dy[EPUMP] = tr.pump_power;

        // Dynamics (Eqs. 1-2, 9-11).
        let m_total = self.fixed.m_dry + y[MZP] + y[MSP];
        let f_b = dynamics::buoyancy(atm.rho, v_total, g);
        let m_v = dynamics::virtual_mass(p.cm, atm.rho, v_total);
        let f_drag = dynamics::drag(atm.rho, v_rel, p.cd_side, shape.a_side, p.cd_top, shape.a_top);
        if !modes.on_ground {
            let acc = dynamics::acceleration(m_total, m_v, f_b, g, f_drag);
            let cos_lat = self.cos_lat(y[LAT]);
            let (dlat, dlon) = dynamics::position_rates(y[VE], y[VN], cos_lat, z, self.fixed.radius);
            dy[Z] = y[VZ];
            dy[VZ] = acc[2];
            dy[LAT] = dlat;
            dy[LON] = dlon;
            dy[VE] = acc[0];
            dy[VN] = acc[1];
        }
        Ok(Evaluation {
            dy,
            atm,
            g,
            gas: gs,
            shape,
            transfer: tr,
            f_buoyancy: f_b,
            f_drag,
            m_total,
            v_total,
            inputs: local,
            local_solar_time,
            external_films,
        })
    }

    /// Net upward force on the aerobot at rest [N] (ground contact / lift-off), less a
    /// lift-off margin of `rtol` of the weight (40 mg of lift for the Nevada preset at
    /// rtol 1e-6): the aerobot leaves the ground, and a touchdown rests, across this margin,
    /// so that a lift of zero to the integrator's resolution holds it on the ground instead
    /// of switching at every sign change of the integration noise (a neutral start on the
    /// ground with the pump on switched 200 times in 0.1 ms).
    pub(super) fn lift_at_rest(&self, modes: Modes, y: &[f64; N], t: f64) -> Result<f64, RhsError> {
        let mut rest = *y;
        rest[VZ] = 0.0;
        rest[VE] = 0.0;
        rest[VN] = 0.0;
        let e = self.evaluate(Modes { on_ground: true, ..modes }, &rest, t)?;
        Ok(e.f_buoyancy - (1.0 + self.p.rtol) * e.m_total * e.g - e.f_drag[2])
    }

    /// The signed event functions of the three modes (0 ZP, 1 SP, 2 ground): positive
    /// where the mode is inconsistent with the state and must switch, so an event is a
    /// root of one of them (`Dopri5::locate_event`). ZP: the fill function of the ZP
    /// envelope, negated while full; SP: the taut function of the SP, negated while taut;
    /// ground: the net upward force at rest while on the ground, the depth below
    /// `z_ground` while flying. `t` is the state's time: the built-in environment's air and
    /// wind enter the functions, so each is evaluated where the dense output is.
    pub(super) fn event_functions(&self, modes: Modes, y: &[f64; N], t: f64) -> Result<[f64; 4], RhsError> {
        self.check_state(y)?;
        let atm = self.air(t, y)?;
        let inv = self.inventory(y, atm.p);
        let g_zp = thermal::zp_full_function(modes.sp_slack, &inv);
        let g_sp = thermal::sp_taut_function(modes.zp_full, &inv);
        let zp = if modes.zp_full { -g_zp } else { g_zp };
        let sp = if modes.sp_slack { g_sp } else { -g_sp };
        let ground =
            if modes.on_ground { self.lift_at_rest(modes, y, t)? } else { self.p.site.z_ground - y[Z] };
        // The SP burst (index BURST_EVENT): its gauge pressure minus the burst pressure
        // `sp_burst_factor * dP_SP_max`. Not a mode switch: a terminal event, located like
        // the others but never settled.
        let gs = thermal::gas_state(modes, &inv);
        let burst = gs.p_sp - gs.p_zp - self.p.sp_burst_factor * self.p.dp_sp_max;
        Ok([zp, sp, ground, burst])
    }

    /// Applies the switch of mode `which` to the modes and the state.
    pub(super) fn switch(
        &self,
        which: usize,
        modes: &mut Modes,
        y: &mut [f64; N],
        t: f64,
        report: &mut StepReport,
    ) -> Result<(), RhsError> {
        match which {
            0 => {
                modes.zp_full = !modes.zp_full;
                *if modes.zp_full { &mut report.zp_filled } else { &mut report.zp_unfilled } = Some(t);
            }
            1 => {
                modes.sp_slack = !modes.sp_slack;
                *if modes.sp_slack { &mut report.sp_went_slack } else { &mut report.sp_went_taut } = Some(t);
            }
            _ => {
                if modes.on_ground {
                    modes.on_ground = false;
                    report.lifted_off = Some(t);
                } else {
                    // Touchdown: inelastic, the aerobot stops on the ground. It rests there
                    // if the net force at rest points down, else it stays free (at rest).
                    y[Z] = self.p.site.z_ground;
                    y[VZ] = 0.0;
                    y[VE] = 0.0;
                    y[VN] = 0.0;
                    if self.lift_at_rest(*modes, y, t)? <= 0.0 {
                        modes.on_ground = true;
                        report.touched_down = Some(t);
                    }
                }
            }
        }
        Ok(())
    }

    /// Switches every mode that is inconsistent with the state (at a restart point).
    pub(super) fn settle(
        &self,
        modes: &mut Modes,
        y: &mut [f64; N],
        t: f64,
        report: &mut StepReport,
    ) -> Result<(), RhsError> {
        for _ in 0..4 {
            let g = self.event_functions(*modes, y, t)?;
            // The three mode switches (the burst is not a mode: `advance` ends on it).
            match g[..BURST_EVENT].iter().position(|&gk| gk > 0.0) {
                Some(k) => self.switch(k, modes, y, t, report)?,
                None => return Ok(()),
            }
        }
        Ok(())
    }
}
