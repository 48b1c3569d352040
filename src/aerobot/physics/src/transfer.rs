//! Helium transfer between the two balloons: the pump (paper Eq. 3 in its rated range,
//! stalling above it towards a shut-off head), the vent (Eq. 4), the mass balance (Eq. 5) and the enthalpy flows that
//! cross the balloon boundaries (Eqs. 14, 16, 17, 18).
//!
//! Everything here is a pure function of plain numbers (SI units) and allocates nothing.

/// Pump mass flow [kg/s], paper Eq. 3 times the command: a constant-displacement pump
/// moves its rated volume flow `v_dot_pump` [m3/s] of ZP gas at the ZP gas density.
///
/// The command is clamped to 0..1 (the simulation reports out-of-range commands).
#[inline]
pub fn pump_mass_flow(pump_cmd: f64, rho_zp: f64, v_dot_pump: f64) -> f64 {
    pump_cmd.clamp(0.0, 1.0) * rho_zp * v_dot_pump
}

/// The fraction of its rated volume flow the pump delivers against the pressure rise
/// `dp = P_SP - P_ZP` [Pa]: all of it up to the rated rise `dp_rated` (the SP's rating
/// `dP_SP_max`), where paper Eq. 3's constant displacement is what the flights validated,
/// then a smooth stall to nothing at the shut-off head `dp_shutoff` [Pa]
/// (`1 - 3x^2 + 2x^3`, `x` the fraction of the way from `dp_rated` to `dp_shutoff`;
/// docs/robustness.md, "The pump against the SP"). `dp_shutoff = inf` gives Eq. 3 at any
/// rise.
///
/// With it a held pump command saturates the SP below `P_ZP + dp_shutoff` instead of
/// inflating it without bound. Continuously differentiable in `dp` (no kink for the
/// integrator's error control); `dp_shutoff > dp_rated` (checked with the parameters).
#[inline]
pub fn pump_flow_fraction(dp: f64, dp_rated: f64, dp_shutoff: f64) -> f64 {
    if dp <= dp_rated {
        return 1.0;
    }
    let x = ((dp - dp_rated) / (dp_shutoff - dp_rated)).min(1.0);
    1.0 - x * x * (3.0 - 2.0 * x)
}

/// Pump mass flow [kg/s] on the pump curve: [`pump_mass_flow`] (paper Eq. 3) times
/// [`pump_flow_fraction`] of the pressure rise `dp`.
#[inline]
pub fn pump_mass_flow_on_curve(
    pump_cmd: f64,
    rho_zp: f64,
    v_dot_pump: f64,
    dp: f64,
    dp_rated: f64,
    dp_shutoff: f64,
) -> f64 {
    pump_mass_flow(pump_cmd, rho_zp, v_dot_pump) * pump_flow_fraction(dp, dp_rated, dp_shutoff)
}

/// The pump cannot draw the ZP empty: the collapsing ZP film closes over its inlet and
/// holds the gas of its folds. The model keeps this fraction of the ZP's fully inflated
/// gas volume (at the ZP gas density) out of the pump's reach, and lets the pump draw the
/// rest with at most [`PUMP_STARVE_TIME`] of flow left: near the reserve its flow falls to
/// `(m_ZP - m_reserve) / 60 s`, so the ZP gas decays onto the reserve instead of going
/// negative. Both are a regularisation, like the vent's `dp_vent_linear`, not measured
/// values: an empty ZP gas would make its temperature equation infinitely stiff (a gas
/// of no heat capacity), which no explicit integrator follows.
pub const ZP_RESERVE_FRACTION: f64 = 0.01;
/// See [`ZP_RESERVE_FRACTION`] [s].
pub const PUMP_STARVE_TIME: f64 = 60.0;

/// The pump flow `mdot` [kg/s] limited by the ZP gas `m_zp` [kg] above the reserve
/// `m_reserve` [kg] ([`ZP_RESERVE_FRACTION`]), and whether the limit binds (the ZP's
/// helium is exhausted).
#[inline]
pub fn pump_flow_available(mdot: f64, m_zp: f64, m_reserve: f64) -> (f64, bool) {
    let available = (m_zp - m_reserve).max(0.0) / PUMP_STARVE_TIME;
    if mdot > available {
        (available, true)
    } else {
        (mdot, false)
    }
}

