//! The tabulated data shared between models: the node values per load column, the necked
//! columns below the floors, the build statistics, the dimension check of a restored table,
//! and the packing of a shape's outputs into node values.

use super::axes::Axis;
use super::ShapeRange;
use super::{I_A3, I_A4, I_ASIDE, I_BETA, I_H, I_RMAX, I_SL, I_SW, I_ZP, NV};
use crate::bvp::Bvp;
use crate::design::ShapeOutput;
use serde::{Deserialize, Serialize};

/// Build statistics.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TableStats {
    /// Number of table nodes solved.
    pub nodes: usize,
    /// Largest end-condition residual over all nodes (|theta err| [rad], |r err| [m]).
    pub max_end_residual: f64,
    /// Largest fold volume over the range (smallest fill with a slack shape) [m3].
    pub v_fold_max: f64,
    /// Fill nodes inside a branch gap, bridged between its exact end shapes (not solves).
    #[serde(default)]
    pub bridged_nodes: usize,
    /// Necked shapes tabulated below the floors (all load columns).
    #[serde(default)]
    pub necked_nodes: usize,
    /// Load columns with a necked family of their own (the others borrow the nearest one's).
    #[serde(default)]
    pub necked_columns: usize,
    /// Load columns whose band between the necked top and the floor is the transition
    /// between the two families (not flagged; docs/model-shape.md "Transition").
    #[serde(default)]
    pub transition_columns: usize,
}

/// The tabulated shape of one envelope geometry and film (the parameters of
/// [`crate::TableKey`]) over a load range: shared between models by `Arc`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Table {
    pub(crate) bvp: Bvp,
    pub(crate) range: ShapeRange,
    pub(super) ax: Axis,
    pub(super) ay: Axis,
    pub(super) at: Axis,
    /// Smallest covered volume per load column [m3].
    pub(super) v_lo: Vec<f64>,
    /// Reference (fold) volume V_f of the fill coordinate per load column [m3].
    pub(super) v_ref: Vec<f64>,
    /// Branch gap (V_s, V_c) per load column [m3]; both V_c (or V_max) without a gap.
    pub(super) gap_lo: Vec<f64>,
    pub(super) gap_hi: Vec<f64>,
    /// Node values, index ((ix * ny) + iy) * nt + it.
    pub(super) data: Vec<[f64; NV]>,
    /// Necked low-fill section per load column (docs/model-shape.md "Necked regime"); empty
    /// when no column has a necked family (then the blend to a collapsed limit).
    #[serde(default)]
    pub(super) low: Vec<LowColumn>,
    pub(super) full: ShapeOutput,
    pub(super) stats: TableStats,
}

/// The necked family of one load column below its floor: its path points, volume
/// decreasing, each with its packed outputs ([`pack_necked`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct LowColumn {
    pub(super) v: Vec<f64>,
    pub(super) data: Vec<[f64; NV]>,
    /// True when this load has no necked family and the column holds the nearest column's
    /// (a stand-in: the states it contributes to are `StandIn::Necked`).
    #[serde(default)]
    pub(super) borrowed: bool,
    /// The fold volume of this load's slack family (the paper's BVP), when its path ended
    /// at a fold (docs/model-shape.md "Transition").
    #[serde(default)]
    pub(super) v_fold: Option<f64>,
}

impl LowColumn {
    /// Packed outputs at the fill fraction u in [0, 1] of this column's volume range (0 at
    /// its top), linear in V between its points.
    #[inline]
    pub(super) fn at(&self, u: f64) -> [f64; NV] {
        let n = self.v.len();
        let v = self.v[0] - u.clamp(0.0, 1.0) * (self.v[0] - self.v[n - 1]);
        let k = (0..n - 1).find(|&k| v >= self.v[k + 1]).unwrap_or(n - 2);
        let (a, b) = (&self.data[k], &self.data[k + 1]);
        let f = ((self.v[k] - v) / (self.v[k] - self.v[k + 1])).clamp(0.0, 1.0);
        let mut o = [0.0; NV];
        for i in 0..NV {
            o[i] = a[i] + f * (b[i] - a[i]);
        }
        o
    }
}

