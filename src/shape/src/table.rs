//! The run-time shape model: a table of direct BVP solutions over the flight's range of
//! loads and fills, built at initialisation from the current design (no offline step),
//! interpolated by C1 tensor-product cubic Hermite (Catmull-Rom) splines.
//!
//! Axes: x = ln(rho_diff), y = M_net (the net base mass, design::ShapeDesign::m_net), and
//! the fill tau = ((1 - sqrt(w))/(1 - sqrt(w_lo)))^(1/4) in [0, 1], w = (V - V_f)/(V_max - V_f)
//! with V_f the fold volume of the load column (the smallest volume of its slack family) and
//! w_lo the same of the table's lowest volume. Both ends of the fill range are singular in V:
//! at full inflation the areas move like the square of the free section's length and
//! V_max - V like its fourth power (1 - sqrt(w) ~ (1 - w)/2, hence the fourth root), and at
//! the fold V - V_f grows like the square of the distance in s_l (the unknowns go like
//! sqrt(V - V_f) = sqrt(w) ~ 1 - tau^4). With this coordinate the outputs are smooth in tau at
//! both ends. tau = 0 is the exact inflated geometry for every load.

use crate::bvp::{Bvp, PathResult, ShapeSolution};
use crate::design::{LoadGroups, ShapeDesign, ShapeLoad, ShapeOutput};
use crate::error::{check_pos, ShapeError};
use crate::inflated::InflatedGeometry;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Tabulated values per node.
const NV: usize = 9;
const I_BETA: usize = 0;
const I_ZP: usize = 1;
const I_SL: usize = 2;
const I_RMAX: usize = 3;
const I_ASIDE: usize = 4;
const I_A3: usize = 5;
const I_A4: usize = 6;
const I_SW: usize = 7;
const I_H: usize = 8;

/// RK4 steps over the free section in every solve. Against 1600 steps, 64 steps err by at
/// most 7.5e-5 m2 in A_top, 2.2e-5 m2 in A_side, 1.0e-4 m2 in a node area and 8.0e-7 rad in
/// beta over the Nevada and Venus load corners (docs/model-shape.md, "Method"): 50 times
/// below the table's interpolation error at its best, at a third of the former 200 steps'
/// cost (the error goes like the step to the fourth power).
pub const BVP_STEPS: usize = 64;

/// RK4 steps of the shots along each load column's path (the continuation from full
/// inflation to the family's end). The path's shapes only seed the node solves, which are
/// made on [`BVP_STEPS`], and locate the family's end and branches, which the fold estimate,
/// the gap ends and the nodes refine on [`BVP_STEPS`]; at 32 steps its shapes err by about 16
/// times the 64-step error (docs/model-shape.md, "Method"), and the path costs half (a
/// quarter of the Venus table build; the table's errors against direct solves are
/// unchanged, docs/performance.md "Changed geometry").
const PATH_STEPS: usize = BVP_STEPS / 2;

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
struct Axis {
    lo: f64,
    hi: f64,
    n: usize,
}

impl Axis {
    fn new(lo: f64, hi: f64, n: usize) -> Self {
        let n = if hi > lo { n.max(2) } else { 1 };
        Self { lo, hi, n }
    }
    fn node(&self, i: usize) -> f64 {
        if self.n == 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.n - 1) as f64
        }
    }
    /// Start node and linear weights of the 2 nodes from there (no overshoot between
    /// columns whose values differ abruptly: the necked section).
    #[inline]
    fn linear_weights(&self, v: f64) -> (usize, [f64; 4]) {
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
    fn weights(&self, v: f64) -> (usize, [f64; 4]) {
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

/// The packed values [`ShapeFields::Thermal`] interpolates.
const THERMAL_FIELDS: [usize; 6] = [I_BETA, I_RMAX, I_ASIDE, I_A3, I_A4, I_SW];

/// Which outputs a shape evaluation computes ([`ShapeModel::eval_fields`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeFields {
    /// Every output ([`ShapeModel::eval`]).
    All,
    /// What the heat balance and the drag read: the node areas and film masses, A_top,
    /// A_side, r_max, beta, s_widest and the convective lengths. Above the table's floor the
    /// interpolant skips z_p, s_l and the height (NaN) and the branch-gap test (`bridged`
    /// false): a third fewer interpolated values.
    Thermal,
}

/// A load's first node and spline weights on the two load axes (x = ln rho_diff, y = M_net).
#[derive(Clone, Copy)]
struct LoadPoint {
    sx: usize,
    wx: [f64; 4],
    sy: usize,
    wy: [f64; 4],
}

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
    ax: Axis,
    ay: Axis,
    at: Axis,
    /// Smallest covered volume per load column [m3].
    v_lo: Vec<f64>,
    /// Reference (fold) volume V_f of the fill coordinate per load column [m3].
    v_ref: Vec<f64>,
    /// Branch gap (V_s, V_c) per load column [m3]; both V_c (or V_max) without a gap.
    gap_lo: Vec<f64>,
    gap_hi: Vec<f64>,
    /// Node values, index ((ix * ny) + iy) * nt + it.
    data: Vec<[f64; NV]>,
    /// Necked low-fill section per load column (docs/model-shape.md "Necked regime"); empty
    /// when no column has a necked family (then the blend to a collapsed limit).
    #[serde(default)]
    low: Vec<LowColumn>,
    full: ShapeOutput,
    stats: TableStats,
}

