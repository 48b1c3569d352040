//! The necked low-fill regime (docs/model-shape.md "Necked regime"): below the fill where
//! the paper's single-free-section shape exists, the ZP film wraps the SP completely, the
//! film above the SP is gathered into a collapsed column (the neck, no gas, no hoop
//! stress, length c >= 0) and the ZP gas forms a bubble at the top: a zero-hoop-stress free
//! section (paper Eq. 6) leaving the axis at the column's top, joined to the taut apex on
//! the fabricated meridian at s_l. This is the partially inflated natural-shape picture
//! of a zero-pressure balloon (gas bubble on top, slack film collapsed below it carrying
//! the load), with the SP and payload hanging at the column's lower end.
//!
//! Unknowns (theta_b, z_p, s_b, s_l): the bubble's opening angle at the axis (from the
//! upward vertical), the zero-pressure level (height above the bottom apex), the material
//! coordinate of the bubble's bottom (s_b = pi R_SP + c) and of the taut apex's edge.
//! Conditions: theta and r continuous at s_l (Eq. 7b, as in the paper's BVP), the enclosed
//! volume, and zero hoop stress at the taut apex's edge: the free section's curvature at
//! s_l equals the fabricated meridian's (the natural boundary condition that ends the
//! paper's family at its fold, docs/model-shape.md "The fold"). The column's tension is
//! the load below it (Eq. 8 with the SP wrapped, beta = pi: the SP displaces air):
//! Ft = mu - V_SP + lambda A_fab(s_b), with A_fab the fabricated film area below s_b (the
//! gathered film keeps its material), and at the axis qn = 2 pi cos(theta_b) / Ft.

use crate::bvp::{
    curvature, land_on_max, newton, rk4, state_at, theta, Base, Bvp, FreeSection, Jacobian, Widest, Y,
};
use crate::design::{LoadGroups, Regime, ShapeOutput, NODES};
use crate::error::ShapeError;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Unknowns of a necked shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NeckUnknowns {
    /// Angle of the bubble's film at the axis, from the upward vertical [rad], in (0, pi/2).
    pub theta_b: f64,
    /// Height of the zero-pressure level above the bottom apex [m].
    pub z_p: f64,
    /// Material arc length of the bubble's bottom: pi R_SP (the wrap) plus the column [m].
    pub s_b: f64,
    /// Material arc length of the taut apex's edge [m].
    pub s_l: f64,
}

impl NeckUnknowns {
    /// self + w (b - self), value by value: between the two for w in [0, 1]; w < 0
    /// extrapolates past self away from b (the march's next guess).
    fn toward(&self, b: &Self, w: f64) -> Self {
        let l = |x: f64, y: f64| x + w * (y - x);
        Self {
            theta_b: l(self.theta_b, b.theta_b),
            z_p: l(self.z_p, b.z_p),
            s_b: l(self.s_b, b.s_b),
            s_l: l(self.s_l, b.s_l),
        }
    }
}

/// A converged necked shape with its diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NeckSolution {
    pub output: ShapeOutput,
    pub unknowns: NeckUnknowns,
    /// Enclosed volume V_ZP,gas + V_SP [m3].
    pub volume: f64,
    /// Column length c = s_b - pi R_SP [m].
    pub column: f64,
    /// theta(s_l) - theta_infl(s_l) [rad], r(s_l) - r_infl(s_l) [m], free minus fabricated
    /// curvature at s_l [1/m].
    pub theta_err: f64,
    pub r_err: f64,
    pub curvature_err: f64,
    /// Column tension divided by g rho_diff [m3].
    pub f_tension: f64,
    /// Largest r(s) - r_infl(s) over the bubble's free section [m] (<= 0: no stretch).
    pub overshoot: f64,
    /// Smallest clearance of the bubble's free section above the wrapped SP [m].
    pub sp_clearance: f64,
}

struct NeckShot {
    end: Y,
    ft: f64,
    widest: Widest,
    overshoot: f64,
    clearance: f64,
}

