//! The shape model through its public API: one test binary, one module per area.

mod low_fill;
mod necked;
mod presets;
mod properties;
mod store;
mod wide_range;
