//! The fully inflated (as-fabricated) ZP geometry: a sphere-cone-sphere meridian
//! parameterised by arc length s from the bottom apex (paper Section II.A, Fig. 5b).
//!
//! Lower sphere of radius `r_b` centred on the axis at height r_b (so it passes through the
//! bottom apex), a cone of half-angle `alpha` tangent to it, and an upper sphere of radius
//! `r_t` tangent to the cone. The meridian angle theta is measured from the upward vertical
//! (dr/ds = sin theta, dz/ds = cos theta, as in paper Eq. 6): theta = pi/2 at the bottom
//! apex, alpha along the cone, -pi/2 at the top apex. Every cumulative integral (volume,
//! surface area, silhouette) below a given s is in closed form.

use crate::error::{check_pos, ShapeError};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// A point of a meridian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeridianPoint {
    /// Arc length from the bottom apex [m].
    pub s: f64,
    /// Radius from the axis [m].
    pub r: f64,
    /// Height above the bottom apex [m].
    pub z: f64,
    /// Meridian angle from the upward vertical [rad].
    pub theta: f64,
}

/// Sphere-cone-sphere meridian of the fully inflated ZP envelope.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "Meridian", into = "Meridian")]
pub struct InflatedGeometry {
    m: Meridian,
    /// Surface area below the lower tangent point, below the upper one and of the whole
    /// meridian [m2]: derived from the meridian (not stored), so that
    /// [`InflatedGeometry::area_below`], evaluated in every right-hand side through the film
    /// masses, does not recompute them.
    areas: [f64; 3],
    /// `alpha.sin_cos()`, derived likewise: the cone's zone areas and points read it.
    sin_cos_alpha: (f64, f64),
}

/// The meridian's defining lengths: the stored form of [`InflatedGeometry`] (tables and
/// saved states keep this layout; the derived areas are recomputed on reading).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Meridian {
    r_b: f64,
    r_t: f64,
    alpha: f64,
    /// Arc length of the lower sphere/cone tangent point.
    s1: f64,
    /// Arc length of the cone/upper sphere tangent point.
    s2: f64,
    /// Arc length of the upper sphere's equator (widest radius).
    s_eq: f64,
    /// Arc length of the top apex (total meridian length).
    s_top: f64,
    z1: f64,
    z2: f64,
    /// Height of the upper sphere's centre.
    z_ct: f64,
}

impl From<Meridian> for InflatedGeometry {
    fn from(m: Meridian) -> Self {
        let sin_cos_alpha = m.alpha.sin_cos();
        let mut out = Self { m, areas: [0.0; 3], sin_cos_alpha };
        // (as area_below computed them)
        let (_, ca) = sin_cos_alpha;
        let a1 = 2.0 * PI * m.r_b * m.z1;
        let a2 = a1 + PI * (m.r_b * ca + m.r_t * ca) * (m.s2 - m.s1);
        out.areas = [a1, a2, 0.0];
        out.areas[2] = out.area_below(m.s_top);
        out
    }
}

impl From<InflatedGeometry> for Meridian {
    fn from(g: InflatedGeometry) -> Self {
        g.m
    }
}

/// Antiderivative of 2 sqrt(R^2 - u^2) (silhouette of a sphere slice).
fn seg(r: f64, u: f64) -> f64 {
    let u = u.clamp(-r, r);
    u * (r * r - u * u).max(0.0).sqrt() + r * r * (u / r).asin()
}

impl InflatedGeometry {
    /// Lower sphere radius `r_bottom`, upper sphere radius `r_top` (>= r_bottom), cone
    /// half-angle `alpha` in (0, pi/2).
    pub fn new(r_bottom: f64, r_top: f64, alpha: f64) -> Result<Self, ShapeError> {
        check_pos("r_zp_bottom", r_bottom)?;
        check_pos("r_zp_top", r_top)?;
        check_pos("cone_half_angle", alpha)?;
        if alpha >= FRAC_PI_2 {
            return Err(ShapeError::InvalidInput {
                name: "cone_half_angle",
                value: alpha,
                reason: "must be below pi/2",
            });
        }
        if r_top < r_bottom {
            return Err(ShapeError::InvalidInput {
                name: "r_zp_top",
                value: r_top,
                reason: "must be >= r_zp_bottom (the cone widens upwards)",
            });
        }
        let (sa, ca) = alpha.sin_cos();
        let s1 = r_bottom * (FRAC_PI_2 - alpha);
        let cone = (r_top - r_bottom) * ca / sa;
        let s2 = s1 + cone;
        let s_eq = s2 + r_top * alpha;
        let s_top = s2 + r_top * (FRAC_PI_2 + alpha);
        let z1 = r_bottom * (1.0 - sa);
        let z2 = z1 + cone * ca;
        let z_ct = z2 + r_top * sa;
        Ok(Meridian { r_b: r_bottom, r_t: r_top, alpha, s1, s2, s_eq, s_top, z1, z2, z_ct }.into())
    }

