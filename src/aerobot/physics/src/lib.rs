//! # aerobot-physics
//!
//! The FLOATS thermo-mechanical model of JPL's variable-altitude Venus aerobot
//! (Izraelevitz et al., J. Aircraft 2025, Section III) as a plain Rust library:
//! no FFI, no FMI. The FMU in `src/aerobot` wraps it.
//!
//! Module map (paper equations in brackets):
//! - [`vars`]: parameters, inputs, outputs (the model half of the FMU contract)
//! - [`preset`]: the design-point preset format (TOML of [`Params`] and [`Inputs`])
//! - [`atmosphere`], [`gas`] (crate `planet`): US 1976 / VIRA / external atmospheres,
//!   planet constants, gas properties (Section III.C)
//! - [`shape`] (crate `aerobot-shape`): inflated sphere-cone-sphere geometry and the balloon-in-balloon shape BVP
//!   [Eqs. 6-8, appendix]
//! - [`integrator`] (crate `ode`): adaptive Dormand-Prince 5(4) with dense output
//! - [`transfer`]: pump and vent [Eqs. 3-5, 16-18]
//! - [`heat`]: solar, infrared and convective heat transfer [Eqs. 20-25]
//! - [`thermal`]: node temperature rates [Eqs. 12-15, 19]
//! - [`dynamics`]: buoyancy, drag, virtual mass, horizontal drift [Eqs. 1-2, 9-11]
//! - [`environment`]: the interface of a built-in environment evaluated in the
//!   right-hand side (implemented by crate `environment-physics`)
//! - [`simulation`]: the assembled state, initialization by free lift (thermal
//!   equilibrium or air temperature), stepping, outputs
//!
//! The model documentation (every equation, open choice and default) is `docs/model.md`.
//!
//! ```no_run
//! use aerobot_physics::simulation::Simulation;
//! use aerobot_physics::{Inputs, Params};
//!
//! let params = Params::default(); // the Nevada prototype, Flight 2 free lift
//! let mut inputs = Inputs::default();
//! let mut sim = Simulation::new(&params, &inputs, 0.0)?;
//! for k in 1..=3600 {
//!     inputs.vent_cmd = if k > 1800 { 1.0 } else { 0.0 };
//!     let report = sim.do_step(k as f64, &inputs)?; // mode switches, clamped inputs
//!     if report.zp_filled.is_some() {
//!         println!("{report}");
//!     }
//! }
//! println!("z = {:.1} m, T_ZP = {:.2} K", sim.outputs().z, sim.outputs().t_zp);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]

pub mod design_range;
pub mod dynamics;
pub mod environment;
pub mod errors;
pub(crate) mod free_lift;
pub mod heat;
pub mod preset;
pub mod simulation;
pub mod thermal;
pub mod transfer;
pub mod vars;

/// The shape model lives in its own crate (`src/aerobot/shape`).
pub use aerobot_shape as shape;
/// The integrator lives in its own crate (`src/ode`).
pub use ode as integrator;
/// The planets, gases and atmospheres the model shares with its environment (crate `planet`).
pub use planet::{atmosphere, gas};

pub use environment::{EnvironmentModel, Sample};
pub use planet::Site;
pub use vars::{
    EnvironmentSource, ExternalConvection, Inputs, ModelValues, Outputs, Params, Planet, ShapeRegime,
    ThermalInit,
};
