//! The table build: one path per load column to its fold or the requested fill, the floors
//! and their envelope, the node solves with the bridges of branch gaps and failed solves,
//! and the necked family below each floor (the load columns in parallel).

use super::axes::{fill_volume, Axis};
use super::data::{lerp_packed, pack, pack_necked, LowColumn, Table, TableStats};
use super::low_fill::is_transition;
use super::paths::{ended_on, fold_estimate, path_bridge};
use super::{ShapeModel, ShapeRange, BVP_STEPS, NV, PATH_STEPS};
use crate::bvp::{Bvp, PathResult};
use crate::design::{LoadGroups, ShapeDesign};
use crate::error::{check_pos, ShapeError};
use std::sync::Arc;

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
                let sol = match bvp.solve_on_path(*g, v, p, &mut jac) {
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
        // nearest column's (a stand-in); without any family the former blend remains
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
}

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

/// Smallest distance of the necked section's top below the table's floor, as a fraction of
/// V_max: the bridge between them keeps the low-fill outputs continuous.
const LOW_BAND: f64 = 0.01;

/// The necked section ends at this fraction of V_max (at least 1.02 V_SP), or where its
/// solves fail: the lowest design-range start is the Venus preset's at 0.25 V_max, and deeper
/// in the column family the bubble's bottom flattens (docs/model-shape.md "Necked regime").
const NECKED_V_BOTTOM: f64 = 0.15;
/// First path step of the necked family, a fraction of the meridian length.
const NECKED_STEP: f64 = 0.04;