    pub fn r_bottom(&self) -> f64 {
        self.m.r_b
    }
    pub fn r_top(&self) -> f64 {
        self.m.r_t
    }
    pub fn cone_half_angle(&self) -> f64 {
        self.m.alpha
    }
    /// Arc length of the lower tangent point (lower sphere to cone).
    pub fn s_lower_tangent(&self) -> f64 {
        self.m.s1
    }
    /// Arc length of the upper tangent point (cone to upper sphere).
    pub fn s_upper_tangent(&self) -> f64 {
        self.m.s2
    }
    /// Arc length of the widest radius (upper sphere's equator).
    pub fn s_widest(&self) -> f64 {
        self.m.s_eq
    }
    /// Total meridian length, bottom apex to top apex.
    pub fn length(&self) -> f64 {
        self.m.s_top
    }
    /// Height of the top apex above the bottom apex.
    pub fn height(&self) -> f64 {
        self.m.z_ct + self.m.r_t
    }

    /// The meridian point at arc length s (clamped to [0, length]).
    pub fn point(&self, s: f64) -> MeridianPoint {
        let s = s.clamp(0.0, self.m.s_top);
        let (r, z, theta) = if s <= self.m.s1 {
            let phi = s / self.m.r_b;
            (self.m.r_b * phi.sin(), self.m.r_b * (1.0 - phi.cos()), FRAC_PI_2 - phi)
        } else if s <= self.m.s2 {
            let d = s - self.m.s1;
            let (sa, ca) = self.sin_cos_alpha;
            (self.m.r_b * ca + d * sa, self.m.z1 + d * ca, self.m.alpha)
        } else {
            let psi = self.psi(s);
            (self.m.r_t * psi.sin(), self.m.z_ct - self.m.r_t * psi.cos(), FRAC_PI_2 - psi)
        };
        MeridianPoint { s, r, z, theta }
    }

    /// Meridional curvature dtheta/ds of the fabricated meridian at arc length s [1/m]:
    /// -1/r_b on the lower sphere, 0 on the cone, -1/r_t on the upper sphere.
    pub fn curvature(&self, s: f64) -> f64 {
        if s <= self.m.s1 {
            -1.0 / self.m.r_b
        } else if s <= self.m.s2 {
            0.0
        } else {
            -1.0 / self.m.r_t
        }
    }

    /// Polar angle on the upper sphere, from its bottom, at arc length s >= s2.
    fn psi(&self, s: f64) -> f64 {
        (s - self.m.s2) / self.m.r_t + (FRAC_PI_2 - self.m.alpha)
    }

