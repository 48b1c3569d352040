//! Direct solution of the balloon-in-balloon shape boundary value problem (paper Eqs. 6-8
//! and the appendix) by shooting.
//!
//! Sign convention (one for Eq. 6 and the appendix): z is the height above the bottom
//! apex, z_p the height of the zero-pressure level, and the ZP gas overpressure on the film
//! is P_in - P_out = b (z - z_p), b = g rho_diff. Eq. 6 written with this p reads
//! dtheta/ds = -q r w sin(theta) - q r b (z - z_p), i.e. the paper's Eq. 6 offset is
//! z_p0(Eq. 6) = -z_p, while the appendix's P_diff,0 = g rho_diff (z_p - R_SP) uses z_p as is.
//!
//! g cancels: with the normalised tension T = F/(2 pi g rho_diff) [m3] (F = 2 pi r sigma_m
//! the meridional force) and qn = 1/T = g rho_diff q, Eq. 6 becomes
//!   theta' = -qn r (lambda sin theta + z - z_p),  qn' = -qn^2 lambda r cos theta,
//!   r' = sin theta,  z' = cos theta,
//! with lambda = w_ZP/rho_diff [m] (w_ZP the film's mass per area) and, from Eqs. 7-8,
//!   qn(s0) = 2 pi sin(beta) / Ft,  Ft = mu + lambda A_ZP(s0) - Fb,
//!   Fb = pi sin^2(beta) (z_p - R) R^2 + 2 pi/3 (1 - cos^3 beta) R^3   (appendix / (g rho_diff)),
//! mu = M_net/rho_diff. The volume, film area and silhouette of the free section are
//! integrated along as three more states. The free section is integrated with the classical
//! fourth-order Runge-Kutta method on a fixed number of steps; (beta, z_p) [and s_l for a
//! volume target] are found by a damped Newton iteration with a finite-difference Jacobian.

use crate::design::{LoadGroups, ShapeDesign, ShapeOutput, NODES};
use crate::error::ShapeError;
use crate::inflated::{InflatedGeometry, MeridianPoint};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// State along a free section: [sin theta, qn, r, z, volume, film area, silhouette, cos theta].
/// The unit tangent (sin theta, cos theta) is carried instead of theta, so that the
/// right-hand side needs no trigonometry: `sin_cos` was 60 % of a table build
/// (docs/performance.md, "Changed geometry"). Each RK4 step puts the tangent back on the
/// unit circle; sin theta keeps theta's sign in (-pi, pi), which the widest-radius search
/// uses.
pub(crate) const NY: usize = 8;
pub(crate) type Y = [f64; NY];
const COS: usize = 7;

/// The appendix's base buoyancy force F_buoy(s0) [N], with z_p the height of the
/// zero-pressure level above the bottom apex (P_diff,0 = g rho_diff (z_p - R_SP)).
pub fn f_buoy(beta: f64, z_p: f64, r_sp: f64, rho_diff: f64, g: f64) -> f64 {
    g * rho_diff * fb_groups(beta, z_p, r_sp)
}

/// F_buoy / (g rho_diff) [m3].
fn fb_groups(beta: f64, z_p: f64, r: f64) -> f64 {
    let (sb, cb) = beta.sin_cos();
    PI * sb * sb * (z_p - r) * r * r + 2.0 * PI / 3.0 * (1.0 - cb * cb * cb) * r * r * r
}

/// The state at a free section's start with angle theta (from the upward vertical).
pub(crate) fn state_at(theta: f64, q: f64, r: f64, z: f64) -> Y {
    let (st, ct) = theta.sin_cos();
    [st, q, r, z, 0.0, 0.0, 0.0, ct]
}

/// theta of a state [rad].
pub(crate) fn theta(y: &Y) -> f64 {
    y[0].atan2(y[COS])
}

/// Meridional curvature dtheta/ds of the free section (Eq. 6) [1/m].
#[inline(always)]
pub(crate) fn curvature(y: &Y, lam: f64, zp: f64) -> f64 {
    -y[1] * y[2] * (lam * y[0] + y[3] - zp)
}

