//! Below the table's floor: the necked regime (interpolated linearly over the load columns),
//! the bridge or the transition from the floor down to its top, and the blend to a
//! collapsed limit of a table without any necked family (docs/model-shape.md "Necked
//! regime", "Transition").

use super::{ShapeModel, NV};
use crate::design::{Regime, ShapeLoad, ShapeOutput, StandIn};
use crate::error::ShapeError;
use std::f64::consts::PI;

impl ShapeModel {
    /// A per-column value of the necked section, interpolated linearly over the load axes.
    fn low_interp_by(&self, f: impl Fn(usize) -> f64, rho_diff: f64, m_net: f64) -> f64 {
        let mut v = 0.0;
        self.low_columns(rho_diff, m_net, |c, w| v += w * f(c));
        v
    }

    /// Calls `f(column, weight)` for the load columns of the necked section's linear
    /// interpolation at (rho_diff, M_net).
    #[inline]
    fn low_columns(&self, rho_diff: f64, m_net: f64, mut f: impl FnMut(usize, f64)) {
        let (sx, wx) = self.t.ax.linear_weights(rho_diff.ln());
        let (sy, wy) = self.t.ay.linear_weights(m_net);
        for (a, &wa) in wx.iter().enumerate() {
            for (b, &wb) in wy.iter().enumerate() {
                if wa * wb != 0.0 {
                    f((sx + a).min(self.t.ax.n - 1) * self.t.ay.n + (sy + b).min(self.t.ay.n - 1), wa * wb);
                }
            }
        }
    }

    /// Fallback of a table without any necked family (docs/model-shape.md "Necked regime"),
    /// below the BVP's floor v_floor (the table's lowest fill for the load): Eqs. 6-8 with the taut-apex join have no shape below their fold (the cap edge
    /// would need compressive hoop stress), and the paper leaves this range open. Modelling
    /// choice: linear in V_total between
    /// the floor shape (f = 0 at v_floor) and a collapsed limit at V_total = V_SP (f = 1,
    /// clamped below): the ZP film draped over the SP with its excess folded around and
    /// below it. The film keeps its SP contact and its material (the thermal areas change
    /// little), so node areas, film masses, beta, z_p, s_l and s_widest stay the floor's;
    /// the outer shape shrinks to the SP sphere (r_max -> R_SP, so A_top = pi r_max^2 ->
    /// pi R_SP^2; A_side -> pi R_SP^2; height and l_outer -> 2 R_SP); the ZP gas length goes
    /// to 0.1 of its floor value (a thin gas layer in the folds, kept finite for the
    /// convection correlations). Continuous in V_total and in the load (v_floor and the
    /// floor shape are the table's C1 interpolants).
    pub(super) fn below_floor(&self, floor: &ShapeOutput, v_total: f64, v_floor: f64) -> ShapeOutput {
        let r = self.t.bvp.design.r_sp;
        let v_sp = self.t.bvp.design.v_sp();
        // blend fraction; a floor at or below V_SP (not met by a physical design) collapses
        // at once
        let f = ((v_floor - v_total) / (v_floor - v_sp).max(1e-12 * v_floor)).clamp(0.0, 1.0);
        let lerp = |a: f64, b: f64| a + f * (b - a);
        let a_sp_disc = PI * r * r;
        let r_max = lerp(floor.r_max, r);
        ShapeOutput {
            // pi r_max^2 as everywhere: from the floor's down to the SP's disc, monotone
            a_top: PI * r_max * r_max,
            a_side: lerp(floor.a_side, a_sp_disc),
            r_max,
            height: lerp(floor.height, 2.0 * r),
            l_zp: lerp(floor.l_zp, L_ZP_COLLAPSED * floor.l_zp),
            l_outer: 2.0 * r_max,
            regime: Regime::StandIn(StandIn::Bridge),
            ..*floor
        }
    }

    /// Below the floor with a necked section: the necked family (interpolated linearly over
    /// the load columns at the same fraction u of each column's necked volume range, so that its
    /// top is one shape) below its top v_nt, and between v_nt and the floor a linear bridge
    /// in V_total from the floor shape to the necked top shape: the `Transition` between
    /// the two where both exist across the band, else a `StandIn::Bridge` (neither the
    /// paper's BVP nor the necked regime has a shape there for this load,
    /// docs/model-shape.md "Necked regime", "Transition"). Below the necked family's lowest volume its last
    /// shape is held (a `StandIn::Necked`, as is a borrowed column's shape). Continuous in V_total and in the load.
    pub(super) fn low_fill(
        &self,
        floor: &ShapeOutput,
        rho_diff: f64,
        m_net: f64,
        v_total: f64,
        v_lo: f64,
    ) -> ShapeOutput {
        let [bot, top] = self.necked_bounds(rho_diff, m_net, v_lo);
        if v_total >= top {
            let necked_top = self.unpack(&self.necked_at(rho_diff, m_net, 0.0), top, true);
            let f = if v_lo > top { (v_lo - v_total) / (v_lo - top) } else { 1.0 };
            let mut o = mix(floor, &necked_top, f.clamp(0.0, 1.0));
            o.regime = if self.transition_at(rho_diff, m_net, top, v_lo) {
                Regime::Transition
            } else {
                Regime::StandIn(StandIn::Bridge)
            };
            return o;
        }
        let u = if top > bot { (top - v_total) / (top - bot) } else { 1.0 };
        let mut o = self.unpack(&self.necked_at(rho_diff, m_net, u.min(1.0)), v_total.max(bot), true);
        let mut borrowed = false;
        // (a weight of round-off size at a column node does not count)
        self.low_columns(rho_diff, m_net, |c, w| borrowed |= w > 1e-9 && self.t.low[c].borrowed);
        if u > 1.0 || borrowed {
            o.regime = Regime::StandIn(StandIn::Necked);
        }
        o
    }