/// The necked family of one load column below its floor: its path points, volume
/// decreasing, each with its packed outputs ([`pack_necked`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct LowColumn {
    v: Vec<f64>,
    data: Vec<[f64; NV]>,
    /// True when this load has no necked family and the column holds the nearest column's
    /// (a stand-in; states it contributes to are flagged `below_bvp`).
    #[serde(default)]
    borrowed: bool,
    /// The fold volume of this load's slack family (the paper's BVP), when its path ended
    /// at a fold (docs/model-shape.md "Transition").
    #[serde(default)]
    v_fold: Option<f64>,
}

impl LowColumn {
    /// Packed outputs at the fill fraction u in [0, 1] of this column's volume range (0 at
    /// its top), linear in V between its points.
    #[inline]
    fn at(&self, u: f64) -> [f64; NV] {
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

/// The shape model: built once at initialisation (or taken from the process-wide cache,
/// [`ShapeModel::shared`], or from a serialized table, [`ShapeModel::from_bytes`]),
/// evaluated in the ODE right-hand side. The table is shared (`Arc`); the design's payload
/// and fittings enter only through M_net, so models of one geometry with different payloads
/// share one table. Serialized (the FMU state) with its table; a deserialized model owns a
/// fresh copy.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShapeModel {
    pub(crate) design: ShapeDesign,
    pub(crate) t: Arc<Table>,
}

impl ShapeModel {
    /// Default grid: 4 M_net columns; at least 6 ln(rho_diff) columns, one more per 15.6 %
    /// of rho_diff beyond that (the fold moves fast with rho_diff); 33 fill nodes, 49 for such
    /// wide density ranges (Venus 52-62 km: 11 x 4 x 49; Nevada: 6 x 4 x 33).
    pub fn new(design: &ShapeDesign, range: &ShapeRange) -> Result<Self, ShapeError> {
        Self::with_grid(design, range, Self::default_grid(range))
    }

    /// The grid [n_rho_diff, n_m_net, n_fill] that [`ShapeModel::new`] uses for `range`.
    pub fn default_grid(range: &ShapeRange) -> [usize; 3] {
        let ratio = range.rho_diff[1] / range.rho_diff[0];
        let n_rho =
            if ratio.is_finite() && ratio > 1.0 { 1 + (ratio.ln() / 0.145).ceil() as usize } else { 1 };
        if n_rho > 6 {
            [n_rho.min(16), 4, 49]
        } else {
            [6, 4, 33]
        }
    }

