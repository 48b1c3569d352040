//! # fmu-build
//!
//! Builds, describes and packages the FMUs of this repository. `cargo run --release -p
//! fmu-build` with no arguments builds the release cdylib and writes
//! `target/fmu/aerobot.fmu` (presets/nevada.toml) and `target/fmu/aerobot-venus.fmu`
//! (presets/venus.toml), and `target/fmu/environment.fmu` and `environment-venus.fmu`. See [`cli::USAGE`] for the options.
//!
//! - [`package`]: generic, reproducible FMU archives (any model description + libraries +
//!   resources);
//! - [`platform`]: the platforms each FMU carries (linux64 on a glibc 2.17 baseline, win64),
//!   their cross builds and the checks of each binary (ELF symbol versions, PE exports);
//! - [`docs`]: documentation/index.html (Markdown model docs + the variable table), with
//!   [`references`] (the docs' file names made page anchors) and [`coupling`] (the recipe);
//! - [`aerobot`]: the aerobot's presets, docs and contents;
//! - [`controller`]: the altitude-hold controller's FMU;
//! - [`ssp`]: SSP 1.0 systems of the FMUs (SystemStructure.ssd, FMUs inside);
//! - [`system`]: a design point's whole system (`--preset my.toml --out DIR`);
//! - [`environment`]: the environment FMUs (`environment.fmu`, `environment-venus.fmu`);
//! - [`bake`]: the preset's shape table, shipped in `resources/`;
//! - [`reference`]: the reference results each default FMU carries in `extra/` (FMI-LS-REF);
//! - [`cli`]: argument parsing and the build steps, so that `main.rs` stays thin.

pub mod aerobot;
pub mod bake;
pub mod cli;
pub mod connections;
pub mod controller;
pub mod coupling;
pub mod docs;
pub mod environment;
pub mod package;
pub mod platform;
pub mod reference;
pub mod references;
pub mod ssp;
pub mod system;
