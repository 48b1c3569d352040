//! Evaluation above the table's floor: a load's range check and spline weights, the
//! per-column values and the C1 interpolant of the node values, the branch-gap flag and the
//! outputs of interpolated values; below the floor it hands over to `low_fill`.

use super::axes::{fill_coord, LoadPoint};
use super::{ShapeModel, I_A3, I_A4, I_ASIDE, I_BETA, I_H, I_RMAX, I_SL, I_SW, I_ZP, NV};
use crate::bvp::l_zp;
use crate::design::{LoadGroups, Regime, ShapeLoad, ShapeOutput, StandIn};
use crate::error::ShapeError;
use std::f64::consts::PI;

/// The packed values [`ShapeFields::Thermal`] interpolates.
const THERMAL_FIELDS: [usize; 6] = [I_BETA, I_RMAX, I_ASIDE, I_A3, I_A4, I_SW];

/// Which outputs a shape evaluation computes ([`ShapeModel::eval_fields`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeFields {
    /// Every output ([`ShapeModel::eval`]).
    All,
    /// What the heat balance and the drag read: the node areas and film masses, A_top,
    /// A_side, r_max, beta, s_widest and the convective lengths. Above the table's floor the
    /// interpolant skips z_p, s_l and the height (NaN) and the branch-gap test (the regime
    /// is `Slack` there): a third fewer interpolated values.
    Thermal,
}

impl ShapeModel {
    /// Smallest total volume the table covers at this load [m3] (interpolated over the
    /// load columns like every other table value).
    pub fn v_min(&self, load: &ShapeLoad) -> Result<f64, ShapeError> {
        let (rho_diff, m_net) = self.load_coords(load)?;
        Ok(self.v_lo_at(rho_diff, m_net))
    }

    /// Smallest covered volume over the whole load range [m3].
    pub fn v_min_all(&self) -> f64 {
        self.t.v_lo.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
    }

    pub(super) fn v_lo_at(&self, rho_diff: f64, m_net: f64) -> f64 {
        self.col_interp(&self.t.v_lo, rho_diff, m_net)
    }

    /// A per-load-column value interpolated over the load axes like the table itself.
    fn col_interp(&self, col: &[f64], rho_diff: f64, m_net: f64) -> f64 {
        let [v] = self.cols_at([col], &self.load_point(rho_diff, m_net));
        v
    }

    /// The spline weights of a load on the two load axes: computed once per evaluation and
    /// shared by every per-column value and the table interpolant (one `ln` and two weight
    /// sets instead of five of each: the same arithmetic, the same results to the bit).
    #[inline]
    fn load_point(&self, rho_diff: f64, m_net: f64) -> LoadPoint {
        let (sx, wx) = self.t.ax.weights(rho_diff.ln());
        let (sy, wy) = self.t.ay.weights(m_net);
        LoadPoint { sx, wx, sy, wy }
    }

    /// Per-load-column values interpolated over the load axes at the load `lp`, in one pass.
    #[inline]
    fn cols_at<const K: usize>(&self, cols: [&[f64]; K], lp: &LoadPoint) -> [f64; K] {
        let LoadPoint { sx, wx, sy, wy } = *lp;
        let (nx, ny) = (self.t.ax.n, self.t.ay.n);
        let mut v = [0.0; K];
        for (a, &wa) in wx[..(nx - sx).min(4)].iter().enumerate() {
            for (b, &wb) in wy[..(ny - sy).min(4)].iter().enumerate() {
                if wa * wb != 0.0 {
                    let c = (sx + a) * ny + sy + b;
                    for k in 0..K {
                        v[k] += wa * wb * cols[k][c];
                    }
                }
            }
        }
        v
    }

    /// (rho_diff, M_net) of a load, checked against the table's range.
    pub(super) fn load_coords(&self, load: &ShapeLoad) -> Result<(f64, f64), ShapeError> {
        let (rho_diff, m_net) = LoadGroups::load_coords(&self.design, load)?;
        let tol = 1e-9;
        let [r0, r1] = self.t.range.rho_diff;
        if rho_diff < r0 * (1.0 - tol) || rho_diff > r1 * (1.0 + tol) {
            return Err(ShapeError::OutOfTableRange { name: "rho_diff", value: rho_diff, min: r0, max: r1 });
        }
        let [m0, m1] = self.t.range.m_net;
        if m_net < m0 * (1.0 - tol) || m_net > m1 * (1.0 + tol) {
            return Err(ShapeError::OutOfTableRange { name: "M_net", value: m_net, min: m0, max: m1 });
        }
        Ok((rho_diff, m_net))
    }

    /// Fast evaluation (no allocation): the inflated geometry for v_total >= v_max, the
    /// table's interpolant down to its floor [`ShapeModel::v_min`], and below the floor the
    /// necked regime with its bridge ([`ShapeModel::necked_range`]; docs/model-shape.md
    /// "Necked regime"), clamped below its range. Errors for invalid inputs and loads
    /// outside the table's range only.
    pub fn eval(&self, load: &ShapeLoad) -> Result<ShapeOutput, ShapeError> {
        self.eval_fields(load, ShapeFields::All)
    }