    /// Whether the band from the necked top `v_nt` to the floor `v_lo` at this load is the
    /// transition between the two families (docs/model-shape.md "Transition"): every column
    /// it interpolates has its own necked family and a slack family that ends at a fold, the
    /// fold (interpolated like the other per-column values) lies `TRANSITION_FOLD_MARGIN`
    /// V_max or more below v_nt, so that a slack shape exists at every fill of the band and
    /// both at its bottom, and the band is at most `TRANSITION_WIDTH` V_max wide.
    fn transition_at(&self, rho_diff: f64, m_net: f64, v_nt: f64, v_lo: f64) -> bool {
        let (mut ok, mut wv, mut ws) = (true, 0.0, 0.0);
        // (a weight of round-off size at a column node does not count)
        self.low_columns(rho_diff, m_net, |c, w| {
            if w > 1e-9 {
                let l = &self.t.low[c];
                match l.v_fold {
                    Some(vf) if !l.borrowed => (wv, ws) = (wv + w * vf, ws + w),
                    _ => ok = false,
                }
            }
        });
        ok && ws > 0.0 && is_transition(wv / ws, v_nt, v_lo, self.t.bvp.v_max())
    }

    /// [lowest, highest] volume of the necked section at this load (the columns' ranges
    /// interpolated like every per-column value; the top at most the floor `v_lo`).
    fn necked_bounds(&self, rho_diff: f64, m_net: f64, v_lo: f64) -> [f64; 2] {
        let lo = &self.t.low;
        let top = self.low_interp_by(|c| lo[c].v[0], rho_diff, m_net).min(v_lo);
        let bot = self.low_interp_by(|c| lo[c].v[lo[c].v.len() - 1], rho_diff, m_net).min(top);
        [bot, top]
    }

    /// The necked section's volume range [lowest, highest] at this load [m3]: the necked
    /// regime between them, the bridge from the highest to the floor ([`ShapeModel::v_min`]),
    /// the lowest shape held below the lowest. None without a necked section.
    pub fn necked_range(&self, load: &ShapeLoad) -> Result<Option<[f64; 2]>, ShapeError> {
        let (rho_diff, m_net) = self.load_coords(load)?;
        if self.t.low.is_empty() {
            return Ok(None);
        }
        Ok(Some(self.necked_bounds(rho_diff, m_net, self.v_lo_at(rho_diff, m_net))))
    }

    /// Necked packed values at fill fraction u of the columns' necked ranges.
    #[inline]
    fn necked_at(&self, rho_diff: f64, m_net: f64, u: f64) -> [f64; NV] {
        let mut acc = [0.0; NV];
        self.low_columns(rho_diff, m_net, |c, w| {
            let v = self.t.low[c].at(u);
            for k in 0..NV {
                acc[k] += w * v[k];
            }
        });
        acc
    }
}

/// ZP gas convective length of the collapsed limit (V_total = V_SP) as a fraction of its
/// value at the floor (ShapeModel::below_floor).
const L_ZP_COLLAPSED: f64 = 0.1;

/// Widest band [V_max] between a column's necked top and its floor that counts as the
/// transition between the two families (a floor raised far above its fold by the floors'
/// Lipschitz envelope leaves a wide band whose bridge stands in for slack shapes the table
/// does not hold: a `StandIn::Bridge` instead).
const TRANSITION_WIDTH: f64 = 0.05;
/// How far [V_max] the interpolated fold must lie below the necked top for the band to be
/// the transition: three times the largest error of the interpolated fold against the
/// loads' own folds measured on the presets' design-range tables (1.6e-3 V_max, test
/// `the_transition_band_has_a_slack_shape_at_every_fill_and_a_necked_one_at_its_bottom` in
/// `src/aerobot/physics/tests/design_range.rs`).
const TRANSITION_FOLD_MARGIN: f64 = 0.005;
/// Whether the band from the necked top `v_nt` to the floor `v_lo` is the transition, given
/// the slack family's fold `v_fold` ([`ShapeModel::transition_at`]).
pub(super) fn is_transition(v_fold: f64, v_nt: f64, v_lo: f64, v_max: f64) -> bool {
    v_fold <= v_nt - TRANSITION_FOLD_MARGIN * v_max && v_lo - v_nt <= TRANSITION_WIDTH * v_max
}

/// (1 - f) a + f b for every real-valued output (the regime for the caller to set).
fn mix(a: &ShapeOutput, b: &ShapeOutput, f: f64) -> ShapeOutput {
    let l = |x: f64, y: f64| x + f * (y - x);
    let mut node_area = [0.0; crate::design::NODES];
    let mut node_film_mass = [0.0; crate::design::NODES];
    for k in 0..crate::design::NODES {
        node_area[k] = l(a.node_area[k], b.node_area[k]);
        node_film_mass[k] = l(a.node_film_mass[k], b.node_film_mass[k]);
    }
    let r_max = l(a.r_max, b.r_max);
    ShapeOutput {
        a_top: PI * r_max * r_max,
        a_side: l(a.a_side, b.a_side),
        node_area,
        node_film_mass,
        beta: l(a.beta, b.beta),
        z_p: l(a.z_p, b.z_p),
        s_l: l(a.s_l, b.s_l),
        s_widest: l(a.s_widest, b.s_widest),
        r_max,
        height: l(a.height, b.height),
        l_zp: l(a.l_zp, b.l_zp),
        l_sp: l(a.l_sp, b.l_sp),
        l_outer: 2.0 * r_max,
        regime: Regime::Slack,
    }
}
