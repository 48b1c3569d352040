//! Errors of the shape model. Every variant names the quantity and the value that failed,
//! and the solver failures carry the state (load groups, fill, iterate) that caused them.

use std::fmt;

/// Why a shape could not be built or evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeError {
    /// A design or load value is not finite or outside its physical range.
    InvalidInput { name: &'static str, value: f64, reason: &'static str },
    /// The requested total volume is below the smallest fill the BVP has a shape for (the
    /// direct solver, `Bvp::solve_volume`). `ShapeModel::eval` does not return it: below the
    /// table's floor it continues with the necked regime (`Regime::Necked`) and its
    /// bridge (`StandIn::Bridge`), clamped below the necked family's range.
    BelowMinimumFill { v_total: f64, v_min: f64 },
    /// A load group at run time lies outside the range the table was built for.
    OutOfTableRange { name: &'static str, value: f64, min: f64, max: f64 },
    /// The film tension at the end of the base section (paper Eq. 8) is not positive:
    /// the SP and payload no longer hang in the ZP film.
    SlackBase { f_tension: f64, beta: f64, z_p: f64 },
    /// The direct solver (`Bvp::solve_volume`) was asked for a volume in the branch gap near
    /// full inflation (V_s, V_c) where Eqs. 6-8 have no zero-hoop-stress shape for this load
    /// (the free film would exceed its fabricated circumference). `ShapeModel::eval` does not
    /// return it: it bridges the gap (`StandIn::Gap`).
    BranchGap { v_total: f64, v_s: f64, v_c: f64 },
    /// A serialized shape table was rejected (format, key hash, checksum or range).
    BadTable { reason: String },
    /// The shooting/Newton iteration did not converge.
    NoConvergence { stage: &'static str, detail: String },
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShapeError::InvalidInput { name, value, reason } => {
                write!(f, "shape: invalid {name} = {value}: {reason}")
            }
            ShapeError::BelowMinimumFill { v_total, v_min } => write!(
                f,
                "shape: V_total = {v_total} m3 is below the smallest fill of the shape table \
                 ({v_min} m3); rebuild the ShapeModel with a lower ShapeRange::v_min"
            ),
            ShapeError::OutOfTableRange { name, value, min, max } => write!(
                f,
                "shape: {name} = {value} is outside the shape table range [{min}, {max}]; \
                 rebuild the ShapeModel with a wider ShapeRange"
            ),
            ShapeError::SlackBase { f_tension, beta, z_p } => write!(
                f,
                "shape: film tension at the base section end F_tension(s0) = {f_tension} \
                 (per g rho_diff, m3) is not positive at beta = {beta} rad, z_p = {z_p} m"
            ),
            ShapeError::BranchGap { v_total, v_s, v_c } => write!(
                f,
                "shape: V_total = {v_total} m3 lies in the branch gap ({v_s}, {v_c}) m3 where \
                 Eqs. 6-8 have no zero-hoop-stress shape for this load"
            ),
            ShapeError::BadTable { reason } => {
                write!(f, "shape: serialized table rejected: {reason}")
            }
            ShapeError::NoConvergence { stage, detail } => {
                write!(f, "shape: {stage} did not converge: {detail}")
            }
        }
    }
}

impl std::error::Error for ShapeError {}

/// Rejects NaN, infinities and values not above `min` (strict).
pub(crate) fn check_pos(name: &'static str, value: f64) -> Result<f64, ShapeError> {
    if !value.is_finite() {
        return Err(ShapeError::InvalidInput { name, value, reason: "not finite" });
    }
    if value <= 0.0 {
        return Err(ShapeError::InvalidInput { name, value, reason: "must be > 0" });
    }
    Ok(value)
}

/// Rejects NaN, infinities and negative values.
pub(crate) fn check_nonneg(name: &'static str, value: f64) -> Result<f64, ShapeError> {
    if !value.is_finite() {
        return Err(ShapeError::InvalidInput { name, value, reason: "not finite" });
    }
    if value < 0.0 {
        return Err(ShapeError::InvalidInput { name, value, reason: "must be >= 0" });
    }
    Ok(value)
}
