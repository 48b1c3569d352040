//! Thermodynamics of the two gas nodes and the four envelope nodes, paper Eqs. 12-19,
//! with the envelope limits of docs/requirements.md section 3 (the ZP full, the SP slack).
//!
//! # The gas nodes
//!
//! Each gas is an open control volume of ideal gas (Eq. 12, `dU = dQ - P dV + dH_in -
//! dH_out`). With `P V = m R T`, `P dV = R T dm + R m dT - V dP`, so the energy balance
//! can be written either way round:
//!
//! - volume fixed (`dV = 0`): `m c_v dT/dt = q + dH - mdot c_v T` (Eq. 13 form);
//! - pressure given (`P(t)` known): `m c_p dT/dt = q + dH - mdot c_p T + V dP/dt`.
//!
//! The second form is the paper's Eq. 15 with its boundary work `P dV/dt` resolved
//! exactly: `V` of the ZP gas depends on its own temperature, and substituting
//! `V = m R T / P` turns the implicit equation into this explicit one (docs/requirements.md section 3).
//! Which form applies depends on the envelope modes ([`Modes`]):
//!
//! | ZP      | SP    | ZP gas                       | SP gas                       |
//! |---------|-------|------------------------------|------------------------------|
//! | not full| taut  | pressure `P_atm(z)`          | volume `V_sphere`            |
//! | not full| slack | pressure `P_atm(z)`          | pressure `P_atm(z)`          |
//! | full    | taut  | volume `V_max - V_sphere`    | volume `V_sphere`            |
//! | full    | slack | shared pressure, `V_ZP + V_SP = V_max` | the same           |
//!
//! In the last case both gases share one pressure in one rigid total volume. Summing the
//! two energy balances (the boundary work between them cancels) and differentiating
//! `P V_max = R (m_ZP T_ZP + m_SP T_SP)` gives the pressure rate in closed form,
//! `dP/dt = (k - 1)/V_max (q_ZP + q_SP + dH_ZP + dH_SP)`, and then each gas follows the
//! pressure form.
//!
//! # The envelope nodes
//!
//! Eq. 19: `dT_i/dt = q_i / (m_i c_i)`.

use serde::{Deserialize, Serialize};

/// The discrete envelope modes. They are part of the simulation state and switch only at
/// located events (see `simulation`), never inside a right-hand-side evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Modes {
    /// The ZP is fully inflated: its volume is capped at `V_max - V_SP` and it may hold
    /// superpressure.
    pub zp_full: bool,
    /// The SP is slack: its pressure equals the ZP's and its volume is below the sphere's.
    pub sp_slack: bool,
    /// The aerobot rests on the ground.
    pub on_ground: bool,
}

/// Pressures, volumes and densities of the two gases.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GasState {
    pub p_zp: f64,
    pub p_sp: f64,
    pub v_zp: f64,
    pub v_sp: f64,
    pub rho_zp: f64,
    pub rho_sp: f64,
}

/// What the gas state depends on.
#[derive(Clone, Copy, Debug)]
pub struct GasInventory {
    pub m_zp: f64,
    pub t_zp: f64,
    pub m_sp: f64,
    pub t_sp: f64,
    /// Specific gas constant of the lifting gas [J/(kg K)].
    pub r_gas: f64,
    /// Atmospheric pressure at the balloon [Pa].
    pub p_atm: f64,
    /// Volume of the taut SP sphere [m3].
    pub v_sphere: f64,
    /// Fully inflated volume of the ZP envelope, ZP gas plus SP [m3].
    pub v_max: f64,
}

/// Pressures and volumes of both gases in the given modes (table in the module docs).
pub fn gas_state(modes: Modes, g: &GasInventory) -> GasState {
    let mrt_zp = g.m_zp * g.r_gas * g.t_zp;
    let mrt_sp = g.m_sp * g.r_gas * g.t_sp;
    let (p_zp, p_sp, v_zp, v_sp) = match (modes.zp_full, modes.sp_slack) {
        (false, false) => (g.p_atm, mrt_sp / g.v_sphere, mrt_zp / g.p_atm, g.v_sphere),
        (false, true) => (g.p_atm, g.p_atm, mrt_zp / g.p_atm, mrt_sp / g.p_atm),
        (true, false) => {
            let v_zp = g.v_max - g.v_sphere;
            (mrt_zp / v_zp, mrt_sp / g.v_sphere, v_zp, g.v_sphere)
        }
        (true, true) => {
            let p = (mrt_zp + mrt_sp) / g.v_max;
            (p, p, mrt_zp / p, mrt_sp / p)
        }
    };
    GasState { p_zp, p_sp, v_zp, v_sp, rho_zp: p_zp / (g.r_gas * g.t_zp), rho_sp: p_sp / (g.r_gas * g.t_sp) }
}

