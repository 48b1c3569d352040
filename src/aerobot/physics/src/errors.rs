//! Why the model could not be built or evaluated: the errors the launch and the
//! right-hand side report (re-exported by `simulation`).

use std::fmt;

use crate::atmosphere::AtmosphereError;
use crate::shape::ShapeError;

/// Why the right-hand side could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum RhsError {
    Atmosphere(AtmosphereError),
    Shape(ShapeError),
    /// A helium mass reached zero (the pump emptied the ZP, say).
    MassNotPositive {
        name: &'static str,
        value: f64,
    },
    /// A temperature reached zero.
    TemperatureNotPositive {
        name: &'static str,
        value: f64,
    },
    /// An output came out infinite or NaN (found by fuzzing restored states: a state the
    /// integrator accepted gave F_drag_z = -inf).
    NotFinite {
        name: &'static str,
        value: f64,
    },
    /// The built-in environment could not be evaluated (its message names the value).
    Environment(String),
}

impl fmt::Display for RhsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RhsError::Atmosphere(e) => write!(f, "atmosphere: {e}"),
            RhsError::Shape(e) => write!(f, "{e}"),
            RhsError::MassNotPositive { name, value } => {
                write!(f, "{name} = {value} kg: the balloon ran out of helium")
            }
            RhsError::TemperatureNotPositive { name, value } => {
                write!(f, "{name} = {value} K is not positive")
            }
            RhsError::NotFinite { name, value } => {
                write!(f, "the output {name} = {value} is not finite")
            }
            RhsError::Environment(e) => write!(f, "built-in environment: {e}"),
        }
    }
}

impl std::error::Error for RhsError {}

/// `From` for each error an error wraps as a variant of the same name.
macro_rules! wraps {
    ($outer:ident: $($inner:ident => $variant:ident),+) => {
        $(impl From<$inner> for $outer {
            fn from(e: $inner) -> Self {
                $outer::$variant(e)
            }
        })+
    };
}

wraps!(RhsError: AtmosphereError => Atmosphere, ShapeError => Shape);

/// Why a simulation could not be built, or an input was rejected.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// A parameter is NaN, infinite or out of range.
    InvalidParameter {
        name: &'static str,
        value: f64,
        requirement: &'static str,
    },
    /// An input is NaN, infinite or out of range.
    InvalidInput {
        name: &'static str,
        value: f64,
        requirement: &'static str,
    },
    /// The envelope cannot hold the helium the requested free lift needs.
    FreeLiftTooLarge {
        free_lift0: f64,
        v_needed: f64,
        v_max: f64,
    },
    /// The SP alone already lifts more than the requested free lift.
    FreeLiftTooSmall {
        free_lift0: f64,
        lift_without_zp: f64,
    },
    Atmosphere(AtmosphereError),
    Shape(ShapeError),
    /// The initial state cannot be evaluated.
    Rhs(RhsError),
    /// The six-node thermal network has no steady state in the environment at the start
    /// (`thermal_init = equilibrium`); `environment` lists the inputs it was solved for.
    NoThermalEquilibrium {
        environment: String,
        residual: f64,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::InvalidParameter { name, value, requirement } => {
                write!(f, "invalid parameter {name} = {value}: {requirement}")
            }
            ModelError::InvalidInput { name, value, requirement } => {
                write!(f, "invalid input {name} = {value}: {requirement}")
            }
            ModelError::FreeLiftTooLarge { free_lift0, v_needed, v_max } => write!(
                f,
                "free_lift0 = {free_lift0} kg needs {v_needed:.3} m3 of envelope, the envelope \
                 holds only {v_max:.3} m3"
            ),
            ModelError::FreeLiftTooSmall { free_lift0, lift_without_zp } => write!(
                f,
                "free_lift0 = {free_lift0} kg is below the free lift with an empty ZP \
                 ({lift_without_zp:.4} kg): the ZP would need a negative helium mass"
            ),
            ModelError::Atmosphere(e) => write!(f, "atmosphere: {e}"),
            ModelError::Shape(e) => write!(f, "{e}"),
            ModelError::Rhs(e) => write!(f, "initial state: {e}"),
            ModelError::NoThermalEquilibrium { environment, residual } => write!(
                f,
                "thermal_init = equilibrium: the six nodes have no steady state in the environment \
                 at the start ({environment}); the largest node temperature rate stays at \
                 {residual:.3e} K/s (thermal_init = air starts every node at the air temperature)"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

wraps!(ModelError: AtmosphereError => Atmosphere, ShapeError => Shape, RhsError => Rhs);