impl Bvp {
    /// Material arc length of the film wrapped round the SP (bottom apex to the SP's top).
    pub fn s_wrap(&self) -> f64 {
        PI * self.design.r_sp
    }

    fn neck_shot(&self, g: LoadGroups, x: NeckUnknowns, track: bool) -> Result<NeckShot, ShapeError> {
        let r = self.design.r_sp;
        let sw = self.s_wrap();
        let ok = x.theta_b > 0.0
            && x.theta_b < FRAC_PI_2
            && x.z_p.is_finite()
            && x.s_b >= sw - 1e-12 * r
            && x.s_l > x.s_b
            && x.s_l < self.geom.length();
        if !ok {
            return Err(ShapeError::NoConvergence {
                stage: "necked shape shooting",
                detail: format!("iterate left the domain: {x:?}"),
            });
        }
        let c = (x.s_b - sw).max(0.0);
        let ft = g.mu - self.design.v_sp() + g.lambda * self.geom.area_below(x.s_b);
        if !ft.is_finite() || ft <= 0.0 {
            return Err(ShapeError::SlackBase { f_tension: ft, beta: PI, z_p: x.z_p });
        }
        let mut y: Y = state_at(x.theta_b, 2.0 * PI * x.theta_b.cos() / ft, 0.0, 2.0 * r + c);
        let n = self.steps;
        let h = (x.s_l - x.s_b) / n as f64;
        let mut widest = Widest { r: 0.0, s: x.s_b, area: 0.0 };
        let (mut overshoot, mut clearance) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..n {
            let yn = rk4(&y, h, g.lambda, x.z_p);
            if !track {
                y = yn;
                continue;
            }
            if y[0] > 0.0 && yn[0] <= 0.0 {
                // the bubble's widest radius inside the step
                let (hm, ym) = land_on_max(&y, yn, h, g.lambda, x.z_p);
                widest.widen(ym[2], x.s_b + i as f64 * h + hm, ym[5]);
            }
            y = yn;
            let si = x.s_b + (i + 1) as f64 * h;
            widest.widen(y[2], si, y[5]);
            overshoot = overshoot.max(y[2] - self.geom.point(si).r);
            let dz = y[3] - r;
            clearance = clearance.min((y[2] * y[2] + dz * dz).sqrt() - r);
        }
        Ok(NeckShot { end: y, ft, widest, overshoot, clearance })
    }

    fn neck_volume(&self, x: &NeckUnknowns, shot: &NeckShot) -> f64 {
        self.design.v_sp() + shot.end[4] + self.v_max - self.geom.volume_below(x.s_l)
    }

    /// Scaled residuals: kink, gap / R_ZP_top, curvature mismatch times R_ZP_top, and
    /// (with a target) (V - V_target) / R_ZP_top^3.
    fn neck_residual(&self, g: LoadGroups, x: NeckUnknowns, v: Option<f64>) -> Result<[f64; 4], ShapeError> {
        let shot = self.neck_shot(g, x, false)?;
        let p = self.geom.point(x.s_l);
        let l = self.geom.r_top();
        let curv = curvature(&shot.end, g.lambda, x.z_p) - self.geom.curvature(x.s_l);
        let fv = v.map_or(0.0, |v| (self.neck_volume(&x, &shot) - v) / (l * l * l));
        Ok([theta(&shot.end) - p.theta, (shot.end[2] - p.r) / l, curv * l, fv])
    }

    /// Solves the end conditions for (theta_b, z_p) at fixed (s_b, s_l).
    pub fn neck_at(&self, g: LoadGroups, guess: NeckUnknowns) -> Result<NeckSolution, ShapeError> {
        self.neck_newton::<2>(g, guess, &mut None)
    }