    /// [`ShapeModel::eval`] of the outputs `fields` asks for: with [`ShapeFields::Thermal`]
    /// the fields it names are those of `eval` to the bit, the others NaN (and the regime
    /// `Slack`, not the gap's stand-in) above the table's floor; below it every field is computed.
    pub fn eval_fields(&self, load: &ShapeLoad, fields: ShapeFields) -> Result<ShapeOutput, ShapeError> {
        let (rho_diff, m_net) = self.load_coords(load)?;
        let v_max = self.v_max();
        if load.v_total >= v_max {
            return Ok(self.t.full);
        }
        let lp = self.load_point(rho_diff, m_net);
        let [v_lo, v_ref] = self.cols_at([&self.t.v_lo, &self.t.v_ref], &lp);
        if load.v_total < v_lo {
            // tau = 1 is exactly fill_coord(v_lo): the floor shape equals the table's value
            // at v_lo, so the extension starts continuously.
            let floor = self.unpack(&self.interp_at(&lp, 1.0), v_lo, false);
            if self.t.low.is_empty() {
                return Ok(self.below_floor(&floor, load.v_total, v_lo));
            }
            return Ok(self.low_fill(&floor, rho_diff, m_net, load.v_total, v_lo));
        }
        let tau = fill_coord(load.v_total, v_lo, v_ref, v_max);
        Ok(match fields {
            ShapeFields::All => {
                let mut out = self.unpack(&self.interp_at(&lp, tau), load.v_total, false);
                if self.in_gap(&lp, load.v_total) {
                    out.regime = Regime::StandIn(StandIn::Gap);
                }
                out
            }
            ShapeFields::Thermal => {
                let v = self.interp_fields(&lp, tau, THERMAL_FIELDS);
                let mut packed = [f64::NAN; NV];
                for (k, &i) in THERMAL_FIELDS.iter().enumerate() {
                    packed[i] = v[k];
                }
                self.unpack(&packed, load.v_total, false)
            }
        })
    }

    /// True inside the (interpolated) branch gap of the load: the table bridges it.
    fn in_gap(&self, lp: &LoadPoint, v_total: f64) -> bool {
        if self.t.gap_lo.len() != self.t.v_lo.len() {
            return false;
        }
        let [lo, hi] = self.cols_at([&self.t.gap_lo, &self.t.gap_hi], lp);
        v_total > lo && v_total < hi
    }

    /// Table interpolant of the packed values at the load `lp` and fill coordinate `tau`.
    #[inline]
    fn interp_at(&self, lp: &LoadPoint, tau: f64) -> [f64; NV] {
        self.interp_fields(lp, tau, [I_BETA, I_ZP, I_SL, I_RMAX, I_ASIDE, I_A3, I_A4, I_SW, I_H])
    }

    /// The table interpolant of the packed values `fields` (in that order) at the load `lp`
    /// and fill coordinate `tau`: each one the same sum in the same order, whichever the
    /// other fields.
    #[inline(always)]
    fn interp_fields<const K: usize>(&self, lp: &LoadPoint, tau: f64, fields: [usize; K]) -> [f64; K] {
        let LoadPoint { sx, wx, sy, wy } = *lp;
        let (st, wt) = self.t.at.weights(tau);
        let (nx, ny, nt) = (self.t.ax.n, self.t.ay.n, self.t.at.n);
        // the weights past an axis' last node are zero: each column's fill nodes are one
        // slice, and a zero weight adds nothing to the sums
        let wt = &wt[..(nt - st).min(4)];
        let mut acc = [0.0; K];
        for (a, &wa) in wx[..(nx - sx).min(4)].iter().enumerate() {
            if wa == 0.0 {
                continue;
            }
            for (b, &wb) in wy[..(ny - sy).min(4)].iter().enumerate() {
                let wab = wa * wb;
                if wab == 0.0 {
                    continue;
                }
                let base = ((sx + a) * ny + sy + b) * nt + st;
                for (node, &wc) in self.t.data[base..base + wt.len()].iter().zip(wt) {
                    let w = wab * wc;
                    for k in 0..K {
                        acc[k] += w * node[fields[k]];
                    }
                }
            }
        }
        acc
    }

    /// Outputs at V_total of packed values: a slack shape's ([`pack`]), or with `necked` a
    /// necked one's ([`pack_necked`]: s_b in the place of beta, the SP wrapped).
    ///
    /// [`pack`]: super::data::pack
    /// [`pack_necked`]: super::data::pack_necked
    pub(super) fn unpack(&self, v: &[f64; NV], v_total: f64, necked: bool) -> ShapeOutput {
        let bvp = &self.t.bvp;
        let d = &bvp.design;
        let r = d.r_sp;
        let (beta, node_12, node_film_mass, regime) = if necked {
            (PI, [d.a_sp(), 0.0], bvp.necked_film_masses(v[I_BETA], v[I_SW]), Regime::Necked)
        } else {
            let beta = v[I_BETA];
            let a1 = 2.0 * PI * r * r * (1.0 - beta.cos());
            (beta, [a1, d.a_sp() - a1], bvp.film_masses(beta, a1, v[I_SW]), Regime::Slack)
        };
        ShapeOutput {
            a_top: PI * v[I_RMAX] * v[I_RMAX],
            a_side: v[I_ASIDE],
            node_area: [node_12[0], node_12[1], v[I_A3], v[I_A4]],
            node_film_mass,
            beta,
            z_p: v[I_ZP],
            s_l: v[I_SL],
            s_widest: v[I_SW],
            r_max: v[I_RMAX],
            height: v[I_H],
            l_zp: l_zp(v_total - d.v_sp()),
            l_sp: 2.0 * r,
            l_outer: 2.0 * v[I_RMAX],
            regime,
        }
    }
}
