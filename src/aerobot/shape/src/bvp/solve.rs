//! The solves: (beta, z_p) at a fixed s_l with its continuation fallback, (beta, z_p, s_l)
//! for a volume target, and the volume solve on a load's path with its bracketing fallback.

use super::newton::{newton, Jacobian};
use super::{Bvp, PathResult, ShapeSolution, ShapeUnknowns};
use crate::design::LoadGroups;
use crate::error::ShapeError;

impl Bvp {
    /// Solves the end conditions (Eq. 7 start, Eq. 7b end) for (beta, z_p) at a given s_l.
    pub fn solve_at_sl(&self, g: LoadGroups, guess: ShapeUnknowns) -> Result<ShapeSolution, ShapeError> {
        self.solve_at_sl_warm(g, guess, &mut None)
    }

    /// [`Bvp::solve_at_sl`] starting from the Jacobian of a previous solve (updated).
    pub(crate) fn solve_at_sl_warm(
        &self,
        g: LoadGroups,
        guess: ShapeUnknowns,
        jac: &mut Option<Jacobian>,
    ) -> Result<ShapeSolution, ShapeError> {
        let l = self.scale();
        let s_l = guess.s_l;
        let x = newton::<2>(
            [guess.beta, guess.z_p / l],
            |u| {
                let f = self.residual(g, ShapeUnknowns { beta: u[0], z_p: u[1] * l, s_l }, None)?;
                Ok([f[0], f[1]])
            },
            "shape BVP (beta, z_p) at fixed s_l",
            jac,
        )?;
        self.finish(g, ShapeUnknowns { beta: x[0], z_p: x[1] * l, s_l })
    }

    /// [`Bvp::solve_at_sl`] at `guess.s_l`; if Newton fails from `guess`, continuation in
    /// s_l from each of the known solutions `anchors` (2, 4, 8, 16 sub-steps, each started
    /// from the linear extrapolation of the last two): near the wrap of the film around the
    /// SP at light loads the unknowns bend too fast in s_l for a straight-line guess.
    pub fn solve_at_sl_near(
        &self,
        g: LoadGroups,
        guess: ShapeUnknowns,
        anchors: [ShapeUnknowns; 2],
    ) -> Result<ShapeSolution, ShapeError> {
        let first = match self.solve_at_sl(g, guess) {
            Ok(sol) => return Ok(sol),
            Err(e) => e,
        };
        let mut order = anchors;
        if (anchors[1].s_l - guess.s_l).abs() < (anchors[0].s_l - guess.s_l).abs() {
            order.swap(0, 1);
        }
        for a in order {
            for n in [2usize, 4, 8, 16] {
                let (mut prev, mut cur) = (a, a);
                let mut ok = true;
                let mut last = None;
                for k in 1..=n {
                    let s_l = a.s_l + (guess.s_l - a.s_l) * k as f64 / n as f64;
                    let p = if k == 1 {
                        ShapeUnknowns { s_l, ..cur }
                    } else {
                        ShapeUnknowns { beta: 2.0 * cur.beta - prev.beta, z_p: 2.0 * cur.z_p - prev.z_p, s_l }
                    };
                    match self.solve_at_sl(g, p) {
                        Ok(sol) => {
                            prev = cur;
                            cur = sol.unknowns;
                            last = Some(sol);
                        }
                        Err(_) => {
                            ok = false;
                            break;
                        }
                    }
                }
                if let (true, Some(sol)) = (ok, last) {
                    return Ok(sol);
                }
            }
        }
        Err(first)
    }

    /// Solves the shape with enclosed volume `v_target` from an initial guess of the unknowns.
    pub fn solve_volume_from(
        &self,
        g: LoadGroups,
        v_target: f64,
        guess: ShapeUnknowns,
    ) -> Result<ShapeSolution, ShapeError> {
        self.solve_volume_warm(g, v_target, guess, &mut None)
    }

    /// [`Bvp::solve_volume_from`] starting from the Jacobian of a previous solve (updated).
    pub(crate) fn solve_volume_warm(
        &self,
        g: LoadGroups,
        v_target: f64,
        guess: ShapeUnknowns,
        jac: &mut Option<Jacobian>,
    ) -> Result<ShapeSolution, ShapeError> {
        let l = self.scale();
        let x = newton::<3>(
            [guess.beta, guess.z_p / l, guess.s_l / l],
            |u| self.residual(g, ShapeUnknowns { beta: u[0], z_p: u[1] * l, s_l: u[2] * l }, Some(v_target)),
            "shape BVP (beta, z_p, s_l) for the volume",
            jac,
        )
        .map_err(|e| match e {
            ShapeError::NoConvergence { stage, detail } => ShapeError::NoConvergence {
                stage,
                detail: format!(
                    "{detail}; V_target = {v_target} m3, lambda = {} m, mu = {} m3",
                    g.lambda, g.mu
                ),
            },
            e => e,
        })?;
        self.finish(g, ShapeUnknowns { beta: x[0], z_p: x[1] * l, s_l: x[2] * l })
    }

    /// Direct (cold) solve for the volume `v_total`: path from full inflation, then Newton
    /// on (beta, z_p, s_l) from the path's bracketing points.
    pub fn solve_volume(&self, g: LoadGroups, v_total: f64) -> Result<ShapeSolution, ShapeError> {
        if v_total >= self.v_max {
            return Ok(self.full_solution());
        }
        let p = self.path(g, v_total, 0.02 * self.geom.length())?;
        self.solve_on_path(g, v_total, &p, &mut None)
    }