#[inline(always)]
fn rhs(y: &Y, lam: f64, zp: f64) -> Y {
    let (st, ct) = (y[0], y[COS]);
    let (q, r) = (y[1], y[2]);
    let k = curvature(y, lam, zp);
    [ct * k, -q * q * lam * r * ct, st, ct, PI * r * r * ct, 2.0 * PI * r, 2.0 * r * ct, -st * k]
}

#[inline(always)]
pub(crate) fn rk4(y: &Y, h: f64, lam: f64, zp: f64) -> Y {
    let k1 = rhs(y, lam, zp);
    let mut t = [0.0; NY];
    for i in 0..NY {
        t[i] = y[i] + 0.5 * h * k1[i];
    }
    let k2 = rhs(&t, lam, zp);
    for i in 0..NY {
        t[i] = y[i] + 0.5 * h * k2[i];
    }
    let k3 = rhs(&t, lam, zp);
    for i in 0..NY {
        t[i] = y[i] + h * k3[i];
    }
    let k4 = rhs(&t, lam, zp);
    let mut o = [0.0; NY];
    for i in 0..NY {
        o[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    let n = (o[0] * o[0] + o[COS] * o[COS]).sqrt();
    o[0] /= n;
    o[COS] /= n;
    o
}

/// A local maximum of r inside the RK4 step from `y` (theta > 0) to `yn` (theta <= 0) of
/// length h: the sub-step hm and the state where theta = 0 (Illinois method).
pub(crate) fn land_on_max(y: &Y, yn: Y, h: f64, lam: f64, zp: f64) -> (f64, Y) {
    let (mut a, mut fa, mut b, mut fbv) = (0.0, y[0], h, yn[0]);
    let mut side = 0;
    let mut ym = yn;
    let mut hm = h;
    for _ in 0..60 {
        hm = (a * fbv - b * fa) / (fbv - fa);
        ym = rk4(y, hm, lam, zp);
        let fm = ym[0];
        if fm.abs() < 1e-15 || (b - a).abs() < 1e-15 * h.abs() {
            break;
        }
        if (fm > 0.0) == (fa > 0.0) {
            a = hm;
            fa = fm;
            if side == -1 {
                fbv *= 0.5;
            }
            side = -1;
        } else {
            b = hm;
            fbv = fm;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    (hm, ym)
}

/// The unknowns of one shape: (beta, z_p, s_l).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeUnknowns {
    pub beta: f64,
    pub z_p: f64,
    pub s_l: f64,
}

/// One converged shape with its diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSolution {
    pub output: ShapeOutput,
    pub unknowns: ShapeUnknowns,
    /// Enclosed volume V_ZP,gas + V_SP [m3].
    pub volume: f64,
    /// End-condition residuals theta(s_l) - theta_infl(s_l) [rad], r(s_l) - r_infl(s_l) [m].
    pub theta_err: f64,
    pub r_err: f64,
    /// Vertical film tension at s0 divided by g rho_diff [m3] (paper Eq. 8).
    pub f_tension: f64,
    /// Smallest clearance of the free section outside the SP sphere [m] (>= 0 when valid).
    pub sp_clearance: f64,
    /// Largest excess of the free section's radius over the fabricated radius at the same
    /// arc length, r(s) - r_infl(s) [m]: > 0 means the film would have to stretch.
    pub overshoot: f64,
    /// Curvature dtheta/ds of the free section at s_l [1/m].
    pub end_curvature: f64,
}

/// Maximum of r over the free section and where it is.
#[derive(Clone, Copy, Debug)]
struct Track {
    r_max: f64,
    s_max: f64,
    /// Free-section film area from s0 to s_max.
    a_at_max: f64,
    /// Minimum over the free section of (distance to the SP centre - R_SP).
    clearance: f64,
    /// Maximum over the free section of r(s) - r_infl(s) (material circumference excess).
    overshoot: f64,
}

#[derive(Clone, Copy, Debug)]
struct Shot {
    s0: f64,
    end: Y,
    ft: f64,
    track: Option<Track>,
}

/// Shape BVP solver for one design (no allocation per solve).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Bvp {
    pub(crate) design: ShapeDesign,
    pub(crate) geom: InflatedGeometry,
    /// RK4 steps over the free section.
    pub(crate) steps: usize,
    pub(crate) v_max: f64,
    /// Unknowns of the full-inflation limit of the slack family.
    pub(crate) full: ShapeUnknowns,
}

impl Bvp {
    pub fn new(design: &ShapeDesign, steps: usize) -> Result<Self, ShapeError> {
        let geom = design.validate()?;
        let r = design.r_sp;
        // Full inflation: with r_zp_bottom = r_sp the ZP's lower sphere is the SP sphere and
        // the contact ends at the inflated geometry's own tangent point (beta = pi/2 - alpha);
        // with a wider lower sphere the SP touches the inflated film only at the apex.
        let full = if (geom.r_bottom() - r).abs() <= 1e-12 * r {
            let s1 = geom.s_lower_tangent();
            ShapeUnknowns { beta: s1 / r, z_p: geom.point(s1).z, s_l: s1 }
        } else {
            ShapeUnknowns { beta: 0.0, z_p: 0.0, s_l: 0.0 }
        };
        Ok(Self { design: design.clone(), v_max: geom.volume(), geom, steps: steps.max(8), full })
    }

    pub fn geometry(&self) -> &InflatedGeometry {
        &self.geom
    }
    pub fn v_max(&self) -> f64 {
        self.v_max
    }
    fn scale(&self) -> f64 {
        self.geom.r_top()
    }

    pub(crate) fn start(&self, g: LoadGroups, beta: f64, zp: f64) -> Result<(f64, Y, f64), ShapeError> {
        let r = self.design.r_sp;
        let (sb, cb) = beta.sin_cos();
        let z0 = r * (1.0 - cb);
        // Eq. 8 divided by g rho_diff: ZP film on the contact is the SP cap, A_ZP(s0)=2 pi R z0.
        let ft = g.mu + g.lambda * 2.0 * PI * r * z0 - fb_groups(beta, zp, r);
        if !ft.is_finite() || ft <= 0.0 {
            return Err(ShapeError::SlackBase { f_tension: ft, beta, z_p: zp });
        }
        // theta = pi/2 - beta: sin theta = cos beta, cos theta = sin beta
        let y = [cb, 2.0 * PI * sb / ft, r * sb, z0, 0.0, 0.0, 0.0, sb];
        Ok((r * beta, y, ft))
    }

    /// Integrates the free section from s0 = R_SP beta to s_l.
    fn shoot(&self, g: LoadGroups, x: ShapeUnknowns, track: bool) -> Result<Shot, ShapeError> {
        if x.beta.is_nan() || x.beta <= 0.0 || x.beta >= PI || !x.z_p.is_finite() || !x.s_l.is_finite() {
            return Err(ShapeError::NoConvergence {
                stage: "shape shooting",
                detail: format!(
                    "iterate left the domain: beta = {}, z_p = {}, s_l = {}",
                    x.beta, x.z_p, x.s_l
                ),
            });
        }
        let (s0, mut y, ft) = self.start(g, x.beta, x.z_p)?;
        let n = self.steps;
        let h = (x.s_l - s0) / n as f64;
        let r_sp = self.design.r_sp;
        let mut tr = Track {
            r_max: y[2],
            s_max: s0,
            a_at_max: 0.0,
            clearance: f64::INFINITY,
            overshoot: f64::NEG_INFINITY,
        };
        for i in 0..n {
            let yn = rk4(&y, h, g.lambda, x.z_p);
            if track {
                if y[0] > 0.0 && yn[0] <= 0.0 && h > 0.0 {
                    let (hm, ym) = land_on_max(&y, yn, h, g.lambda, x.z_p);
                    if ym[2] > tr.r_max {
                        tr = Track { r_max: ym[2], s_max: s0 + i as f64 * h + hm, a_at_max: ym[5], ..tr };
                    }
                }
                let si = s0 + (i + 1) as f64 * h;
                tr.overshoot = tr.overshoot.max(yn[2] - self.geom.point(si).r);
                let dz = yn[3] - r_sp;
                tr.clearance = tr.clearance.min((yn[2] * yn[2] + dz * dz).sqrt() - r_sp);
            }
            y = yn;
        }
        if track && y[2] > tr.r_max {
            tr = Track { r_max: y[2], s_max: x.s_l, a_at_max: y[5], ..tr };
        }
        Ok(Shot { s0, end: y, ft, track: track.then_some(tr) })
    }

    fn volume_of(&self, x: ShapeUnknowns, shot: &Shot) -> f64 {
        let r = self.design.r_sp;
        let h = r * (1.0 - x.beta.cos());
        PI * h * h * (3.0 * r - h) / 3.0 + shot.end[4] + self.v_max - self.geom.volume_below(x.s_l)
    }

    /// Scaled residuals for a volume target (or None: end conditions only).
    fn residual(
        &self,
        g: LoadGroups,
        x: ShapeUnknowns,
        v_target: Option<f64>,
    ) -> Result<[f64; 3], ShapeError> {
        let shot = self.shoot(g, x, false)?;
        let p = self.geom.point(x.s_l);
        let l = self.scale();
        let f3 = match v_target {
            Some(v) => (self.volume_of(x, &shot) - v) / (l * l * l),
            None => 0.0,
        };
        Ok([theta(&shot.end) - p.theta, (shot.end[2] - p.r) / l, f3])
    }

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

    /// The fully inflated shape (no free section).
    pub fn full_solution(&self) -> ShapeSolution {
        let gm = &self.geom;
        let d = &self.design;
        let x = self.full;
        let r = d.r_sp;
        let a1 = 2.0 * PI * r * r * (1.0 - x.beta.cos());
        let s_eq = gm.s_widest();
        let a3 = gm.area_below(s_eq) - gm.area_below(x.s_l);
        let a4 = gm.area() - gm.area_below(s_eq);
        let out = ShapeOutput {
            a_top: gm.a_top(),
            a_side: gm.a_side(),
            node_area: [a1, d.a_sp() - a1, a3, a4],
            node_film_mass: self.film_masses(x.beta, a1, s_eq),
            beta: x.beta,
            z_p: x.z_p,
            s_l: x.s_l,
            s_widest: s_eq,
            r_max: gm.r_top(),
            height: gm.height(),
            l_zp: ((self.v_max - d.v_sp()) * 6.0 / PI).cbrt(),
            l_sp: 2.0 * r,
            l_outer: 2.0 * gm.r_top(),
            full: true,
            below_bvp: false,
            bridged: false,
            necked: false,
            transition: false,
        };
        ShapeSolution {
            output: out,
            unknowns: x,
            volume: self.v_max,
            theta_err: 0.0,
            r_err: 0.0,
            f_tension: f64::NAN,
            sp_clearance: 0.0,
            overshoot: 0.0,
            end_curvature: 0.0,
        }
    }

    pub(crate) fn film_masses(&self, beta: f64, a1: f64, s_split: f64) -> [f64; NODES] {
        let d = &self.design;
        let gm = &self.geom;
        let s0 = d.r_sp * beta;
        // the ZP material keeps its arc-length coordinate (inextensible meridians)
        let (m0, ms, mt) = (gm.area_below(s0), gm.area_below(s_split), gm.area());
        [
            d.areal_density_zp * m0 + d.areal_density_sp * a1,
            d.areal_density_sp * (d.a_sp() - a1),
            d.areal_density_zp * (ms - m0),
            d.areal_density_zp * (mt - ms),
        ]
    }

    /// Assembles the outputs of a converged iterate.
    fn finish(&self, g: LoadGroups, x: ShapeUnknowns) -> Result<ShapeSolution, ShapeError> {
        let shot = self.shoot(g, x, true)?;
        let tr = shot.track.expect("tracked shot");
        let gm = &self.geom;
        let d = &self.design;
        let r = d.r_sp;
        if x.s_l < shot.s0 - 1e-12 * self.scale() {
            return Err(ShapeError::NoConvergence {
                stage: "shape BVP",
                detail: format!("free section has negative length: s0 = {}, s_l = {}", shot.s0, x.s_l),
            });
        }
        let p = gm.point(x.s_l);
        let volume = self.volume_of(x, &shot);
        let seg = r * r * (x.beta - x.beta.sin() * x.beta.cos());
        let a_side = seg + shot.end[6] + gm.a_side() - gm.silhouette_below(x.s_l);
        // widest radius of the film out of contact: free section or the apex's equator
        let s_eq = gm.s_widest();
        let (r_film, s_split, a3) = if x.s_l < s_eq && gm.r_top() >= tr.r_max {
            (gm.r_top(), s_eq, shot.end[5] + gm.area_below(s_eq) - gm.area_below(x.s_l))
        } else {
            (tr.r_max, tr.s_max, tr.a_at_max)
        };
        let r_base = if x.beta >= FRAC_PI_2 { r } else { r * x.beta.sin() };
        let r_max = r_film.max(r_base);
        let a_free_apex = shot.end[5] + gm.area() - gm.area_below(x.s_l);
        let a1 = 2.0 * PI * r * r * (1.0 - x.beta.cos());
        let out = ShapeOutput {
            a_top: PI * r_max * r_max,
            a_side,
            node_area: [a1, d.a_sp() - a1, a3, a_free_apex - a3],
            node_film_mass: self.film_masses(x.beta, a1, s_split),
            beta: x.beta,
            z_p: x.z_p,
            s_l: x.s_l,
            s_widest: s_split,
            r_max,
            height: shot.end[3] + gm.height() - p.z,
            l_zp: ((volume - d.v_sp()).max(0.0) * 6.0 / PI).cbrt(),
            l_sp: 2.0 * r,
            l_outer: 2.0 * r_max,
            full: false,
            below_bvp: false,
            bridged: false,
            necked: false,
            transition: false,
        };
        Ok(ShapeSolution {
            output: out,
            unknowns: x,
            volume,
            theta_err: theta(&shot.end) - p.theta,
            r_err: shot.end[2] - p.r,
            f_tension: shot.ft,
            sp_clearance: tr.clearance,
            overshoot: tr.overshoot,
            end_curvature: curvature(&shot.end, g.lambda, x.z_p),
        })
    }

    /// The whole meridian of a shape (base on the SP, free section, shifted apex), about
    /// `n` points per section: for plots and independent checks (allocates).
    pub fn meridian(
        &self,
        g: LoadGroups,
        x: ShapeUnknowns,
        n: usize,
    ) -> Result<Vec<MeridianPoint>, ShapeError> {
        let n = n.max(2);
        let r = self.design.r_sp;
        let mut pts = Vec::with_capacity(3 * n + 1);
        for i in 0..n {
            let phi = x.beta * i as f64 / n as f64;
            pts.push(MeridianPoint {
                s: r * phi,
                r: r * phi.sin(),
                z: r * (1.0 - phi.cos()),
                theta: FRAC_PI_2 - phi,
            });
        }
        let (s0, mut y, _) = self.start(g, x.beta, x.z_p)?;
        let h = (x.s_l - s0) / self.steps as f64;
        let every = (self.steps / n).max(1);
        for i in 0..self.steps {
            if i % every == 0 {
                pts.push(MeridianPoint { s: s0 + i as f64 * h, r: y[2], z: y[3], theta: theta(&y) });
            }
            y = rk4(&y, h, g.lambda, x.z_p);
        }
        let dz = y[3] - self.geom.point(x.s_l).z;
        for i in 0..=n {
            let s = x.s_l + (self.geom.length() - x.s_l) * i as f64 / n as f64;
            let p = self.geom.point(s);
            pts.push(MeridianPoint { z: p.z + dz, ..p });
        }
        Ok(pts)
    }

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

    /// Direct (cold) solve for the volume `v_total`: path from full inflation, then Newton
    /// on (beta, z_p, s_l) from the path's bracketing points.
    pub fn solve_volume(&self, g: LoadGroups, v_total: f64) -> Result<ShapeSolution, ShapeError> {
        if v_total >= self.v_max {
            return Ok(self.full_solution());
        }
        let p = self.path(g, v_total, 0.02 * self.geom.length())?;
        self.solve_on_path(g, v_total, &p)
    }

    /// Newton on (beta, z_p, s_l) for `v_total`, started from the path (same branch).
    pub fn solve_on_path(
        &self,
        g: LoadGroups,
        v_total: f64,
        p: &PathResult,
    ) -> Result<ShapeSolution, ShapeError> {
        self.solve_on_path_warm(g, v_total, p, &mut None)
    }

    /// [`Bvp::solve_on_path`] whose first Newton starts from the Jacobian of a previous
    /// volume solve (the table's previous node of the column), updated.
    pub(crate) fn solve_on_path_warm(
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

/// Largest accepted end-condition residual of a shape, scaled to the geometry: the kink
/// theta(s_l) - theta_infl(s_l) [rad], the gap (r(s_l) - r_infl(s_l)) / R_ZP_top and, for a
/// volume target, (V - V_target) / R_ZP_top^3. Newton aims at 1e-13 and stops where the
/// residual no longer halves (the round-off floor of the shot, which grows with its
/// sensitivity to (beta, z_p): up to 2e-9 measured, Venus preset at 52 km); the iterate is
/// a solution when its residual is below this tolerance. A junction kink of 1e-8 rad and a
/// gap of 1e-8 R_ZP_top change the areas and the volume by about 1e-8 of their values:
/// margin 2e4 below the table's best interpolation error (2e-4 of A_top), 5 above the
/// largest round-off floor measured (docs/model-shape.md, "Convergence criteria").
pub const END_RESIDUAL_TOL: f64 = 1e-8;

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

/// Largest residual component; infinite when one is not finite (f64::max would drop a NaN
/// and read a failed shot as converged: found with a NaN volume accepted at a slack base).
fn norm<const N: usize>(f: &[f64; 3]) -> f64 {
    f[..N].iter().fold(0.0f64, |m, v| if v.is_finite() { m.max(v.abs()) } else { f64::INFINITY })
}

/// Step halvings of Newton's line search: a step cut to 1/1024 that still does not lower
/// the residual means the iterate is lost (a bad guess or the round-off floor), and the
/// caller (path continuation) retries with a shorter step. Failing fast matters: the path
/// ends at the fold or the conditioning limit by failing, once per halving of its step.
const LINE_SEARCH_HALVINGS: usize = 10;

/// Damped Newton iteration on N <= 3 unknowns: finite-difference Jacobian, updated by
/// Broyden's rank-one formula while that converges fast.
pub(crate) fn newton<const N: usize>(
    x: [f64; N],
    f: impl FnMut(&[f64; N]) -> Result<[f64; N], ShapeError>,
    stage: &'static str,
    warm: &mut Option<Jacobian>,
) -> Result<[f64; N], ShapeError> {
    let mut f = f;
    let was_warm = warm.is_some();
    let r = newton_inner(x, &mut f, stage, warm);
    if r.is_err() {
        *warm = None;
        if was_warm {
            // the handed-in Jacobian may have led out of the domain (a slack base, say):
            // start again from the guess with finite differences, as a cold solve does
            return newton_inner(x, &mut f, stage, warm);
        }
    }
    r
}

/// Jacobian of a solve, handed to the next solve of a continuation (path points, table
/// nodes of one column): the unknowns move little between them.
pub(crate) type Jacobian = [[f64; 3]; 3];

fn newton_inner<const N: usize>(
    mut x: [f64; N],
    mut f: impl FnMut(&[f64; N]) -> Result<[f64; N], ShapeError>,
    stage: &'static str,
    warm: &mut Option<Jacobian>,
) -> Result<[f64; N], ShapeError> {
    const TOL: f64 = 1e-13;
    let pad = |v: [f64; N]| {
        let mut o = [0.0; 3];
        o[..N].copy_from_slice(&v);
        o
    };
    let mut fx = pad(f(&x)?);
    // residual history: a residual that no longer halves within 3 iterations has reached
    // the round-off floor of the shot (ill-conditioned near the wrap of the film around the
    // SP): stop there instead of iterating on
    let mut hist = [f64::INFINITY; 3];
    // a Jacobian handed in from the previous solve replaces the first finite differences
    let mut jac = warm.unwrap_or([[0.0; 3]; 3]);
    let mut refresh = warm.is_none();
    for it in 0..50 {
        let n0 = norm::<N>(&fx);
        if n0 < TOL {
            *warm = Some(jac);
            return Ok(x);
        }
        if it >= 6 && n0 > 0.5 * hist[it % 3] {
            if n0 <= END_RESIDUAL_TOL {
                *warm = Some(jac);
                return Ok(x);
            }
            return Err(ShapeError::NoConvergence {
                stage,
                detail: format!("stalled at x = {x:?}, residual {n0:e}"),
            });
        }
        hist[it % 3] = n0;
        // forward differences far from the root, central ones close to it (where the
        // forward-difference error would stall the iteration near the fold); between
        // them Broyden's rank-one update, kept while it halves the residual at full step
        // (one shot per iteration instead of N + 1 or 2 N + 1)
        let central = n0 < 1e-8;
        let fresh = refresh;
        if refresh {
            for j in 0..N {
                let h = if central { 1e-5 } else { 1e-7 } * x[j].abs().max(1.0);
                let mut xp = x;
                xp[j] += h;
                let fp = pad(f(&xp)?);
                let (fm, den) = if central {
                    let mut xm = x;
                    xm[j] -= h;
                    (pad(f(&xm)?), 2.0 * h)
                } else {
                    (fx, h)
                };
                for i in 0..N {
                    jac[i][j] = (fp[i] - fm[i]) / den;
                }
            }
        }
        let dx = solve_lin::<N>(jac, fx).ok_or_else(|| ShapeError::NoConvergence {
            stage,
            detail: format!("singular Jacobian at x = {x:?}"),
        })?;
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..LINE_SEARCH_HALVINGS {
            let mut xn = x;
            for i in 0..N {
                xn[i] -= t * dx[i];
            }
            if let Ok(fnew) = f(&xn) {
                let fnew = pad(fnew);
                if norm::<N>(&fnew) < n0 || norm::<N>(&fnew) < TOL {
                    // Broyden: jac += (df - jac dx) dx^T / |dx|^2 with the step taken
                    let mut st = [0.0; 3];
                    let mut ss = 0.0;
                    for i in 0..N {
                        st[i] = xn[i] - x[i];
                        ss += st[i] * st[i];
                    }
                    if ss > 0.0 {
                        for i in 0..N {
                            let js: f64 = (0..N).map(|k| jac[i][k] * st[k]).sum();
                            let c = (fnew[i] - fx[i] - js) / ss;
                            for k in 0..N {
                                jac[i][k] += c * st[k];
                            }
                        }
                    }
                    refresh = t < 1.0 || norm::<N>(&fnew) > 0.5 * n0;
                    x = xn;
                    fx = fnew;
                    accepted = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !accepted {
            if !fresh {
                // a handed-in or updated Jacobian led nowhere: finite differences here
                refresh = true;
                continue;
            }
            // at round-off level a non-decreasing residual is convergence, not failure
            if n0 <= END_RESIDUAL_TOL {
                *warm = Some(jac);
                return Ok(x);
            }
            return Err(ShapeError::NoConvergence {
                stage,
                detail: format!("line search failed at x = {x:?}, residual {n0:e}"),
            });
        }
    }
    if norm::<N>(&fx) <= END_RESIDUAL_TOL {
        *warm = Some(jac);
        return Ok(x);
    }
    Err(ShapeError::NoConvergence { stage, detail: format!("50 iterations, x = {x:?}, residual {fx:?}") })
}

/// Gaussian elimination with partial pivoting (N <= 3).
fn solve_lin<const N: usize>(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; N]> {
    for c in 0..N {
        let p = (c..N).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for i in c + 1..N {
            let m = a[i][c] / a[c][c];
            let row_c = a[c];
            for (aik, ack) in a[i][c..N].iter_mut().zip(&row_c[c..N]) {
                *aik -= m * ack;
            }
            b[i] -= m * b[c];
        }
    }
    let mut x = [0.0; N];
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    Some(x)
}
