//! # planet
//!
//! What the aerobot model and its environment share, and nothing of either: the planets
//! ([`Planet`]), their atmospheric gases and helium ([`gas`]), the built-in atmospheres
//! ([`atmosphere`]: US 1976 and VIRA with their planet constants), the site an aerobot
//! flies at ([`Site`]: the ground, the air of the day, the wind) and the interface of an
//! environment evaluated at a time and a place ([`EnvironmentModel`], [`Sample`]).
//!
//! The aerobot's physics (crate `aerobot-physics`) and the environment's (crate
//! `environment-physics`) both build on it; neither depends on the other
//! (docs/architecture.md, "Layers"). Plain Rust, no FFI, no allocation.

#![forbid(unsafe_code)]

pub mod atmosphere;
pub mod environment;
pub mod gas;
pub mod site;

use serde::{Deserialize, Serialize};

pub use environment::{EnvironmentModel, Sample};
pub use site::Site;

/// Stefan-Boltzmann constant [W/(m2 K4)] (CODATA 2018, exact in the SI).
pub const SIGMA: f64 = 5.670_374_419e-8;

/// Which planet's built-in atmosphere and constants to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Planet {
    Earth = 1,
    Venus = 2,
}