    /// Newton on (beta, z_p, s_l) for `v_total`, started from the path (same branch); the
    /// first Newton from the Jacobian `jac` of a previous volume solve (the table's previous
    /// node of the column; `None`: a cold start), updated.
    pub(crate) fn solve_on_path(
        &self,
        g: LoadGroups,
        v_total: f64,
        p: &PathResult,
        jac: &mut Option<Jacobian>,
    ) -> Result<ShapeSolution, ShapeError> {
        if let Some([(_, v_c), (_, v_s)]) = p.gap {
            if v_total > v_s && v_total < v_c {
                return Err(ShapeError::BranchGap { v_total, v_s, v_c });
            }
        }
        let pts = &p.points;
        let i = pts.iter().position(|q| q.1 < v_total).ok_or(ShapeError::BelowMinimumFill {
            v_total,
            v_min: pts.last().map(|q| q.1).unwrap_or(self.v_max),
        })?;
        let (b, vb) = pts[i];
        let (a, va) = if i > 0 { pts[i - 1] } else { (self.full, self.v_max) };
        let s2 = self.geom.s_upper_tangent();
        let same = (a.s_l <= s2 + 1e-12) == (b.s_l <= s2 + 1e-12);
        let guess = if same {
            let w = (v_total - vb) / (va - vb);
            ShapeUnknowns {
                beta: b.beta + w * (a.beta - b.beta),
                z_p: b.z_p + w * (a.z_p - b.z_p),
                s_l: b.s_l + w * (a.s_l - b.s_l),
            }
        } else {
            b
        };
        // a path that stopped before s2 is all cone branch (v_c not reached)
        let want_cone = !p.v_c.is_finite() || v_total >= p.v_c;
        let ok = |sol: &ShapeSolution| {
            sol.overshoot <= 1e-8 * self.scale() && (sol.unknowns.s_l <= s2 + 1e-12) == want_cone
        };
        if let Ok(sol) = self.solve_volume_warm(g, v_total, guess, jac) {
            if ok(&sol) {
                return Ok(sol);
            }
        }
        // Newton left the bracket: regula falsi on s_l between the bracketing path points of
        // the right branch, each a fixed-s_l solve (V(s_l) is monotone there).
        let (a, va) = if same { (a, va) } else { (b, vb) };
        let (b, vb) = if same { (b, vb) } else { pts.get(i + 1).copied().unwrap_or((b, vb)) };
        // else any neighbouring path points of the wanted branch that bracket the volume
        // (near the cone/sphere switch the path's volumes need not be monotone in its order)
        let on_cone = |u: &ShapeUnknowns| u.s_l <= s2 + 1e-12;
        let ((a, va), (b, vb)) = if va >= v_total && vb <= v_total {
            ((a, va), (b, vb))
        } else {
            let full = [(self.full, self.v_max)];
            let all: Vec<_> = full.iter().chain(pts.iter()).copied().collect();
            all.windows(2)
                .find(|w| {
                    let (p, q) = (w[0], w[1]);
                    // the point at s2 ends the cone branch and starts a sphere branch that is
                    // physical from there on (no gap): it belongs to both
                    let of = |u: &ShapeUnknowns| {
                        on_cone(u) == want_cone || (u.s_l - s2).abs() <= 1e-12 * self.scale()
                    };
                    of(&p.0) && of(&q.0) && p.1 >= v_total && q.1 <= v_total
                })
                .map(|w| (w[0], w[1]))
                .unwrap_or(((a, va), (b, vb)))
        };
        if !(va >= v_total && vb <= v_total) {
            return Err(ShapeError::NoConvergence {
                stage: "shape BVP bracket",
                detail: format!(
                    "V = {v_total} m3 not bracketed by the path ({va}, {vb}); lambda = {}, mu = {}",
                    g.lambda, g.mu
                ),
            });
        }
        let (mut lo, mut flo, mut hi, mut fhi) = (a, va - v_total, b, vb - v_total);
        let mut last = None;
        for _ in 0..80 {
            let w = flo / (flo - fhi);
            let guess = ShapeUnknowns {
                beta: lo.beta + w * (hi.beta - lo.beta),
                z_p: lo.z_p + w * (hi.z_p - lo.z_p),
                s_l: lo.s_l + w * (hi.s_l - lo.s_l),
            };
            let sol = self.solve_at_sl_near(g, guess, [lo, hi])?;
            let fm = sol.volume - v_total;
            if fm.abs() < 1e-10 * self.v_max {
                // polish all three unknowns together from this bracketed point
                let fin = self.solve_volume_from(g, v_total, sol.unknowns)?;
                if ok(&fin) {
                    return Ok(fin);
                }
                last = Some(fin);
                break;
            }
            if fm > 0.0 {
                lo = sol.unknowns;
                flo = fm;
                fhi *= 0.5;
            } else {
                hi = sol.unknowns;
                fhi = fm;
                flo *= 0.5;
            }
        }
        Err(ShapeError::NoConvergence {
            stage: "shape BVP branch",
            detail: format!(
                "V = {v_total} m3: no physical shape on the expected branch (last s_l = {:?}, lambda = {}, mu = {})",
                last.map(|s| s.unknowns.s_l),
                g.lambda,
                g.mu
            ),
        })
    }
}