    /// Enclosed volume below arc length s (between the meridian, the axis and the plane
    /// through the point at s) [m3].
    pub fn volume_below(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.m.s_top);
        let cap = |rr: f64, h: f64| PI * h * h * (3.0 * rr - h) / 3.0;
        if s <= self.m.s1 {
            return cap(self.m.r_b, self.point(s).z);
        }
        let v1 = cap(self.m.r_b, self.m.z1);
        let ca = self.sin_cos_alpha.1;
        let r1 = self.m.r_b * ca;
        if s <= self.m.s2 {
            let p = self.point(s);
            return v1 + PI * (p.z - self.m.z1) * (r1 * r1 + r1 * p.r + p.r * p.r) / 3.0;
        }
        let r2 = self.m.r_t * ca;
        let v2 = v1 + PI * (self.m.z2 - self.m.z1) * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0;
        let zone = |u: f64| PI * (self.m.r_t * self.m.r_t * u - u * u * u / 3.0);
        let u0 = self.m.z2 - self.m.z_ct;
        let u = self.point(s).z - self.m.z_ct;
        v2 + zone(u) - zone(u0)
    }

    /// Surface area of the meridian's surface of revolution below arc length s [m2]: a
    /// sphere zone 2 pi R dz on either sphere, a frustum on the cone.
    pub fn area_below(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.m.s_top);
        if s <= self.m.s1 {
            // the height of point(s) alone
            return 2.0 * PI * self.m.r_b * (self.m.r_b * (1.0 - (s / self.m.r_b).cos()));
        }
        let [a1, a2, _] = self.areas;
        if s <= self.m.s2 {
            let (sa, ca) = self.sin_cos_alpha;
            let r1 = self.m.r_b * ca;
            let d = s - self.m.s1;
            return a1 + PI * (2.0 * r1 + d * sa) * d;
        }
        a2 + 2.0 * PI * self.m.r_t * ((self.m.z_ct - self.m.r_t * self.psi(s).cos()) - self.m.z2)
    }

    /// Silhouette (side-projected) area below arc length s: integral of 2 r dz [m2].
    pub fn silhouette_below(&self, s: f64) -> f64 {
        let s = s.clamp(0.0, self.m.s_top);
        if s <= self.m.s1 {
            let z = self.point(s).z;
            return seg(self.m.r_b, z - self.m.r_b) - seg(self.m.r_b, -self.m.r_b);
        }
        let p1 = seg(self.m.r_b, self.m.z1 - self.m.r_b) - seg(self.m.r_b, -self.m.r_b);
        let ca = self.sin_cos_alpha.1;
        let r1 = self.m.r_b * ca;
        if s <= self.m.s2 {
            let p = self.point(s);
            return p1 + (p.z - self.m.z1) * (r1 + p.r);
        }
        let p2 = p1 + (self.m.z2 - self.m.z1) * (r1 + self.m.r_t * ca);
        let z = self.point(s).z;
        p2 + seg(self.m.r_t, z - self.m.z_ct) - seg(self.m.r_t, self.m.z2 - self.m.z_ct)
    }

    /// Enclosed volume of the inflated envelope [m3].
    pub fn volume(&self) -> f64 {
        self.volume_below(self.m.s_top)
    }
    /// Film surface area of the inflated envelope [m2].
    pub fn area(&self) -> f64 {
        self.areas[2]
    }
    /// Silhouette area seen from the side [m2].
    pub fn a_side(&self) -> f64 {
        self.silhouette_below(self.m.s_top)
    }
    /// Area projected from above: pi times the widest radius squared [m2].
    pub fn a_top(&self) -> f64 {
        PI * self.m.r_t * self.m.r_t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_geom() -> InflatedGeometry {
        InflatedGeometry::new(1.25, 2.5, 30f64.to_radians()).unwrap()
    }

    /// Midpoint-rule integrals of the parametric meridian, to check the closed forms.
    fn numeric(g: &InflatedGeometry, s_end: f64) -> (f64, f64, f64) {
        let n = 200_000;
        let h = s_end / n as f64;
        let (mut v, mut a, mut p) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let q = g.point((i as f64 + 0.5) * h);
            v += PI * q.r * q.r * q.theta.cos() * h;
            a += 2.0 * PI * q.r * h;
            p += 2.0 * q.r * q.theta.cos() * h;
        }
        (v, a, p)
    }

    #[test]
    fn default_geometry_matches_issue_numbers() {
        let g = default_geom();
        assert!((g.volume() - 72.61).abs() < 0.005, "V = {}", g.volume());
        assert!((g.a_top() - 19.63).abs() < 0.005, "A_top = {}", g.a_top());
        assert!((g.a_side() - 22.85).abs() < 0.005, "A_side = {}", g.a_side());
        assert!((g.height() - 6.25).abs() < 1e-12);
    }

    #[test]
    fn closed_forms_match_quadrature() {
        for g in [
            default_geom(),
            InflatedGeometry::new(1.6, 2.5, 25f64.to_radians()).unwrap(),
            InflatedGeometry::new(3.75, 6.25, 30f64.to_radians()).unwrap(),
        ] {
            for frac in [0.1, 0.3, 0.5, 0.7, 0.9, 1.0] {
                let s = frac * g.length();
                let (v, a, p) = numeric(&g, s);
                assert!((g.volume_below(s) - v).abs() < 1e-6 * g.volume(), "V({s})");
                assert!((g.area_below(s) - a).abs() < 1e-6 * g.area(), "A({s})");
                assert!((g.silhouette_below(s) - p).abs() < 1e-6 * g.a_side(), "S({s})");
            }
        }
    }

    #[test]
    fn meridian_is_continuous_and_tangent() {
        let g = default_geom();
        for s in [g.s_lower_tangent(), g.s_upper_tangent()] {
            let (a, b) = (g.point(s - 1e-9), g.point(s + 1e-9));
            assert!((a.r - b.r).abs() < 1e-8 && (a.z - b.z).abs() < 1e-8);
            assert!((a.theta - b.theta).abs() < 1e-8);
        }
        let top = g.point(g.length());
        assert!(top.r.abs() < 1e-12 && (top.theta + FRAC_PI_2).abs() < 1e-12);
        assert!((g.point(g.s_widest()).r - 2.5).abs() < 1e-12);
        // lower sphere = SP sphere when r_bottom = r_sp: the tangent point sits at beta = pi/2 - alpha
        assert!((g.s_lower_tangent() / 1.25 - (FRAC_PI_2 - 30f64.to_radians())).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_geometry() {
        assert!(InflatedGeometry::new(2.0, 1.0, 0.5).is_err());
        assert!(InflatedGeometry::new(1.0, 2.0, 1.6).is_err());
        assert!(InflatedGeometry::new(f64::NAN, 2.0, 0.5).is_err());
    }
}
