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
//!
//! Layout: `equations` (the free section's right-hand side, RK4 step and base buoyancy),
//! `shooting` (one shot from the base to s_l, its residuals and meridian), `solution` (the
//! solution types and the outputs of a converged iterate), `solve` (the fixed-s_l and volume
//! solves), `path` (the continuation along the slack family) and `newton` (the damped
//! Newton iteration and the end-residual tolerance).

mod equations;
mod newton;
mod path;
mod shooting;
mod solution;
mod solve;

pub use equations::f_buoy;
pub(crate) use equations::{curvature, land_on_max, rk4, state_at, theta, Y};
pub use newton::END_RESIDUAL_TOL;
pub(crate) use newton::{newton, Jacobian};
pub use path::PathResult;
pub(crate) use shooting::Widest;
pub(crate) use solution::{l_zp, Base, FreeSection};
pub use solution::{ShapeSolution, ShapeUnknowns};

use crate::design::ShapeDesign;
use crate::error::ShapeError;
use crate::inflated::InflatedGeometry;
use serde::{Deserialize, Serialize};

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
    pub(super) fn scale(&self) -> f64 {
        self.geom.r_top()
    }
}