/// Switching function of the ZP-full mode: the pressure the ZP would have if it were full,
/// minus the atmospheric pressure. Positive: full (the gas at zero pressure would not fit
/// into the envelope). It is the same expression in both modes, continuous across the
/// switch.
pub fn zp_full_function(sp_slack: bool, g: &GasInventory) -> f64 {
    let mrt_zp = g.m_zp * g.r_gas * g.t_zp;
    let p_full = if sp_slack {
        (mrt_zp + g.m_sp * g.r_gas * g.t_sp) / g.v_max
    } else {
        mrt_zp / (g.v_max - g.v_sphere)
    };
    p_full - g.p_atm
}

/// Switching function of the SP-slack mode: the pressure of the SP gas in the taut sphere
/// minus the ZP pressure. Negative: slack (the sphere cannot hold negative gauge pressure).
/// At a zero both modes give the same ZP pressure, so the function is continuous across the
/// switch.
pub fn sp_taut_function(zp_full: bool, g: &GasInventory) -> f64 {
    let p_sp_rigid = g.m_sp * g.r_gas * g.t_sp / g.v_sphere;
    let p_zp = gas_state(Modes { zp_full, sp_slack: false, on_ground: false }, g).p_zp;
    p_sp_rigid - p_zp
}

/// How the gas node's state is constrained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// The volume is fixed (`dV = 0`).
    Volume,
    /// The pressure is imposed and changes at `dpdt` [Pa/s].
    Pressure { dpdt: f64 },
}

/// Temperature rate of a gas node [K/s] (module docs): `q` heat in [W], `dh` net
/// enthalpy flow in [W], `mdot` net mass flow in [kg/s], `v` its volume [m3].
#[allow(clippy::too_many_arguments)]
pub fn gas_temperature_rate(
    m: f64,
    t: f64,
    mdot: f64,
    q: f64,
    dh: f64,
    v: f64,
    cp: f64,
    cv: f64,
    constraint: Constraint,
) -> f64 {
    match constraint {
        Constraint::Volume => (q + dh - mdot * cv * t) / (m * cv),
        Constraint::Pressure { dpdt } => (q + dh - mdot * cp * t + v * dpdt) / (m * cp),
    }
}

/// Pressure rate [Pa/s] of two ideal gases sharing one pressure in a rigid total volume
/// `v_total` (the ZP full with the SP slack): `(k-1)/V (sum of heat and enthalpy flows in)`.
pub fn shared_pressure_rate(gamma: f64, v_total: f64, heat_and_enthalpy_in: f64) -> f64 {
    (gamma - 1.0) / v_total * heat_and_enthalpy_in
}

/// Flows into the two gases.
#[derive(Clone, Copy, Debug, Default)]
pub struct GasFlows {
    pub q_zp: f64,
    pub q_sp: f64,
    pub dh_zp: f64,
    pub dh_sp: f64,
    pub dm_zp: f64,
    pub dm_sp: f64,
}

/// `(dT_ZP/dt, dT_SP/dt)` in the given modes; `dpatm_dt` is the rate of the atmospheric
/// pressure seen by the moving balloon, `(dP_atm/dz) v_z`.
pub fn gas_temperature_rates(
    modes: Modes,
    inv: &GasInventory,
    gs: &GasState,
    f: &GasFlows,
    cp: f64,
    dpatm_dt: f64,
) -> (f64, f64) {
    let cv = cp - inv.r_gas;
    let (c_zp, c_sp) = match (modes.zp_full, modes.sp_slack) {
        (false, false) => (Constraint::Pressure { dpdt: dpatm_dt }, Constraint::Volume),
        (false, true) => (Constraint::Pressure { dpdt: dpatm_dt }, Constraint::Pressure { dpdt: dpatm_dt }),
        (true, false) => (Constraint::Volume, Constraint::Volume),
        (true, true) => {
            let dpdt = shared_pressure_rate(cp / cv, inv.v_max, f.q_zp + f.q_sp + f.dh_zp + f.dh_sp);
            (Constraint::Pressure { dpdt }, Constraint::Pressure { dpdt })
        }
    };
    (
        gas_temperature_rate(inv.m_zp, inv.t_zp, f.dm_zp, f.q_zp, f.dh_zp, gs.v_zp, cp, cv, c_zp),
        gas_temperature_rate(inv.m_sp, inv.t_sp, f.dm_sp, f.q_sp, f.dh_sp, gs.v_sp, cp, cv, c_sp),
    )
}

