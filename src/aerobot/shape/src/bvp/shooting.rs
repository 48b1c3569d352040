//! One shot of the free section from the base on the SP (the start of Eqs. 7-8) to s_l,
//! with its tracked widest radius, SP clearance and stretch; the enclosed volume, the
//! end-condition residuals and the whole meridian of a shape.

use super::equations::{fb_groups, land_on_max, rk4, theta, Y};
use super::{Bvp, ShapeUnknowns};
use crate::design::LoadGroups;
use crate::error::ShapeError;
use crate::inflated::MeridianPoint;
use std::f64::consts::{FRAC_PI_2, PI};

/// The widest point of a free section: its radius, arc length and the free film's area
/// from the section's start to it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Widest {
    pub(crate) r: f64,
    pub(crate) s: f64,
    pub(crate) area: f64,
}

impl Widest {
    /// Moves to the point (r, s, area) of the section when it is wider.
    pub(crate) fn widen(&mut self, r: f64, s: f64, area: f64) {
        if r > self.r {
            *self = Widest { r, s, area };
        }
    }
}

/// The free section's widest point, clearance and stretch.
#[derive(Clone, Copy, Debug)]
pub(super) struct Track {
    pub(super) widest: Widest,
    /// Minimum over the free section of (distance to the SP centre - R_SP).
    pub(super) clearance: f64,
    /// Maximum over the free section of r(s) - r_infl(s) (material circumference excess).
    pub(super) overshoot: f64,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Shot {
    pub(super) s0: f64,
    pub(super) end: Y,
    pub(super) ft: f64,
    pub(super) track: Option<Track>,
}

impl Bvp {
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
    pub(super) fn shoot(&self, g: LoadGroups, x: ShapeUnknowns, track: bool) -> Result<Shot, ShapeError> {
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
        let widest = Widest { r: y[2], s: s0, area: 0.0 };
        let mut tr = Track { widest, clearance: f64::INFINITY, overshoot: f64::NEG_INFINITY };
        for i in 0..n {
            let yn = rk4(&y, h, g.lambda, x.z_p);
            if track {
                if y[0] > 0.0 && yn[0] <= 0.0 && h > 0.0 {
                    let (hm, ym) = land_on_max(&y, yn, h, g.lambda, x.z_p);
                    tr.widest.widen(ym[2], s0 + i as f64 * h + hm, ym[5]);
                }
                let si = s0 + (i + 1) as f64 * h;
                tr.overshoot = tr.overshoot.max(yn[2] - self.geom.point(si).r);
                let dz = yn[3] - r_sp;
                tr.clearance = tr.clearance.min((yn[2] * yn[2] + dz * dz).sqrt() - r_sp);
            }
            y = yn;
        }
        if track {
            tr.widest.widen(y[2], x.s_l, y[5]);
        }
        Ok(Shot { s0, end: y, ft, track: track.then_some(tr) })
    }

    pub(super) fn volume_of(&self, x: ShapeUnknowns, shot: &Shot) -> f64 {
        let r = self.design.r_sp;
        let h = r * (1.0 - x.beta.cos());
        PI * h * h * (3.0 * r - h) / 3.0 + shot.end[4] + self.v_max - self.geom.volume_below(x.s_l)
    }

    /// Scaled residuals for a volume target (or None: end conditions only).
    pub(super) fn residual(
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
}