    /// Builds the table with `grid` = [n_rho_diff, n_m_net, n_fill] nodes.
    pub fn with_grid(design: &ShapeDesign, range: &ShapeRange, grid: [usize; 3]) -> Result<Self, ShapeError> {
        let bvp = Bvp::new(design, BVP_STEPS)?;
        let coarse = Bvp::new(design, PATH_STEPS)?;
        for (name, r) in [("ShapeRange::rho_diff", range.rho_diff), ("ShapeRange::m_net", range.m_net)] {
            check_pos(name, r[0])?;
            check_pos(name, r[1])?;
            if r[1] < r[0] {
                return Err(ShapeError::InvalidInput {
                    name,
                    value: r[1],
                    reason: "upper bound below lower bound",
                });
            }
        }
        let ax = Axis::new(range.rho_diff[0].ln(), range.rho_diff[1].ln(), grid[0]);
        let ay = Axis::new(range.m_net[0], range.m_net[1], grid[1]);
        let v_max = bvp.v_max();
        let dl = 0.02 * bvp.geometry().length();
        let v_stop = range.v_min.unwrap_or(f64::NEG_INFINITY);
        if let Some(v) = range.v_min {
            if !(v.is_finite() && v > design.v_sp() && v < v_max) {
                return Err(ShapeError::InvalidInput {
                    name: "ShapeRange::v_min",
                    value: v,
                    reason: "must lie between V_SP and V_max",
                });
            }
        }
        // one path per load column, to the requested fill or the fold
        // the load columns are independent: paths, fold estimates and node solves run on
        // all cores (par_map), the envelope of the floors between them
        let ncol = ax.n * ay.n;
        let paths: Vec<(LoadGroups, PathResult)> = par_map(ncol, |c| {
            let g = groups(design, ax.node(c / ay.n).exp(), ay.node(c % ay.n));
            Ok((g, ended_on(&bvp, g, coarse.path(g, v_stop, dl)?)))
        })?;
        let mut v_fold_max = f64::NEG_INFINITY;
        for (c, (_, p)) in paths.iter().enumerate() {
            let v_end = p.points.last().map(|q| q.1).unwrap_or(v_max);
            if let Some(v) = range.v_min {
                if v_end >= v {
                    return Err(ShapeError::NoConvergence {
                        stage: "shape table",
                        detail: format!(
                            "no physical slack shape below V = {v_end} m3 (requested v_min = {v} m3) at rho_diff = {} kg/m3, M_net = {} kg",
                            ax.node(c / ay.n).exp(),
                            ay.node(c % ay.n)
                        ),
                    });
                }
            } else {
                v_fold_max = v_fold_max.max(v_end);
            }
        }
        // per load column: the requested v_min, or the fold plus a margin
        let v_lo_col: Vec<f64> = paths
            .iter()
            .map(|(_, p)| {
                let vf = p.points.last().map(|q| q.1).unwrap_or(v_max);
                range.v_min.unwrap_or(vf + FOLD_MARGIN * (v_max - vf))
            })
            .collect();
        // Lipschitz envelope of the floors over the load grid: where a column's family ends
        // at the shooting's conditioning limit far above the neighbours' folds (light loads
        // at high density), a step in the floor between adjacent columns would make the
        // fixed-tau interpolation across them mix very different fills. The floor may rise
        // by at most FLOOR_SLOPE V_max per column step (the folds themselves move by less);
        // raised floors are covered below by the necked regime and its bridge.
        let v_lo_col = if range.v_min.is_none() {
            floor_envelope(&v_lo_col, ay.n, FLOOR_SLOPE * v_max)
        } else {
            v_lo_col
        };
        let at = Axis::new(0.0, 1.0, grid[2].max(3));
        let full = bvp.full_solution().output;
        let cols: Vec<Column> = par_map(ncol, |ic| {
            let (g, p) = &paths[ic];
            let v_lo = v_lo_col[ic];
            let v_ref = fold_estimate(&bvp, *g, p, v_lo, v_max);
            let mut col = Column {
                low: None,
                v_ref,
                gap: [v_max; 2],
                data: Vec::with_capacity(at.n),
                nodes: 0,
                max_res: 0.0,
                bridged: 0,
            };
            // branch gap (V_s, V_c): its two ends are exact BVP solutions; nodes inside it
            // are their linear bridge in V (docs/model-shape.md "Branch gap")
            let bridge = match p.gap {
                Some([(uc, vc), (us, vs)]) => {
                    let (c, s) = (bvp.solve_at_sl(*g, uc)?, bvp.solve_at_sl(*g, us)?);
                    for e in [&c, &s] {
                        col.max_res = col.max_res.max(e.theta_err.abs()).max(e.r_err.abs());
                    }
                    col.gap = [vs, vc];
                    Some((pack(&s.output), vs, pack(&c.output), vc))
                }
                None => {
                    let vc = if p.v_c.is_finite() { p.v_c.min(v_max) } else { v_max };
                    col.gap = [vc, vc];
                    None
                }
            };
            // the Jacobian of each node's solve starts the next one's
            let mut jac: Option<crate::bvp::Jacobian> = None;
            for it in 0..at.n {
                let tau = at.node(it);
                if it == 0 {
                    col.data.push(pack(&full));
                    continue;
                }
                let v = fill_volume(tau, v_lo, v_ref, v_max);
                if let Some((ps, vs, pc, vc)) = bridge {
                    if v > vs && v < vc {
                        col.bridged += 1;
                        col.data.push(lerp_packed(&ps, &pc, (v - vs) / (vc - vs)));
                        continue;
                    }
                }
                let sol = match bvp.solve_on_path_warm(*g, v, p, &mut jac) {
                    Ok(sol) => sol,
                    Err(e) => {
                        jac = None;
                        let o = path_bridge(&bvp, *g, p, v).ok_or_else(|| at_column(e, *g, v))?;
                        col.bridged += 1;
                        col.data.push(o);
                        continue;
                    }
                };
                col.nodes += 1;
                col.max_res = col.max_res.max(sol.theta_err.abs()).max(sol.r_err.abs());
                col.data.push(pack(&sol.output));
            }
            // the necked family below the floor, at least LOW_BAND V_max under it
            let top = v_lo - LOW_BAND * v_max;
            let bottom = (NECKED_V_BOTTOM * v_max).max(1.02 * design.v_sp());
            // the paper's family reaches down to its fold v_f (kept for the transition
            // test in `low_fill`, docs/model-shape.md "Transition")
            let v_fold = (p.folded && p.points.len() >= 3).then_some(v_ref);
            col.low = coarse.necked_family(*g, Some(top), bottom, NECKED_STEP).and_then(|f| {
                let (v, data): (Vec<f64>, Vec<[f64; NV]>) =
                    f.iter().filter(|q| q.volume <= top).map(|q| (q.volume, pack_necked(q))).unzip();
                (v.len() >= 2).then_some(LowColumn { v, data, borrowed: false, v_fold })
            });
            Ok(col)
        })?;
        let mut stats = TableStats { v_fold_max, ..Default::default() };
        let mut data = Vec::with_capacity(ncol * at.n);
        let mut gap_col = Vec::with_capacity(ncol);
        let mut v_ref_col = Vec::with_capacity(ncol);
        // a column without a necked family (light loads at high density, where the bubble's
        // opening angle at the axis falls to zero before the zero-column fold) borrows the
        // nearest column's, flagged; without any family the former blend remains
        let own: Vec<usize> = (0..ncol).filter(|&c| cols[c].low.is_some()).collect();
        let low: Vec<LowColumn> = if own.is_empty() {
            Vec::new()
        } else {
            let dist = |a: usize, b: usize| (a / ay.n).abs_diff(b / ay.n) + (a % ay.n).abs_diff(b % ay.n);
            (0..ncol)
                .map(|c| match &cols[c].low {
                    Some(l) => l.clone(),
                    None => {
                        let near = own.iter().copied().min_by_key(|&k| (dist(c, k), k)).unwrap_or(c);
                        LowColumn {
                            borrowed: true,
                            ..cols[near].low.clone().expect("a column with a family")
                        }
                    }
                })
                .collect()
        };
        stats.necked_nodes = low.iter().map(|c| c.v.len()).sum();
        stats.necked_columns = cols.iter().filter(|c| c.low.is_some()).count();
        stats.transition_columns = cols
            .iter()
            .zip(&v_lo_col)
            .filter(|(c, &v_lo)| {
                c.low
                    .as_ref()
                    .is_some_and(|l| l.v_fold.is_some_and(|vf| is_transition(vf, l.v[0], v_lo, v_max)))
            })
            .count();
        for c in cols {
            stats.nodes += c.nodes;
            stats.bridged_nodes += c.bridged;
            stats.max_end_residual = stats.max_end_residual.max(c.max_res);
            data.extend(c.data);
            gap_col.push(c.gap);
            v_ref_col.push(c.v_ref);
        }
        let (gap_lo, gap_hi) = gap_col.iter().map(|g| (g[0], g[1])).unzip();
        let t = Table {
            bvp,
            range: range.clone(),
            ax,
            ay,
            at,
            v_lo: v_lo_col,
            v_ref: v_ref_col,
            gap_lo,
            gap_hi,
            data,
            low,
            full,
            stats,
        };
        Ok(Self { design: design.clone(), t: Arc::new(t) })
    }

