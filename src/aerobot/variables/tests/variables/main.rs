//! The aerobot's variable table, its model description and presets, and the documentation
//! generated from it: one test binary, one module per area.

mod docs_defaults;
mod table;