    /// Solves the necked shape with the bubble's bottom at material coordinate `guess.s_b`
    /// (column length s_b - pi R_SP): Newton on (theta_b, z_p, s_l) for the kink, the gap
    /// and the zero-hoop-stress edge condition. The volume is its result.
    pub fn neck_at_column(&self, g: LoadGroups, guess: NeckUnknowns) -> Result<NeckSolution, ShapeError> {
        self.neck_newton::<3>(g, guess, &mut None)
    }

    /// Newton on the first N of (theta_b, z_p, s_l) (scaled by R_ZP_top) for the first N
    /// residuals at fixed s_b (N = 2: at fixed s_l too, [`Bvp::neck_at`]; N = 3:
    /// [`Bvp::neck_at_column`]), starting from the Jacobian `jac` of the previous solve of
    /// a march (updated).
    fn neck_newton<const N: usize>(
        &self,
        g: LoadGroups,
        guess: NeckUnknowns,
        jac: &mut Option<Jacobian>,
    ) -> Result<NeckSolution, ShapeError> {
        let l = self.geom.r_top();
        let scaled = [guess.theta_b, guess.z_p / l, guess.s_l / l];
        let unknowns = |u: &[f64; N]| NeckUnknowns {
            theta_b: u[0],
            z_p: u[1] * l,
            s_b: guess.s_b,
            s_l: u.get(2).map_or(guess.s_l, |s| s * l),
        };
        let what = [
            "necked shape (theta_b, z_p) at fixed s_b, s_l",
            "necked shape (theta_b, z_p, s_l) at fixed s_b",
        ];
        let u = newton::<N>(
            std::array::from_fn(|k| scaled[k]),
            |u| {
                let f = self.neck_residual(g, unknowns(u), None)?;
                Ok(std::array::from_fn(|k| f[k]))
            },
            what[N - 2],
            jac,
        )?;
        self.neck_finish(g, unknowns(&u))
    }

    /// Film masses of the necked nodes: node 1 the whole SP film and the ZP material of the
    /// wrap and the column (bottom apex to s_b), node 2 none, nodes 3 and 4 the bubble's
    /// material below and above `s_split` (inextensible meridians).
    pub(crate) fn necked_film_masses(&self, s_b: f64, s_split: f64) -> [f64; NODES] {
        let d = &self.design;
        let gm = &self.geom;
        let (mb, ms, mt) = (gm.area_below(s_b), gm.area_below(s_split), gm.area());
        [
            d.areal_density_zp * mb + d.areal_density_sp * d.a_sp(),
            0.0,
            d.areal_density_zp * (ms - mb),
            d.areal_density_zp * (mt - ms),
        ]
    }

    /// Assembles the outputs of a converged necked iterate.
    pub(crate) fn neck_finish(&self, g: LoadGroups, x: NeckUnknowns) -> Result<NeckSolution, ShapeError> {
        let shot = self.neck_shot(g, x, true)?;
        let gm = &self.geom;
        let d = &self.design;
        let r = d.r_sp;
        let p = gm.point(x.s_l);
        let volume = self.neck_volume(&x, &shot);
        let c = (x.s_b - self.s_wrap()).max(0.0);
        let free = FreeSection { end: &shot.end, z_p: x.z_p, s_l: x.s_l, widest: shot.widest, volume };
        let base = Base {
            beta: PI,
            // the wrapped SP's disc (the column has no width)
            a_side: PI * r * r,
            r_max: r,
            node_area: [d.a_sp(), 0.0],
            regime: Regime::Necked,
        };
        let out = self.joined_output(free, base, |s_split| self.necked_film_masses(x.s_b, s_split));
        Ok(NeckSolution {
            output: out,
            unknowns: x,
            volume,
            column: c,
            theta_err: theta(&shot.end) - p.theta,
            r_err: shot.end[2] - p.r,
            curvature_err: curvature(&shot.end, g.lambda, x.z_p) - gm.curvature(x.s_l),
            f_tension: shot.ft,
            overshoot: shot.overshoot,
            sp_clearance: shot.clearance,
        })
    }
}

