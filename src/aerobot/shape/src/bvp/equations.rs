//! The free section's equations (Eq. 6 in the normalised form of the [`crate::bvp`] docs):
//! the state, its right-hand side and RK4 step, the search of a radius maximum inside a
//! step, and the appendix's base buoyancy.

use std::f64::consts::PI;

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
pub(super) fn fb_groups(beta: f64, z_p: f64, r: f64) -> f64 {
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
