//! The table's range and axes: the load and fill range it covers, the node axes with their
//! spline weights, a load's weights on the two load axes, and the fill coordinate tau (the
//! [`crate::table`] docs).

use crate::design::ShapeDesign;
use serde::{Deserialize, Serialize};

/// The load and fill range the table must cover (make it generous: evaluation outside it
/// is an error, not an extrapolation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeRange {
    /// rho_atm - rho_zp_gas range [kg/m3].
    pub rho_diff: [f64; 2],
    /// Net base mass range [kg] (ShapeDesign::m_net: payload, fittings, SP film and gas,
    /// minus the SP's buoyancy in the ZP gas).
    pub m_net: [f64; 2],
    /// Smallest total volume to cover [m3]; None: per load, the smallest volume for which it
    /// has a physical slack shape (the fold), plus a margin of 3 % of the slack range.
    pub v_min: Option<f64>,
}

impl ShapeRange {
    /// Range from the flight's atmosphere density range, the ratio rho_zp_gas/rho_atm
    /// (about R_atm/R_gas times T_atm/T_gas) and the SP gas mass range.
    pub fn for_flight(
        design: &ShapeDesign,
        rho_atm: [f64; 2],
        gas_ratio: [f64; 2],
        m_sp_gas: [f64; 2],
        v_min: Option<f64>,
    ) -> Self {
        let rd = [rho_atm[0] * (1.0 - gas_ratio[1]), rho_atm[1] * (1.0 - gas_ratio[0])];
        let rg = [rho_atm[0] * gas_ratio[0], rho_atm[1] * gas_ratio[1]];
        let m = [design.m_net(m_sp_gas[0], rg[1]), design.m_net(m_sp_gas[1], rg[0])];
        Self { rho_diff: rd, m_net: m, v_min }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Axis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) n: usize,
}

impl Axis {
    pub(super) fn new(lo: f64, hi: f64, n: usize) -> Self {
        let n = if hi > lo { n.max(2) } else { 1 };
        Self { lo, hi, n }
    }
    pub(super) fn node(&self, i: usize) -> f64 {
        if self.n == 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.n - 1) as f64
        }
    }
    /// Start node and linear weights of the 2 nodes from there (no overshoot between
    /// columns whose values differ abruptly: the necked section).
    #[inline]
    pub(super) fn linear_weights(&self, v: f64) -> (usize, [f64; 4]) {
        if self.n == 1 {
            return (0, [1.0, 0.0, 0.0, 0.0]);
        }
        let u = ((v - self.lo) / (self.hi - self.lo) * (self.n - 1) as f64).clamp(0.0, (self.n - 1) as f64);
        let i = (u as usize).min(self.n - 2); // u >= 0: truncation is floor
        let t = u - i as f64;
        (i, [1.0 - t, t, 0.0, 0.0])
    }
    /// Start node and C1 cubic Hermite weights of the 4 nodes from there; the end
    /// intervals use second-order one-sided slopes.
    #[inline]
    pub(super) fn weights(&self, v: f64) -> (usize, [f64; 4]) {
        let n = self.n;
        if n == 1 {
            return (0, [1.0, 0.0, 0.0, 0.0]);
        }
        let u = ((v - self.lo) / (self.hi - self.lo) * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
        if n == 2 {
            return (0, [1.0 - u, u, 0.0, 0.0]);
        }
        let i = (u as usize).min(n - 2); // u >= 0: truncation is floor
        let t = u - i as f64;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        if i == 0 {
            (0, [h00 - 1.5 * h10 - 0.5 * h11, 2.0 * h10 + h01, -0.5 * h10 + 0.5 * h11, 0.0])
        } else if i == n - 2 {
            (i - 1, [-0.5 * h10 + 0.5 * h11, h00 - 2.0 * h11, h01 + 0.5 * h10 + 1.5 * h11, 0.0])
        } else {
            (i - 1, [-0.5 * h10, h00 - 0.5 * h11, h01 + 0.5 * h10, 0.5 * h11])
        }
    }
}

/// A load's first node and spline weights on the two load axes (x = ln rho_diff, y = M_net).
#[derive(Clone, Copy)]
pub(super) struct LoadPoint {
    pub(super) sx: usize,
    pub(super) wx: [f64; 4],
    pub(super) sy: usize,
    pub(super) wy: [f64; 4],
}

/// Fill coordinate tau of a volume (module docs).
#[inline]
pub(super) fn fill_coord(v: f64, v_lo: f64, v_ref: f64, v_max: f64) -> f64 {
    let w = ((v - v_ref) / (v_max - v_ref)).max(0.0);
    let w_lo = ((v_lo - v_ref) / (v_max - v_ref)).max(0.0);
    ((1.0 - w.sqrt()) / (1.0 - w_lo.sqrt())).max(0.0).sqrt().sqrt()
}

/// Inverse of [`fill_coord`].
pub(super) fn fill_volume(tau: f64, v_lo: f64, v_ref: f64, v_max: f64) -> f64 {
    let w_lo = ((v_lo - v_ref) / (v_max - v_ref)).max(0.0);
    let sw = 1.0 - tau * tau * tau * tau * (1.0 - w_lo.sqrt());
    v_ref + (v_max - v_ref) * sw * sw
}