/// Envelope node temperature rate [K/s], paper Eq. 19: `q / (m c)`.
#[inline]
pub fn node_temperature_rate(q: f64, heat_capacity: f64) -> f64 {
    q / heat_capacity
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 2077.26;
    const CP: f64 = 2.5 * R;

    fn inv() -> GasInventory {
        GasInventory {
            m_zp: 3.0,
            t_zp: 290.0,
            m_sp: 1.3,
            t_sp: 292.0,
            r_gas: R,
            p_atm: 86_000.0,
            v_sphere: 4.0 / 3.0 * std::f64::consts::PI * 1.25f64.powi(3),
            v_max: 40.0,
        }
    }

    #[test]
    fn gas_state_satisfies_the_ideal_gas_law_in_every_mode() {
        let g = inv();
        for zp_full in [false, true] {
            for sp_slack in [false, true] {
                let m = Modes { zp_full, sp_slack, on_ground: false };
                let s = gas_state(m, &g);
                assert!((s.p_zp * s.v_zp - g.m_zp * R * g.t_zp).abs() < 1e-9 * s.p_zp * s.v_zp);
                assert!((s.p_sp * s.v_sp - g.m_sp * R * g.t_sp).abs() < 1e-9 * s.p_sp * s.v_sp);
                if zp_full {
                    assert!((s.v_zp + s.v_sp - g.v_max).abs() < 1e-12);
                } else {
                    assert_eq!(s.p_zp, g.p_atm);
                }
                if sp_slack {
                    assert_eq!(s.p_sp, s.p_zp);
                } else {
                    assert_eq!(s.v_sp, g.v_sphere);
                }
            }
        }
    }

    #[test]
    fn switching_functions_are_continuous_at_their_zeros() {
        // Put the SP exactly at zero gauge pressure against a full ZP: both modes agree.
        let mut g = inv();
        let taut = gas_state(Modes { zp_full: true, ..Default::default() }, &g);
        g.m_sp = taut.p_zp * g.v_sphere / (R * g.t_sp);
        assert!(sp_taut_function(true, &g).abs() < 1e-9);
        let a = gas_state(Modes { zp_full: true, sp_slack: false, on_ground: false }, &g);
        let b = gas_state(Modes { zp_full: true, sp_slack: true, on_ground: false }, &g);
        assert!((a.p_zp - b.p_zp).abs() < 1e-9 && (a.v_sp - b.v_sp).abs() < 1e-12);
        // ZP exactly full at zero pressure.
        let mut g = inv();
        g.m_zp = g.p_atm * (g.v_max - g.v_sphere) / (R * g.t_zp);
        assert!(zp_full_function(false, &g).abs() < 1e-9);
        let a = gas_state(Modes::default(), &g);
        let b = gas_state(Modes { zp_full: true, ..Default::default() }, &g);
        assert!((a.v_zp - b.v_zp).abs() < 1e-12 && (a.p_zp - b.p_zp).abs() < 1e-9);
    }

    #[test]
    fn pressure_form_is_the_adiabat() {
        // No heat, no mass flow: dT/T = (R/cp) dP/P, i.e. T ~ P^((k-1)/k).
        let (m, t, p) = (3.0, 290.0, 86_000.0);
        let v = m * R * t / p;
        let dpdt = -10.0;
        let r = gas_temperature_rate(m, t, 0.0, 0.0, 0.0, v, CP, CP - R, Constraint::Pressure { dpdt });
        let expect = t * (R / CP) * dpdt / p;
        assert!((r - expect).abs() < 1e-15, "{r} {expect}");
    }

    #[test]
    fn volume_form_eq13() {
        let cv = CP - R;
        let r =
            gas_temperature_rate(2.0, 300.0, 1e-4, 50.0, 1e-4 * CP * 310.0, 1.0, CP, cv, Constraint::Volume);
        let expect = (50.0 + 1e-4 * CP * 310.0 - 1e-4 * cv * 300.0) / (2.0 * cv);
        assert!((r - expect).abs() < 1e-15);
        // Heating a rigid gas raises its temperature k times faster than at constant pressure.
        let rv = gas_temperature_rate(2.0, 300.0, 0.0, 50.0, 0.0, 1.0, CP, cv, Constraint::Volume);
        let rp =
            gas_temperature_rate(2.0, 300.0, 0.0, 50.0, 0.0, 1.0, CP, cv, Constraint::Pressure { dpdt: 0.0 });
        assert!((rv / rp - CP / cv).abs() < 1e-12);
    }

    #[test]
    fn shared_volume_conserves_total_volume() {
        // Full ZP, slack SP: the rates keep V_ZP + V_SP = V_max (d/dt of sum m R T / P = 0).
        let mut g = inv();
        let modes = Modes { zp_full: true, sp_slack: true, on_ground: false };
        g.t_sp = 280.0;
        let s = gas_state(modes, &g);
        let f = GasFlows { q_zp: 120.0, q_sp: -40.0, dh_zp: 3.0, dh_sp: 1.0, dm_zp: -1e-4, dm_sp: 1e-4 };
        let (dtz, dts) = gas_temperature_rates(modes, &g, &s, &f, CP, 0.0);
        let cv = CP - R;
        let dpdt = shared_pressure_rate(CP / cv, g.v_max, f.q_zp + f.q_sp + f.dh_zp + f.dh_sp);
        let dv = |m: f64, dm: f64, t: f64, dt: f64| {
            R * (dm * t + m * dt) / s.p_zp - m * R * t / (s.p_zp * s.p_zp) * dpdt
        };
        let total = dv(g.m_zp, f.dm_zp, g.t_zp, dtz) + dv(g.m_sp, f.dm_sp, g.t_sp, dts);
        assert!(total.abs() < 1e-12, "{total}");
    }

    #[test]
    fn node_rate_eq19() {
        assert_eq!(node_temperature_rate(100.0, 50.0), 2.0);
    }
}
