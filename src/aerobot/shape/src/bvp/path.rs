//! The continuation along a load's slack family from full inflation: its physical points,
//! the branch gap and the family's end (its fold or the shooting's conditioning limit).

use super::{Bvp, ShapeUnknowns, END_RESIDUAL_TOL};
use crate::design::LoadGroups;
use crate::error::ShapeError;

impl Bvp {
    /// Follows the slack family in s_l from full inflation (fixed-s_l solves, steps of at
    /// most `dl` in the free-section length, halved on failure) and returns its physical
    /// points (unknowns, volume) in order of decreasing volume.
    ///
    /// Physical means the free film nowhere exceeds its fabricated circumference
    /// (r(s) <= r_infl(s)). Past the cone/upper-sphere tangent point s2 the family first has
    /// an unphysical stretch (the free end is flatter than the upper sphere); the physical
    /// family resumes on the upper sphere and ends at the fold where V(s_l) is smallest
    /// (there the free curvature at s_l equals the sphere's). In the volume interval where
    /// both the cone branch (s_l <= s2) and the upper-sphere branch are physical, the cone
    /// branch is kept down to its end V_c = V(s_l = s2) and the sphere branch below it.
    /// For heavy loads at low density the sphere branch becomes physical only below V_c:
    /// its start V_s (where the stretch r - r_infl first vanishes, found by bisection in
    /// s_l) and the cone end are returned as `gap`; no zero-hoop-stress shape exists in
    /// (V_s, V_c). The march stops at the first physical point with V < v_stop.
    pub fn path(&self, g: LoadGroups, v_stop: f64, dl: f64) -> Result<PathResult, ShapeError> {
        let f = self.full;
        let s2 = self.geom.s_upper_tangent();
        let l_end = self.geom.length() - f.s_l;
        let l_s2 = s2 - f.s_l;
        let tol = 1e-9 * self.scale();
        let mut pts: Vec<(ShapeUnknowns, f64)> = Vec::new();
        let mut all: Vec<ShapeUnknowns> = Vec::new();
        // five halvings: the family ends at the fold or the conditioning limit by failing
        // there (each halving costs one failed solve); fold_estimate refines the fold
        let dl_min = dl / 32.0;
        let mut jac2 = None;
        let mut step = dl;
        let mut ell = 0.5 * dl.min(0.04 * self.scale());
        let mut v_c = f64::INFINITY;
        let mut on_sphere_physical = false;
        let mut cone_end: Option<(ShapeUnknowns, f64)> = None;
        let mut last_unphysical: Option<ShapeUnknowns> = None;
        let mut gap = None;
        loop {
            let guess = match all.len() {
                0 => {
                    let ca = self.geom.point(f.s_l + 1e-9).theta.cos();
                    if f.beta > 0.0 {
                        ShapeUnknowns { beta: f.beta, z_p: f.z_p + 0.5 * ell * ca, s_l: f.s_l + ell }
                    } else {
                        ShapeUnknowns { beta: 0.25 * ell / self.design.r_sp, z_p: 0.0, s_l: ell }
                    }
                }
                1 => {
                    // local law off full: beta - beta_full ~ l^2, z_p - z_full ~ l
                    let u = all[0];
                    let k = ell / (u.s_l - f.s_l);
                    ShapeUnknowns {
                        beta: f.beta + (u.beta - f.beta) * k * k,
                        z_p: f.z_p + (u.z_p - f.z_p) * k,
                        s_l: f.s_l + ell,
                    }
                }
                n => {
                    let (a, b) = (all[n - 2], all[n - 1]);
                    let w = (f.s_l + ell - b.s_l) / (b.s_l - a.s_l);
                    ShapeUnknowns {
                        beta: b.beta + w * (b.beta - a.beta),
                        z_p: b.z_p + w * (b.z_p - a.z_p),
                        s_l: f.s_l + ell,
                    }
                }
            };
            let solved = self.solve_at_sl_warm(g, guess, &mut jac2).and_then(|sol| {
                // a path point must meet the end conditions (it seeds the table's solves);
                // a looser one is the shooting's conditioning limit
                let res = sol.theta_err.abs().max(sol.r_err.abs() / self.scale());
                if res <= END_RESIDUAL_TOL {
                    Ok(sol)
                } else {
                    Err(ShapeError::NoConvergence {
                        stage: "shape BVP path",
                        detail: format!(
                            "end residual {res:e} above {END_RESIDUAL_TOL:e} at s_l = {}",
                            sol.unknowns.s_l
                        ),
                    })
                }
            });
            let sol = match solved {
                Ok(sol) => sol,
                Err(e) => {
                    let lp = all.last().map(|u| u.s_l - f.s_l).unwrap_or(0.0);
                    if step > dl_min {
                        step *= 0.5;
                        ell = lp + step.min(0.5 * (ell - lp).max(dl_min));
                        continue;
                    }
                    let conditioning =
                        matches!(e, ShapeError::NoConvergence { .. } | ShapeError::SlackBase { .. })
                            && !pts.is_empty();
                    if on_sphere_physical || conditioning {
                        // The shooting degenerates: approaching the fold, or (light loads at
                        // high density, on either branch) where the film wraps tightly round
                        // the SP and the shot's sensitivity to (beta, z_p) exceeds what
                        // round-off allows, or (no payload) where Newton's iterates reach a
                        // slack base. The family ends here; a fold only if V(s_l) has
                        // levelled off. Below it the table's low-fill regime takes over.
                        let folded = on_sphere_physical && levelled(&pts);
                        return Ok(PathResult { points: pts, folded, v_c, gap });
                    }
                    return Err(e);
                }
            };
            let here = ell;
            all.push(sol.unknowns);
            let physical = sol.overshoot <= tol;
            let on_cone = sol.unknowns.s_l <= s2 + 1e-12;
            if on_cone {
                if physical {
                    pts.push((sol.unknowns, sol.volume));
                    if (here - l_s2).abs() < 1e-12 {
                        v_c = sol.volume;
                        cone_end = Some((sol.unknowns, sol.volume));
                    }
                }
            } else if physical {
                if !on_sphere_physical {
                    if let Some(lo) = last_unphysical {
                        // start of the physical sphere branch between the last stretched
                        // point and this one
                        let start = self.branch_start(g, lo, sol.unknowns, tol)?;
                        if let (Some(ce), true) = (cone_end, start.1 < v_c) {
                            gap = Some([ce, start]);
                            pts.push(start);
                        }
                    }
                }
                on_sphere_physical = true;
                if sol.volume < v_c {
                    pts.push((sol.unknowns, sol.volume));
                }
            } else if on_sphere_physical {
                return Ok(PathResult { points: pts, folded: true, v_c, gap });
            } else {
                last_unphysical = Some(sol.unknowns);
            }
            if physical && sol.volume < v_stop && (on_cone || sol.volume < v_c) {
                return Ok(PathResult { points: pts, folded: false, v_c, gap });
            }
            step = (step * 2.0).min(dl);
            // land exactly on the tangent point s2, where the branches meet
            ell = if here < l_s2 - 1e-12 && here + step > l_s2 { l_s2 } else { here + step };
            if ell >= l_end {
                return Ok(PathResult { points: pts, folded: false, v_c, gap });
            }
        }
    }

