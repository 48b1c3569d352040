//! The solution types and the outputs of a shape: the fully inflated shape, the film masses
//! per node and the assembly of a converged iterate.

use super::equations::{curvature, theta, Y};
use super::shooting::Widest;
use super::Bvp;
use crate::design::{LoadGroups, Regime, ShapeOutput, NODES};
use crate::error::ShapeError;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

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

/// A free section shot to s_l, where it joins the taut apex on the fabricated meridian: what
/// the outputs of the slack and the necked families share ([`Bvp::joined_output`]).
pub(crate) struct FreeSection<'a> {
    /// The shot's state at s_l.
    pub(crate) end: &'a Y,
    pub(crate) z_p: f64,
    pub(crate) s_l: f64,
    pub(crate) widest: Widest,
    /// Enclosed volume V_ZP,gas + V_SP [m3].
    pub(crate) volume: f64,
}

/// What lies below the free section, where the two families differ: beta, the silhouette
/// and widest radius below the free section, nodes 1 and 2, and the regime.
pub(crate) struct Base {
    pub(crate) beta: f64,
    pub(crate) a_side: f64,
    pub(crate) r_max: f64,
    pub(crate) node_area: [f64; 2],
    pub(crate) regime: Regime,
}

/// Convective length of the ZP gas: the diameter of the sphere of its volume [m].
pub(crate) fn l_zp(v_zp_gas: f64) -> f64 {
    (v_zp_gas.max(0.0) * 6.0 / PI).cbrt()
}

/// The unknowns and diagnostics in one line: beta [deg], z_p, the volume, the stretch, the
/// SP clearance, the end curvature and the tension.
impl std::fmt::Display for ShapeSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "beta {:.3} zp {:.4} V {:.4} over {:.2e} clear {:.3e} curv {:.4} ft {:.3}",
            self.unknowns.beta.to_degrees(),
            self.unknowns.z_p,
            self.volume,
            self.overshoot,
            self.sp_clearance,
            self.end_curvature,
            self.f_tension
        )
    }
}

impl Bvp {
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
            l_zp: l_zp(self.v_max - d.v_sp()),
            l_sp: 2.0 * r,
            l_outer: 2.0 * gm.r_top(),
            regime: Regime::Full,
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

    /// The outputs of a shape whose free section `f` joins the taut apex at its end above
    /// `base`; `film_masses` gives the node film masses for the node 3/4 border.
    pub(crate) fn joined_output(
        &self,
        f: FreeSection,
        base: Base,
        film_masses: impl FnOnce(f64) -> [f64; NODES],
    ) -> ShapeOutput {
        let gm = &self.geom;
        let (end, s_l) = (f.end, f.s_l);
        // widest radius of the film out of contact: free section or the apex's equator
        let s_eq = gm.s_widest();
        let (r_film, s_split, a3) = if s_l < s_eq && gm.r_top() >= f.widest.r {
            (gm.r_top(), s_eq, end[5] + gm.area_below(s_eq) - gm.area_below(s_l))
        } else {
            (f.widest.r, f.widest.s, f.widest.area)
        };
        let r_max = r_film.max(base.r_max);
        let a_free_apex = end[5] + gm.area() - gm.area_below(s_l);
        ShapeOutput {
            a_top: PI * r_max * r_max,
            a_side: base.a_side + end[6] + gm.a_side() - gm.silhouette_below(s_l),
            node_area: [base.node_area[0], base.node_area[1], a3, a_free_apex - a3],
            node_film_mass: film_masses(s_split),
            beta: base.beta,
            z_p: f.z_p,
            s_l,
            s_widest: s_split,
            r_max,
            height: end[3] + gm.height() - gm.point(s_l).z,
            l_zp: l_zp(f.volume - self.design.v_sp()),
            l_sp: 2.0 * self.design.r_sp,
            l_outer: 2.0 * r_max,
            regime: base.regime,
        }
    }

    /// Assembles the outputs of a converged iterate.
    pub(super) fn finish(&self, g: LoadGroups, x: ShapeUnknowns) -> Result<ShapeSolution, ShapeError> {
        let shot = self.shoot(g, x, true)?;
        let tr = shot.track.expect("tracked shot");
        let d = &self.design;
        let r = d.r_sp;
        if x.s_l < shot.s0 - 1e-12 * self.scale() {
            return Err(ShapeError::NoConvergence {
                stage: "shape BVP",
                detail: format!("free section has negative length: s0 = {}, s_l = {}", shot.s0, x.s_l),
            });
        }
        let p = self.geom.point(x.s_l);
        let volume = self.volume_of(x, &shot);
        let a1 = 2.0 * PI * r * r * (1.0 - x.beta.cos());
        let free = FreeSection { end: &shot.end, z_p: x.z_p, s_l: x.s_l, widest: tr.widest, volume };
        let base = Base {
            beta: x.beta,
            // the SP's segment below the contact's edge
            a_side: r * r * (x.beta - x.beta.sin() * x.beta.cos()),
            r_max: if x.beta >= FRAC_PI_2 { r } else { r * x.beta.sin() },
            node_area: [a1, d.a_sp() - a1],
            regime: Regime::Slack,
        };
        let out = self.joined_output(free, base, |s_split| self.film_masses(x.beta, a1, s_split));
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
}