/// The unregularised orifice relation of paper Eq. 4 [kg/s]:
/// `Cd pi/4 d^2 sqrt(2 rho_SP dp)`, zero for `dp <= 0` (the SP cannot vent into a ZP at a
/// higher pressure; the vent valve is a check-less solenoid, but with the SP slack the
/// pressures are equal and there is no flow).
#[inline]
pub fn orifice_mass_flow(cd_vent: f64, d_vent: f64, rho_sp: f64, dp: f64) -> f64 {
    if dp <= 0.0 || rho_sp <= 0.0 {
        return 0.0;
    }
    cd_vent * std::f64::consts::FRAC_PI_4 * d_vent * d_vent * (2.0 * rho_sp * dp).sqrt()
}

/// Vent mass flow [kg/s], paper Eq. 4 times the command, regularised at small pressure
/// difference.
///
/// `sqrt(dp)` has an infinite slope at `dp = 0`, which makes an error-controlled
/// integrator crawl whenever the vent is open near equal pressures. Below
/// `dp_linear` (parameter `dp_vent_linear`, default 10 Pa) the square root is replaced by the
/// cubic `f(x) = (5x - x^3)/4` in `x = dp/dp_linear`, scaled by the exact Eq. 4 value at
/// `dp_linear`: `f(1) = 1` and `f'(1) = 1/2` match the value and slope of `sqrt(x)` at
/// `x = 1` (so the flow is C1 in `dp`), `f'(0) = 5/4` is finite and `f` increases
/// monotonically on 0..1. Above `dp_linear` the flow is exactly Eq. 4. With
/// `dp_linear <= 0` the regularisation is off.
#[inline]
pub fn vent_mass_flow(vent_cmd: f64, cd_vent: f64, d_vent: f64, rho_sp: f64, dp: f64, dp_linear: f64) -> f64 {
    let cmd = vent_cmd.clamp(0.0, 1.0);
    if cmd == 0.0 || dp <= 0.0 {
        return 0.0;
    }
    if dp >= dp_linear {
        return cmd * orifice_mass_flow(cd_vent, d_vent, rho_sp, dp);
    }
    let x = dp / dp_linear;
    cmd * orifice_mass_flow(cd_vent, d_vent, rho_sp, dp_linear) * (5.0 * x - x * x * x) * 0.25
}

/// Pump outlet temperature [K] for adiabatic (isentropic) compression, paper Eq. 17:
/// `T_out = T_in (P_out/P_in)^((k-1)/k)`.
///
/// The paper writes the ratio as `P_SP / P_atm`; the pump draws from the ZP gas, so the
/// physically right inlet pressure is `P_ZP`. The two are identical while the ZP is not
/// full (`P_ZP = P_atm`, zero pressure at the base) and differ only when the full ZP holds
/// superpressure; the simulation passes `P_ZP` (see docs/model.md). A ratio below 1
/// (the SP slack, `P_SP = P_ZP`) gives no heating rather than a cooling "expansion".
#[inline]
pub fn pump_outlet_temperature(t_in: f64, p_out: f64, p_in: f64, gamma: f64) -> f64 {
    let ratio = (p_out / p_in).max(1.0);
    t_in * ratio.powf((gamma - 1.0) / gamma)
}

/// Everything the pump and vent do to the two gases at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GasTransfer {
    /// Pump mass flow ZP -> SP [kg/s] (Eq. 3 on the pump curve, limited by the ZP gas).
    pub mdot_pump: f64,
    /// The pump starves: the ZP has less than [`PUMP_STARVE_TIME`] of its flow left.
    pub pump_starved: bool,
    /// Vent mass flow SP -> ZP [kg/s] (Eq. 4).
    pub mdot_vent: f64,
    /// Pump outlet temperature [K] (Eq. 17); the inlet's when the pump moves no gas (the
    /// compression's power `pow` is then not evaluated: every enthalpy flow it enters is
    /// zero).
    pub t_pump_out: f64,
    /// dm_SP/dt [kg/s] (Eq. 5).
    pub dm_sp: f64,
    /// dm_ZP/dt [kg/s] (Eq. 5).
    pub dm_zp: f64,
    /// Net enthalpy flow into the SP gas [W] (Eq. 14: H_pump,out - H_vent,in).
    pub dh_sp: f64,
    /// Net enthalpy flow into the ZP gas [W] (Eq. 16: H_vent,out - H_pump,in).
    pub dh_zp: f64,
    /// Pump shaft power [W]: the enthalpy rise of the adiabatic compression,
    /// `mdot cp (T_out - T_in)`.
    pub pump_power: f64,
}

