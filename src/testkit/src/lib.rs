//! Dev-only helpers shared by the workspace's tests, benches and examples.
//!
//! - [`preset`], [`preset_text`], [`preset_path`]: the repository's `presets/*.toml`, read at
//!   run time; each crate parses the text with its own types (testkit depends on no crate of
//!   the workspace, see its Cargo.toml).
//! - [`CountingAllocator`], [`allocations`], [`count_allocations`]: heap allocations of the
//!   calling thread, for the "no allocation in doStep" checks.

mod alloc;
mod presets;

pub use alloc::{allocations, assert_counting, count_allocations, CountingAllocator};
pub use presets::{preset, preset_path, preset_text, repo_root};