impl Table {
    /// Checks that the table's dimensions agree, as [`ShapeModel::new`] builds them: a table
    /// restored from bytes may not (found by fuzzing saved FMU states: an axis of 300 nodes
    /// over 56 columns indexed out of bounds). Every axis has a node and finite, ordered
    /// ends; the per-column arrays have one value per load column (the gap arrays may be
    /// empty: no gap); the node array has one entry per node.
    ///
    /// [`ShapeModel::new`]: super::ShapeModel::new
    pub(crate) fn check_dimensions(&self) -> Result<(), String> {
        for (name, a) in [("ln(rho_diff)", &self.ax), ("M_net", &self.ay), ("fill", &self.at)] {
            if a.n == 0 || !(a.lo.is_finite() && a.hi.is_finite()) || (a.n > 1 && a.hi <= a.lo) {
                return Err(format!("shape table axis {name}: {} nodes over {}..{}", a.n, a.lo, a.hi));
            }
        }
        let too_large = || "shape table: the node count overflows".to_string();
        let cols = self.ax.n.checked_mul(self.ay.n).ok_or_else(too_large)?;
        let nodes = cols.checked_mul(self.at.n).ok_or_else(too_large)?;
        for (name, len, empty_ok) in [
            ("v_lo", self.v_lo.len(), false),
            ("v_ref", self.v_ref.len(), false),
            ("gap_lo", self.gap_lo.len(), true),
            ("gap_hi", self.gap_hi.len(), true),
        ] {
            if len != cols && !(empty_ok && len == 0) {
                return Err(format!("shape table: {name} has {len} values for {cols} load columns"));
            }
        }
        if self.gap_lo.len() != self.gap_hi.len() {
            return Err("shape table: gap_lo and gap_hi differ in length".into());
        }
        if !self.low.is_empty() && self.low.len() != cols {
            return Err(format!("shape table: {} necked columns for {cols} load columns", self.low.len()));
        }
        for (c, lc) in self.low.iter().enumerate() {
            let ordered = lc.v.windows(2).all(|w| w[1] < w[0]) && lc.v.iter().all(|v| v.is_finite());
            if lc.v.len() < 2 || lc.v.len() != lc.data.len() || !ordered {
                return Err(format!(
                    "shape table: necked column {c} has {} volumes (ordered: {ordered}) for {} nodes",
                    lc.v.len(),
                    lc.data.len()
                ));
            }
        }
        if self.data.len() != nodes {
            return Err(format!("shape table: {} nodes stored for {nodes} grid nodes", self.data.len()));
        }
        Ok(())
    }
}

pub(super) fn pack(o: &ShapeOutput) -> [f64; NV] {
    let mut v = [0.0; NV];
    v[I_BETA] = o.beta;
    v[I_ZP] = o.z_p;
    v[I_SL] = o.s_l;
    v[I_RMAX] = o.r_max;
    v[I_ASIDE] = o.a_side;
    v[I_A3] = o.node_area[2];
    v[I_A4] = o.node_area[3];
    v[I_SW] = o.s_widest;
    v[I_H] = o.height;
    v
}

/// Packed necked values: as [`pack`] with s_b (the bubble's bottom, material coordinate) in
/// the place of beta (= pi).
pub(super) fn pack_necked(s: &crate::necked::NeckSolution) -> [f64; NV] {
    let mut v = pack(&s.output);
    v[I_BETA] = s.unknowns.s_b;
    v
}

/// a + f (b - a), value by value.
pub(super) fn lerp_packed(a: &[f64; NV], b: &[f64; NV], f: f64) -> [f64; NV] {
    std::array::from_fn(|k| a[k] + f * (b[k] - a[k]))
}