impl Bvp {
    /// The necked family of a load, in order of decreasing volume, from the first point at
    /// or above `v_top` (or where it stops being physical) down to the first point at or
    /// below `v_bottom` (or where the column's solves fail): first the column of zero length
    /// with the taut apex's edge moving up (s_l growing, positive edge hoop stress) to its
    /// fold, where the edge's hoop stress vanishes; then the column growing with that edge
    /// condition held. Path steps of at most 0.04 of the meridian length. `None` when no
    /// necked shape of this load is found.
    pub fn necked_path(&self, g: LoadGroups, v_top: f64, v_bottom: f64) -> Option<Vec<NeckSolution>> {
        self.necked_family(g, Some(v_top), v_bottom, 0.01)
    }

    /// The zero-column fold (see [`Bvp::necked_path`]) and the family below it, or, with
    /// `v_top`, also the zero-column shapes above it up to `v_top`. `ds`: first path step as
    /// a fraction of the meridian length (doubled after each success, at most 4 times).
    pub fn necked_family(
        &self,
        g: LoadGroups,
        v_top: Option<f64>,
        v_bottom: f64,
        ds: f64,
    ) -> Option<Vec<NeckSolution>> {
        let fold = self.necked_fold(g)?;
        let l = self.geom.length();
        let sw = self.s_wrap();
        let ds = ds * l;
        // phase A: s_l down from the fold (volume up), until v_top
        let mut up = vec![fold];
        let mut jac = None;
        let mut step = ds;
        let mut failed = false;
        while let Some(v_top) = v_top {
            if !(up.last().is_some_and(|s| s.volume < v_top) && step > ds / 4.0) {
                break;
            }
            let n = up.len();
            let b = up[n - 1].unknowns;
            let s_l = b.s_l - step;
            let guess = if n >= 2 {
                let a = up[n - 2].unknowns;
                NeckUnknowns { s_b: b.s_b, s_l, ..b.toward(&a, -(s_l - b.s_l) / (b.s_l - a.s_l)) }
            } else {
                NeckUnknowns { s_l, ..b }
            };
            match self.neck_newton::<2>(g, guess, &mut jac) {
                Ok(s) if self.neck_physical(&s) && s.volume > up[n - 1].volume && s_l > sw => {
                    up.push(s);
                    step = grown(step, &mut failed, ds);
                }
                _ => (step, failed) = (0.5 * step, true),
            }
        }
        // phase B: the column grows with the edge condition, until v_bottom
        let mut down = vec![fold];
        let mut jac = None;
        let mut step = ds;
        let mut failed = false;
        while down.last().is_some_and(|s| s.volume > v_bottom) && step > ds / 4.0 {
            let n = down.len();
            let b = down[n - 1].unknowns;
            let s_b = b.s_b + step;
            let guess = if n >= 2 {
                let a = down[n - 2].unknowns;
                NeckUnknowns { s_b, ..b.toward(&a, -(s_b - b.s_b) / (b.s_b - a.s_b)) }
            } else {
                NeckUnknowns { s_b, ..b }
            };
            match self.neck_newton::<3>(g, guess, &mut jac) {
                Ok(s) if self.neck_physical(&s) && s.volume < down[n - 1].volume => {
                    down.push(s);
                    step = grown(step, &mut failed, ds);
                }
                _ => (step, failed) = (0.5 * step, true),
            }
        }
        up.reverse();
        up.extend(down.into_iter().skip(1));
        Some(up)
    }