/// The state the pump and vent see.
#[derive(Clone, Copy, Debug)]
pub struct TransferState {
    pub pump_cmd: f64,
    pub vent_cmd: f64,
    /// ZP gas pressure and temperature [Pa], [K].
    pub p_zp: f64,
    pub t_zp: f64,
    /// SP gas pressure and temperature [Pa], [K].
    pub p_sp: f64,
    pub t_sp: f64,
    /// Helium in the ZP [kg], and the part of it the pump cannot draw
    /// ([`ZP_RESERVE_FRACTION`]).
    pub m_zp: f64,
    pub m_zp_reserve: f64,
}

/// Pump and vent hardware and the lifting gas.
#[derive(Clone, Copy, Debug)]
pub struct TransferHardware {
    pub v_dot_pump: f64,
    pub d_vent: f64,
    pub cd_vent: f64,
    pub dp_vent_linear: f64,
    /// The pump's rated pressure rise and its shut-off head [Pa] ([`pump_flow_fraction`]).
    pub dp_pump_rated: f64,
    pub dp_pump_shutoff: f64,
    /// Specific gas constant and specific heat at constant pressure of the lifting gas.
    pub r_gas: f64,
    pub cp: f64,
}

/// The pump's mass flow [kg/s] on its curve, limited by the ZP gas above the reserve, and
/// whether that limit binds ([`pump_flow_available`]): the pump part of [`gas_transfer`].
#[inline]
pub fn pump_flow(s: &TransferState, hw: &TransferHardware) -> (f64, bool) {
    let rho_zp = s.p_zp / (hw.r_gas * s.t_zp);
    pump_flow_available(
        pump_mass_flow_on_curve(
            s.pump_cmd,
            rho_zp,
            hw.v_dot_pump,
            s.p_sp - s.p_zp,
            hw.dp_pump_rated,
            hw.dp_pump_shutoff,
        ),
        s.m_zp,
        s.m_zp_reserve,
    )
}