    /// Bisection in s_l for the first physical point of the upper-sphere branch between a
    /// stretched solution `lo` and a physical one `hi` (fixed-s_l solves; the stretch
    /// max(r - r_infl) falls to zero there). Returns the physical end (unknowns, volume):
    /// an exact solution of the end conditions with a stretch <= `tol`.
    fn branch_start(
        &self,
        g: LoadGroups,
        mut lo: ShapeUnknowns,
        hi: ShapeUnknowns,
        tol: f64,
    ) -> Result<(ShapeUnknowns, f64), ShapeError> {
        let mut best = self.solve_at_sl(g, hi)?;
        let mut hi = hi;
        for _ in 0..60 {
            if hi.s_l - lo.s_l < 1e-6 * self.scale() {
                break;
            }
            let mid = ShapeUnknowns {
                beta: 0.5 * (lo.beta + hi.beta),
                z_p: 0.5 * (lo.z_p + hi.z_p),
                s_l: 0.5 * (lo.s_l + hi.s_l),
            };
            let sol = self.solve_at_sl(g, mid)?;
            if sol.overshoot <= tol {
                hi = sol.unknowns;
                best = sol;
            } else {
                lo = sol.unknowns;
            }
        }
        Ok((best.unknowns, best.volume))
    }

    /// Smallest volume of the physical slack family for this load (the fold of V(s_l)).
    pub fn fold_volume(&self, g: LoadGroups) -> Result<f64, ShapeError> {
        let p = self.path(g, f64::NEG_INFINITY, 0.02 * self.geom.length())?;
        Ok(p.points.last().map(|q| q.1).unwrap_or(self.v_max))
    }
}

/// True when the last slope dV/ds_l of a path is below 10 % of its steepest: the path
/// ended at (near) its fold, not at a conditioning limit with V still falling fast.
fn levelled(pts: &[(ShapeUnknowns, f64)]) -> bool {
    let slope =
        |a: &(ShapeUnknowns, f64), b: &(ShapeUnknowns, f64)| ((b.1 - a.1) / (b.0.s_l - a.0.s_l)).abs();
    let n = pts.len();
    if n < 3 {
        return true;
    }
    let steepest = pts.windows(2).map(|w| slope(&w[0], &w[1])).fold(0.0, f64::max);
    slope(&pts[n - 2], &pts[n - 1]) < 0.1 * steepest
}

/// The physical slack family of one load (see [`Bvp::path`]).
#[derive(Clone, Debug)]
pub struct PathResult {
    /// (unknowns, volume), volume decreasing.
    pub points: Vec<(ShapeUnknowns, f64)>,
    /// True when the march ended at the fold (smallest volume of the family).
    pub folded: bool,
    /// Volume at which the free section's end reaches the cone/upper-sphere tangent point.
    pub v_c: f64,
    /// Branch gap [cone end at s2 (V_c), upper-sphere branch start (V_s)], V_s < V_c, each
    /// (unknowns, volume): no zero-hoop-stress shape has a volume in (V_s, V_c). None when
    /// the branches overlap or meet.
    pub gap: Option<[(ShapeUnknowns, f64); 2]>,
}
