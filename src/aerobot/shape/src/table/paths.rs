//! A load column's path on the table's shooting: its end re-solved on the table's steps, the
//! fold estimate of the fill coordinate, and the bridge between path points for a node
//! whose solve fails.

use super::data::{lerp_packed, pack};
use super::NV;
use crate::bvp::{Bvp, PathResult};
use crate::design::LoadGroups;

/// A column's path from the coarse shooting ([`PATH_STEPS`]) with its end on the table's
/// ([`BVP_STEPS`]), so that the floor and the fold estimate rest on the table's own shapes:
/// its last three points (the fold estimate fits them) are re-solved on the table's shooting
/// and take its unknowns and volumes. Near the family's end (its fold, the conditioning
/// limit or a slack base) the coarse path can reach a little beyond the table's shooting; a
/// last point that fails there, or stretches its film, is dropped.
///
/// [`PATH_STEPS`]: super::PATH_STEPS
/// [`BVP_STEPS`]: super::BVP_STEPS
pub(super) fn ended_on(bvp: &Bvp, g: LoadGroups, mut p: PathResult) -> PathResult {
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
pub(super) fn fold_estimate(bvp: &Bvp, g: LoadGroups, p: &PathResult, v_lo: f64, v_max: f64) -> f64 {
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

/// A node whose solve fails although the column's path has shapes on both sides of it (at
/// the shooting's conditioning limit, light loads at high density: a solve between two
/// accepted path points can stall above the end-residual tolerance): the linear bridge in V
/// between the bracketing path points' shapes, each an exact solution (docs/model-shape.md,
/// "Conditioning limit"). None when no two neighbouring path points bracket `v`.
pub(super) fn path_bridge(bvp: &Bvp, g: LoadGroups, p: &PathResult, v: f64) -> Option<[f64; NV]> {
    let full = bvp.full_solution();
    let pts: Vec<_> = std::iter::once((full.unknowns, full.volume)).chain(p.points.iter().copied()).collect();
    let i = pts.windows(2).position(|w| w[0].1 >= v && w[1].1 <= v && w[0].1 > w[1].1)?;
    let at = |k: usize| if k == 0 { Some(full) } else { bvp.solve_at_sl(g, pts[k].0).ok() };
    let (a, b) = (at(i)?, at(i + 1)?);
    Some(lerp_packed(&pack(&b.output), &pack(&a.output), (v - b.volume) / (a.volume - b.volume)))
}