    /// The zero-column fold: the necked shape with no column whose apex edge has zero hoop
    /// stress (a scan in s_l for the sign change of the curvature mismatch, a few guesses
    /// each, then regula falsi in s_l).
    pub fn necked_fold(&self, g: LoadGroups) -> Option<NeckSolution> {
        let sw = self.s_wrap();
        let l = self.geom.length();
        let h = self.geom.height();
        // zero column length: a first shape (a few s_l, a few guesses each: the zero-column
        // fold lies at 0.85-0.97 of the free length in the presets), a march in s_l towards
        // the sign change of the edge's curvature mismatch, then regula falsi (Illinois) in s_l
        let guess_at = |s_l: f64| {
            [(1.1, -1.0), (1.1, 0.0), (1.4, -1.0), (0.8, 0.0), (1.4, 0.0), (0.8, -1.0), (1.4, -3.0)]
                .map(|(tb, zf)| NeckUnknowns { theta_b: tb, z_p: zf * h, s_b: sw, s_l })
        };
        let first = [0.8, 0.9, 0.7, 0.6].iter().find_map(|&f| {
            guess_at(sw + f * (l - sw))
                .into_iter()
                .filter_map(|x| self.neck_at(g, x).ok())
                .find(|s| self.neck_physical(s))
        })?;
        let up = first.curvature_err < 0.0;
        let mut scan = vec![first];
        let mut jac = None;
        let mut step = 0.04 * (l - sw);
        while scan.last().is_some_and(|p| (p.curvature_err < 0.0) == up) && step > 1e-4 * (l - sw) {
            let n = scan.len();
            let b = scan[n - 1].unknowns;
            let s_l = if up { b.s_l + step } else { b.s_l - step };
            let guess = if n >= 2 {
                let a = scan[n - 2].unknowns;
                NeckUnknowns { s_b: sw, s_l, ..b.toward(&a, -(s_l - b.s_l) / (b.s_l - a.s_l)) }
            } else {
                NeckUnknowns { s_l, ..b }
            };
            match self.neck_newton::<2>(g, guess, &mut jac) {
                Ok(sol) if self.neck_physical(&sol) && s_l < l && s_l > sw => scan.push(sol),
                _ => step *= 0.5,
            }
        }
        let n = scan.len();
        if n < 2 || (scan[n - 1].curvature_err < 0.0) == up {
            return None;
        }
        let (mut lo, mut hi) = if up { (scan[n - 2], scan[n - 1]) } else { (scan[n - 1], scan[n - 2]) };
        let (mut flo, mut fhi) = (lo.curvature_err, hi.curvature_err);
        let mut fold = hi;
        let mut side = 0;
        for _ in 0..60 {
            let w = flo / (flo - fhi);
            let guess = NeckUnknowns { s_b: sw, ..lo.unknowns.toward(&hi.unknowns, w) };
            let sol = self.neck_newton::<2>(g, guess, &mut jac).ok()?;
            fold = sol;
            if sol.curvature_err.abs() < 1e-10 / self.geom.r_top()
                || (hi.unknowns.s_l - lo.unknowns.s_l).abs() < 1e-12 * l
            {
                break;
            }
            if sol.curvature_err < 0.0 {
                lo = sol;
                flo = sol.curvature_err;
                if side == -1 {
                    fhi *= 0.5;
                }
                side = -1;
            } else {
                hi = sol;
                fhi = sol.curvature_err;
                if side == 1 {
                    flo *= 0.5;
                }
                side = 1;
            }
        }
        if !self.neck_physical(&fold) {
            return None;
        }
        Some(fold)
    }

    /// A necked shape is physical when its film is nowhere stretched beyond its fabricated
    /// circumference, the bubble clears the wrapped SP and the column is taut.
    fn neck_physical(&self, s: &NeckSolution) -> bool {
        let tol = 1e-8 * self.geom.r_top();
        s.overshoot <= tol && s.sp_clearance >= -tol && s.f_tension > 0.0
    }
}

/// A march's next step after a success: doubled up to 4 ds, except right after a failure,
/// when the step that succeeded is kept once (a failed solve costs several successful ones:
/// doubling straight back into the step that failed repeated the failure).
fn grown(step: f64, failed: &mut bool, ds: f64) -> f64 {
    if std::mem::take(failed) {
        step
    } else {
        (2.0 * step).min(4.0 * ds)
    }
}