    /// Inflated volume V_max = V_ZP,gas + V_SP at full inflation [m3].
    pub fn v_max(&self) -> f64 {
        self.t.bvp.v_max()
    }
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

    fn v_lo_at(&self, rho_diff: f64, m_net: f64) -> f64 {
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

    /// (rho_diff, M_net) of a load, checked against the table's range.
    fn load_coords(&self, load: &ShapeLoad) -> Result<(f64, f64), ShapeError> {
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
    pub fn design(&self) -> &ShapeDesign {
        &self.design
    }
    pub fn geometry(&self) -> &InflatedGeometry {
        self.t.bvp.geometry()
    }
    pub fn range(&self) -> &ShapeRange {
        &self.t.range
    }
    pub fn stats(&self) -> &TableStats {
        &self.t.stats
    }
    /// The direct solver behind the table.
    pub fn bvp(&self) -> &Bvp {
        &self.t.bvp
    }
    /// ZP film mass (inflated film area times areal density) [kg].
    pub fn m_zp_film(&self) -> f64 {
        self.t.bvp.design.areal_density_zp * self.geometry().area()
    }
    /// SP film mass 4 pi R_SP^2 times areal density [kg].
    pub fn m_sp_film(&self) -> f64 {
        self.t.bvp.design.m_sp_film()
    }
    /// The fully inflated shape.
    pub fn full_output(&self) -> ShapeOutput {
        self.t.full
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
    /// the fields it names are those of `eval` to the bit, the others NaN (and `bridged`
    /// false) above the table's floor; below it every field is computed.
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
            let floor = self.unpack(&self.interp_at(&lp, 1.0), v_lo);
            if self.t.low.is_empty() {
                return Ok(self.below_floor(&floor, load.v_total, v_lo));
            }
            return Ok(self.low_fill(&floor, rho_diff, m_net, load.v_total, v_lo));
        }
        let tau = fill_coord(load.v_total, v_lo, v_ref, v_max);
        Ok(match fields {
            ShapeFields::All => {
                let mut out = self.unpack(&self.interp_at(&lp, tau), load.v_total);
                out.bridged = self.in_gap(&lp, load.v_total);
                out
            }
            ShapeFields::Thermal => {
                let v = self.interp_fields(&lp, tau, THERMAL_FIELDS);
                let mut packed = [f64::NAN; NV];
                for (k, &i) in THERMAL_FIELDS.iter().enumerate() {
                    packed[i] = v[k];
                }
                self.unpack(&packed, load.v_total)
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
    fn below_floor(&self, floor: &ShapeOutput, v_total: f64, v_floor: f64) -> ShapeOutput {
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
            full: false,
            below_bvp: true,
            ..*floor
        }
    }

    /// Below the floor with a necked section: the necked family (interpolated linearly over
    /// the load columns at the same fraction u of each column's necked volume range, so that its
    /// top is one shape) below its top v_nt, and between v_nt and the floor a linear bridge
    /// in V_total from the floor shape to the necked top shape: the `transition` between
    /// the two where both exist across the band, else flagged `below_bvp` (neither the
    /// paper's BVP nor the necked regime has a shape there for this load,
    /// docs/model-shape.md "Necked regime", "Transition"). Below the necked family's lowest volume its last
    /// shape is held (flagged `below_bvp` too). Continuous in V_total and in the load.
    fn low_fill(
        &self,
        floor: &ShapeOutput,
        rho_diff: f64,
        m_net: f64,
        v_total: f64,
        v_lo: f64,
    ) -> ShapeOutput {
        let [bot, top] = self.necked_bounds(rho_diff, m_net, v_lo);
        if v_total >= top {
            let necked_top = self.unpack_necked(&self.necked_at(rho_diff, m_net, 0.0), top);
            let f = if v_lo > top { (v_lo - v_total) / (v_lo - top) } else { 1.0 };
            let mut o = mix(floor, &necked_top, f.clamp(0.0, 1.0));
            let snap = self.transition_at(rho_diff, m_net, top, v_lo);
            o.transition = snap;
            o.below_bvp = !snap;
            return o;
        }
        let u = if top > bot { (top - v_total) / (top - bot) } else { 1.0 };
        let mut o = self.unpack_necked(&self.necked_at(rho_diff, m_net, u.min(1.0)), v_total.max(bot));
        let mut borrowed = false;
        // (a weight of round-off size at a column node does not count)
        self.low_columns(rho_diff, m_net, |c, w| borrowed |= w > 1e-9 && self.t.low[c].borrowed);
        o.below_bvp = u > 1.0 || borrowed;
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

    /// Outputs of packed necked values ([`pack_necked`]) at V_total.
    fn unpack_necked(&self, v: &[f64; NV], v_total: f64) -> ShapeOutput {
        let d = &self.t.bvp.design;
        let r = d.r_sp;
        ShapeOutput {
            a_top: PI * v[I_RMAX] * v[I_RMAX],
            a_side: v[I_ASIDE],
            node_area: [d.a_sp(), 0.0, v[I_A3], v[I_A4]],
            node_film_mass: self.t.bvp.necked_film_masses(v[I_BETA], v[I_SW]),
            beta: PI,
            z_p: v[I_ZP],
            s_l: v[I_SL],
            s_widest: v[I_SW],
            r_max: v[I_RMAX],
            height: v[I_H],
            l_zp: ((v_total - d.v_sp()).max(0.0) * 6.0 / PI).cbrt(),
            l_sp: 2.0 * r,
            l_outer: 2.0 * v[I_RMAX],
            full: false,
            below_bvp: false,
            bridged: false,
            necked: true,
            transition: false,
        }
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

    /// Direct (slow, exact) solve of the same state, started from the table's unknowns:
    /// used to measure the table's error. Falls back to nothing: errors are returned.
    pub fn solve_direct(&self, load: &ShapeLoad) -> Result<ShapeSolution, ShapeError> {
        let g = LoadGroups::new(&self.design, load)?;
        self.t.bvp.solve_volume(g, load.v_total)
    }

    fn unpack(&self, v: &[f64; NV], v_total: f64) -> ShapeOutput {
        let d = &self.t.bvp.design;
        let r = d.r_sp;
        let beta = v[I_BETA];
        let a1 = 2.0 * PI * r * r * (1.0 - beta.cos());
        ShapeOutput {
            a_top: PI * v[I_RMAX] * v[I_RMAX],
            a_side: v[I_ASIDE],
            node_area: [a1, d.a_sp() - a1, v[I_A3], v[I_A4]],
            node_film_mass: self.t.bvp.film_masses(beta, a1, v[I_SW]),
            beta,
            z_p: v[I_ZP],
            s_l: v[I_SL],
            s_widest: v[I_SW],
            r_max: v[I_RMAX],
            height: v[I_H],
            l_zp: ((v_total - d.v_sp()).max(0.0) * 6.0 / PI).cbrt(),
            l_sp: 2.0 * r,
            l_outer: 2.0 * v[I_RMAX],
            full: false,
            below_bvp: false,
            bridged: false,
            necked: false,
            transition: false,
        }
    }
}

/// ZP gas convective length of the collapsed limit (V_total = V_SP) as a fraction of its
/// value at the floor (ShapeModel::below_floor).
const L_ZP_COLLAPSED: f64 = 0.1;

/// Margin of the default lowest fill above the fold, as a fraction of V_max - V_fold: the
/// volume Newton solve is singular at the fold itself.
const FOLD_MARGIN: f64 = 0.03;

/// Largest rise of the table's floor per load-column step, as a fraction of V_max (the
/// Venus folds move by up to ~0.085 V_max per default density column at low density).
const FLOOR_SLOPE: f64 = 0.1;

/// The smallest floor function above `floor` (index ix * ny + iy) that changes by at most
/// `slope` per column step (Manhattan distance in the grid).
fn floor_envelope(floor: &[f64], ny: usize, slope: f64) -> Vec<f64> {
    let at = |c: usize| ((c / ny) as f64, (c % ny) as f64);
    (0..floor.len())
        .map(|c| {
            let (x, y) = at(c);
            floor.iter().enumerate().fold(floor[c], |m, (k, &f)| {
                let (xk, yk) = at(k);
                m.max(f - slope * ((x - xk).abs() + (y - yk).abs()))
            })
        })
        .collect()
}

/// A column's path from the coarse shooting ([`PATH_STEPS`]) with its end on the table's
/// ([`BVP_STEPS`]), so that the floor and the fold estimate rest on the table's own shapes:
/// its last three points (the fold estimate fits them) are re-solved on the table's shooting
/// and take its unknowns and volumes. Near the family's end (its fold, the conditioning
/// limit or a slack base) the coarse path can reach a little beyond the table's shooting; a
/// last point that fails there, or stretches its film, is dropped.
fn ended_on(bvp: &Bvp, g: LoadGroups, mut p: PathResult) -> PathResult {
    let tol = 1e-9 * bvp.geometry().r_top();
    let mut kept = 0;
    while kept < 3 && kept < p.points.len() {
        let i = p.points.len() - 1 - kept;
        match bvp.solve_at_sl(g, p.points[i].0) {
            Ok(s) if s.overshoot <= tol => {
                p.points[i] = (s.unknowns, s.volume);
                kept += 1;
            }
            // past the table shooting's end (beyond its fold the film stretches): the fold
            // estimate refines the fold from the points before it
            _ if kept == 0 => {
                p.points.pop();
            }
            // an earlier point that fails on its own: keep its coarse values
            _ => kept += 1,
        }
    }
    p
}

/// Fold volume V_f of a load column: the minimum of V(s_l) along its slack family, for a
/// path that ended at its fold (V - V_f is quadratic in s_l there), found by successive
/// parabolas through the three best fixed-s_l solves; else a reference well below the lowest
/// fill (the coordinate is then smooth but not tuned to a fold).
fn fold_estimate(bvp: &Bvp, g: LoadGroups, p: &crate::bvp::PathResult, v_lo: f64, v_max: f64) -> f64 {
    let n = p.points.len();
    // (a floor raised by the envelope may lie far above the path's end)
    let far = (v_lo - (v_max - v_lo)).min(p.points.last().map_or(v_lo, |q| q.1));
    if !p.folded || n < 3 {
        return far;
    }
    let mut pts: [(crate::bvp::ShapeUnknowns, f64); 3] = [p.points[n - 3], p.points[n - 2], p.points[n - 1]];
    let mut vf = pts[2].1;
    for _ in 0..6 {
        pts.sort_by(|a, b| a.0.s_l.total_cmp(&b.0.s_l));
        let [(u0, y0), (u1, y1), (u2, y2)] = pts;
        let (x0, x1, x2) = (u0.s_l, u1.s_l, u2.s_l);
        let d12 = (y2 - y1) / (x2 - x1);
        let d01 = (y1 - y0) / (x1 - x0);
        let c = (d12 - d01) / (x2 - x0);
        if !c.is_finite() || c <= 0.0 {
            break;
        }
        // V(x) = y1 + d01 (x - x1) + c (x - x1)(x - x0): vertex
        let xs = 0.5 * (x0 + x1) - d01 / (2.0 * c);
        if !(xs > x0 - (x2 - x0) && xs < x2 + (x2 - x0)) {
            break;
        }
        // guess: linear in s_l between the two nearest points
        let (a, b) = if xs < x1 { (u0, u1) } else { (u1, u2) };
        let w = (xs - a.s_l) / (b.s_l - a.s_l);
        let guess = crate::bvp::ShapeUnknowns {
            beta: a.beta + w * (b.beta - a.beta),
            z_p: a.z_p + w * (b.z_p - a.z_p),
            s_l: xs,
        };
        let Ok(sol) = bvp.solve_at_sl(g, guess) else {
            break;
        };
        vf = vf.min(sol.volume);
        // keep the three lowest points
        let worst = (0..3).max_by(|&i, &j| pts[i].1.total_cmp(&pts[j].1)).unwrap_or(0);
        if sol.volume >= pts[worst].1 || (xs - x1).abs() < 1e-7 * bvp.geometry().length() {
            break;
        }
        pts[worst] = (sol.unknowns, sol.volume);
    }
    vf.clamp(far, p.points[n - 1].1)
}

/// Fill coordinate tau of a volume (module docs).
#[inline]
fn fill_coord(v: f64, v_lo: f64, v_ref: f64, v_max: f64) -> f64 {
    let w = ((v - v_ref) / (v_max - v_ref)).max(0.0);
    let w_lo = ((v_lo - v_ref) / (v_max - v_ref)).max(0.0);
    ((1.0 - w.sqrt()) / (1.0 - w_lo.sqrt())).max(0.0).sqrt().sqrt()
}

/// Inverse of [`fill_coord`].
fn fill_volume(tau: f64, v_lo: f64, v_ref: f64, v_max: f64) -> f64 {
    let w_lo = ((v_lo - v_ref) / (v_max - v_ref)).max(0.0);
    let sw = 1.0 - tau * tau * tau * tau * (1.0 - w_lo.sqrt());
    v_ref + (v_max - v_ref) * sw * sw
}

/// One load column of the table.
struct Column {
    low: Option<LowColumn>,
    v_ref: f64,
    gap: [f64; 2],
    data: Vec<[f64; NV]>,
    nodes: usize,
    max_res: f64,
    bridged: usize,
}

/// `f(0..n)` on all available cores (columns dealt round-robin: their costs differ), in
/// order; the first error in index order is returned.
fn par_map<T: Send>(
    n: usize,
    f: impl Fn(usize) -> Result<T, ShapeError> + Sync,
) -> Result<Vec<T>, ShapeError> {
    let threads = std::thread::available_parallelism().map_or(1, |k| k.get()).min(n).max(1);
    if threads == 1 {
        return (0..n).map(&f).collect();
    }
    let mut out: Vec<Option<Result<T, ShapeError>>> = (0..n).map(|_| None).collect();
    std::thread::scope(|sc| {
        let f = &f;
        let handles: Vec<_> = (0..threads)
            .map(|k| sc.spawn(move || (k..n).step_by(threads).map(|i| (i, f(i))).collect::<Vec<_>>()))
            .collect();
        for h in handles {
            for (i, r) in h.join().expect("shape table worker panicked") {
                out[i] = Some(r);
            }
        }
    });
    out.into_iter().map(|r| r.expect("every column computed")).collect()
}

/// A node whose solve fails although the column's path has shapes on both sides of it (at
/// the shooting's conditioning limit, light loads at high density: a solve between two
/// accepted path points can stall above the end-residual tolerance): the linear bridge in V
/// between the bracketing path points' shapes, each an exact solution (docs/model-shape.md,
/// "Conditioning limit"). None when no two neighbouring path points bracket `v`.
fn path_bridge(bvp: &Bvp, g: LoadGroups, p: &PathResult, v: f64) -> Option<[f64; NV]> {
    let full = bvp.full_solution();
    let pts: Vec<_> = std::iter::once((full.unknowns, full.volume)).chain(p.points.iter().copied()).collect();
    let i = pts.windows(2).position(|w| w[0].1 >= v && w[1].1 <= v && w[0].1 > w[1].1)?;
    let at = |k: usize| if k == 0 { Some(full) } else { bvp.solve_at_sl(g, pts[k].0).ok() };
    let (a, b) = (at(i)?, at(i + 1)?);
    Some(lerp_packed(&pack(&b.output), &pack(&a.output), (v - b.volume) / (a.volume - b.volume)))
}

/// a + f (b - a), value by value.
fn lerp_packed(a: &[f64; NV], b: &[f64; NV], f: f64) -> [f64; NV] {
    std::array::from_fn(|k| a[k] + f * (b[k] - a[k]))
}

/// Adds the table column (lambda, mu) and fill to a solver failure.
fn at_column(e: ShapeError, g: LoadGroups, v: f64) -> ShapeError {
    match e {
        ShapeError::NoConvergence { stage, detail } => ShapeError::NoConvergence {
            stage,
            detail: format!("{detail} (table node V = {v} m3, lambda = {} m, mu = {} m3)", g.lambda, g.mu),
        },
        e => e,
    }
}

fn groups(design: &ShapeDesign, rho_diff: f64, m_net: f64) -> LoadGroups {
    LoadGroups { lambda: design.areal_density_zp / rho_diff, mu: m_net / rho_diff }
}

fn pack(o: &ShapeOutput) -> [f64; NV] {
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

/// Smallest distance of the necked section's top below the table's floor, as a fraction of
/// V_max: the bridge between them keeps the low-fill outputs continuous.
const LOW_BAND: f64 = 0.01;
/// Widest band [V_max] between a column's necked top and its floor that counts as the
/// transition between the two families (a floor raised far above its fold by the floors'
/// Lipschitz envelope leaves a wide band whose bridge stands in for slack shapes the table
/// does not hold: flagged `below_bvp` instead).
const TRANSITION_WIDTH: f64 = 0.05;
/// How far [V_max] the interpolated fold must lie below the necked top for the band to be
/// the transition: three times the largest error of the interpolated fold against the
/// loads' own folds measured on the presets' design-range tables (1.6e-3 V_max, test
/// `the_transition_band_has_a_slack_shape_at_every_fill_and_a_necked_one_at_its_bottom` in
/// `src/model/tests/design_range.rs`).
const TRANSITION_FOLD_MARGIN: f64 = 0.005;
/// Whether the band from the necked top `v_nt` to the floor `v_lo` is the transition, given
/// the slack family's fold `v_fold` ([`ShapeModel::transition_at`]).
fn is_transition(v_fold: f64, v_nt: f64, v_lo: f64, v_max: f64) -> bool {
    v_fold <= v_nt - TRANSITION_FOLD_MARGIN * v_max && v_lo - v_nt <= TRANSITION_WIDTH * v_max
}

/// The necked section ends at this fraction of V_max (at least 1.02 V_SP), or where its
/// solves fail: the lowest design-range start is the Venus preset's at 0.25 V_max, and deeper
/// in the column family the bubble's bottom flattens (docs/model-shape.md "Necked regime").
const NECKED_V_BOTTOM: f64 = 0.15;
/// First path step of the necked family, a fraction of the meridian length.
const NECKED_STEP: f64 = 0.04;

/// Packed necked values: as [`pack`] with s_b (the bubble's bottom, material coordinate) in
/// the place of beta (= pi).
fn pack_necked(s: &crate::necked::NeckSolution) -> [f64; NV] {
    let mut v = pack(&s.output);
    v[I_BETA] = s.unknowns.s_b;
    v
}

/// (1 - f) a + f b for every real-valued output (flags: none set).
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
        full: false,
        below_bvp: false,
        bridged: false,
        necked: false,
        transition: false,
    }
}

#[cfg(test)]
mod dimension_tests {
    use super::*;

    /// Regression for fuzz/deserialize_state: a restored table whose axis says 300 nodes
    /// over 56 columns panicked (index out of bounds) in the first evaluation. The check
    /// names what does not fit; the table as built passes.
    #[test]
    fn inconsistent_dimensions_are_found() {
        let d = ShapeDesign::nevada();
        let range = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
        let m = (*ShapeModel::with_grid(&d, &range, [2, 2, 3]).expect("a small Nevada table").t).clone();
        assert_eq!(m.check_dimensions(), Ok(()));
        let mut bad = m.clone();
        bad.ax.n = 300;
        let e = bad.check_dimensions().unwrap_err();
        assert!(e.contains("v_lo") && e.contains("load columns"), "{e}");
        let mut bad = m.clone();
        bad.data.pop();
        assert!(bad.check_dimensions().unwrap_err().contains("nodes"));
        let mut bad = m.clone();
        bad.at.n = 0;
        assert!(bad.check_dimensions().unwrap_err().contains("fill"));
        let mut bad = m;
        bad.ay.hi = f64::NAN;
        assert!(bad.check_dimensions().unwrap_err().contains("M_net"));
    }
}