/// Pump and vent flows with their enthalpy flows (Eqs. 3-5, 14, 16-18), the pump on its
/// curve against the SP's pressure rise ([`pump_mass_flow_on_curve`]).
///
/// The vent is isenthalpic (Eq. 18): the gas leaves the SP and enters the ZP with the
/// same enthalpy `mdot cp T_SP`, so venting moves energy but creates none. The pump takes
/// `mdot cp T_ZP` out of the ZP and delivers `mdot cp T_out` to the SP; the difference is
/// the shaft work.
pub fn gas_transfer(s: &TransferState, hw: &TransferHardware) -> GasTransfer {
    let rho_sp = s.p_sp / (hw.r_gas * s.t_sp);
    let gamma = hw.cp / (hw.cp - hw.r_gas);
    let (mdot_pump, pump_starved) = pump_flow(s, hw);
    let mdot_vent =
        vent_mass_flow(s.vent_cmd, hw.cd_vent, hw.d_vent, rho_sp, s.p_sp - s.p_zp, hw.dp_vent_linear);
    let t_pump_out =
        if mdot_pump == 0.0 { s.t_zp } else { pump_outlet_temperature(s.t_zp, s.p_sp, s.p_zp, gamma) };
    let h_pump_in = mdot_pump * hw.cp * s.t_zp;
    let h_pump_out = mdot_pump * hw.cp * t_pump_out;
    let h_vent = mdot_vent * hw.cp * s.t_sp;
    GasTransfer {
        mdot_pump,
        pump_starved,
        mdot_vent,
        t_pump_out,
        dm_sp: mdot_pump - mdot_vent,
        dm_zp: mdot_vent - mdot_pump,
        dh_sp: h_pump_out - h_vent,
        dh_zp: h_vent - h_pump_in,
        pump_power: h_pump_out - h_pump_in,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R_HE: f64 = 2077.1;
    const CP_HE: f64 = 5193.0;

    #[test]
    fn pump_delivers_eq3_up_to_its_rating_and_stalls_smoothly_at_the_head() {
        let (rated, head) = (14_000.0, 50_000.0);
        for dp in [-2_000.0, 0.0, 5_000.0, 13_999.0, rated] {
            assert_eq!(pump_flow_fraction(dp, rated, head), 1.0, "dp {dp}");
        }
        assert!((pump_flow_fraction(0.5 * (rated + head), rated, head) - 0.5).abs() < 1e-15);
        assert_eq!(pump_flow_fraction(head, rated, head), 0.0);
        assert_eq!(pump_flow_fraction(2.0 * head, rated, head), 0.0);
        // Monotone, with no jump in the slope at either end of the stall.
        let f = |dp: f64| pump_flow_fraction(dp, rated, head);
        let mut last = 1.0;
        for k in 0..=240 {
            let v = f(k as f64 * 250.0);
            assert!(v <= last && (0.0..=1.0).contains(&v), "dp {}: {v}", k as f64 * 250.0);
            last = v;
        }
        let d = 1e-3;
        for at in [rated, head] {
            let (left, right) = ((f(at) - f(at - d)) / d, (f(at + d) - f(at)) / d);
            assert!(left.abs() < 1e-8 && right.abs() < 1e-8, "slope at {at}: {left} {right}");
        }
        // No shut-off head: paper Eq. 3 exactly.
        assert_eq!(
            pump_mass_flow_on_curve(1.0, 0.15, 2e-4, 40_000.0, rated, f64::INFINITY),
            pump_mass_flow(1.0, 0.15, 2e-4)
        );
        assert_eq!(pump_mass_flow_on_curve(1.0, 0.15, 2e-4, 60_000.0, rated, head), 0.0);
    }

    #[test]
    fn a_pump_cannot_draw_more_than_the_zp_holds() {
        // Plenty of gas: the flow as asked.
        assert_eq!(pump_flow_available(1e-5, 6.0, 0.05), (1e-5, false));
        // Less than a minute's worth above the reserve: what is left over 60 s.
        let (m, starved) = pump_flow_available(1e-5, 0.05 + 3e-4, 0.05);
        assert!(starved && (m - 3e-4 / PUMP_STARVE_TIME).abs() < 1e-12 * m);
        // At or below the reserve nothing, never negative.
        assert_eq!(pump_flow_available(1e-5, 0.05, 0.05), (0.0, true));
        assert_eq!(pump_flow_available(1e-5, 0.01, 0.05), (0.0, true));
        assert_eq!(pump_flow_available(0.0, 0.01, 0.05), (0.0, false));
    }

    #[test]
    fn pump_is_density_times_rated_flow() {
        assert_eq!(pump_mass_flow(1.0, 0.15, 2e-4), 0.15 * 2e-4);
        assert_eq!(pump_mass_flow(0.5, 0.15, 2e-4), 0.5 * 0.15 * 2e-4);
        assert_eq!(pump_mass_flow(1.7, 0.15, 2e-4), 0.15 * 2e-4);
        assert_eq!(pump_mass_flow(-1.0, 0.15, 2e-4), 0.0);
    }

    #[test]
    fn vent_is_eq4_above_the_regularisation() {
        let (cd, d, rho) = (0.6f64, 0.007f64, 0.17f64);
        for dp in [10.0f64, 11.0, 500.0, 3000.0, 14000.0] {
            let exact = cd * std::f64::consts::PI / 4.0 * d * d * (2.0 * rho * dp).sqrt();
            let v = vent_mass_flow(1.0, cd, d, rho, dp, 10.0);
            assert!((v - exact).abs() <= 1e-15 * exact, "{dp}: {v} vs {exact}");
            assert!((vent_mass_flow(0.25, cd, d, rho, dp, 10.0) - 0.25 * exact).abs() < 1e-15 * exact);
        }
    }

    #[test]
    fn vent_is_zero_without_forward_pressure() {
        assert_eq!(vent_mass_flow(1.0, 0.6, 0.007, 0.17, 0.0, 10.0), 0.0);
        assert_eq!(vent_mass_flow(1.0, 0.6, 0.007, 0.17, -50.0, 10.0), 0.0);
        assert_eq!(vent_mass_flow(0.0, 0.6, 0.007, 0.17, 500.0, 10.0), 0.0);
    }

    #[test]
    fn vent_regularisation_is_c1_monotone_and_finite_slope() {
        let (cd, d, rho, dp0) = (0.6, 0.007, 0.17, 10.0);
        let f = |dp: f64| vent_mass_flow(1.0, cd, d, rho, dp, dp0);
        // Continuity and slope at dp0.
        let h = 1e-6;
        let left = (f(dp0) - f(dp0 - h)) / h;
        let right = (f(dp0 + h) - f(dp0)) / h;
        assert!((f(dp0 - 1e-12) - f(dp0)).abs() < 1e-15);
        assert!((left - right).abs() < 1e-6 * right, "{left} {right}");
        // Finite slope at 0: 5/4 f(dp0)/dp0.
        let s0 = f(1e-9) / 1e-9;
        assert!((s0 - 1.25 * f(dp0) / dp0).abs() < 1e-6 * s0);
        // Monotone increase.
        let mut prev = 0.0;
        for i in 1..=2000 {
            let v = f(i as f64 * 0.01);
            assert!(v > prev);
            prev = v;
        }
    }

    #[test]
    fn eq17_adiabatic_compression() {
        let gamma = CP_HE / (CP_HE - R_HE);
        let t = pump_outlet_temperature(290.0, 90_000.0, 86_000.0, gamma);
        let expect = 290.0 * (90_000.0f64 / 86_000.0).powf((gamma - 1.0) / gamma);
        assert!((t - expect).abs() < 1e-12);
        // Helium k = 5/3: exponent 0.4.
        assert!(((gamma - 1.0) / gamma - 0.4).abs() < 1e-3);
        // No pressure rise, no heating.
        assert_eq!(pump_outlet_temperature(290.0, 80_000.0, 86_000.0, gamma), 290.0);
    }

    #[test]
    fn transfer_conserves_mass_and_the_vent_conserves_enthalpy() {
        let hw = TransferHardware {
            v_dot_pump: 2.6e-4,
            d_vent: 0.007,
            cd_vent: 0.6,
            dp_vent_linear: 10.0,
            dp_pump_rated: 14_000.0,
            dp_pump_shutoff: 50_000.0,
            r_gas: R_HE,
            cp: CP_HE,
        };
        let s = TransferState {
            pump_cmd: 1.0,
            vent_cmd: 1.0,
            p_zp: 86_000.0,
            t_zp: 300.0,
            p_sp: 89_000.0,
            t_sp: 295.0,
            m_zp: 8.0,
            m_zp_reserve: 0.1,
        };
        let g = gas_transfer(&s, &hw);
        assert_eq!(g.dm_sp + g.dm_zp, 0.0);
        // Net enthalpy into both gases is exactly the shaft work.
        assert!((g.dh_sp + g.dh_zp - g.pump_power).abs() < 1e-12 * g.pump_power.abs().max(1.0));
        let rho_zp = 86_000.0 / (R_HE * 300.0);
        // 3 kPa, under the 14 kPa rating: paper Eq. 3's rated flow.
        assert!((g.mdot_pump - rho_zp * 2.6e-4).abs() < 1e-18);
        let expect_power = g.mdot_pump * CP_HE * (g.t_pump_out - 300.0);
        assert!((g.pump_power - expect_power).abs() < 1e-12);
        assert!(g.pump_power > 0.0);
        // Vent only: isenthalpic, no energy created.
        let g = gas_transfer(&TransferState { pump_cmd: 0.0, ..s }, &hw);
        assert_eq!(g.dh_sp + g.dh_zp, 0.0);
        assert_eq!(g.pump_power, 0.0);
    }
}
