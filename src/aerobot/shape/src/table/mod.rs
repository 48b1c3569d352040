//! The run-time shape model: a table of direct BVP solutions over the flight's range of
//! loads and fills, built at initialisation from the current design (no offline step),
//! interpolated by C1 tensor-product cubic Hermite (Catmull-Rom) splines.
//!
//! Axes: x = ln(rho_diff), y = M_net (the net base mass, design::ShapeDesign::m_net), and
//! the fill tau = ((1 - sqrt(w))/(1 - sqrt(w_lo)))^(1/4) in [0, 1], w = (V - V_f)/(V_max - V_f)
//! with V_f the fold volume of the load column (the smallest volume of its slack family) and
//! w_lo the same of the table's lowest volume. Both ends of the fill range are singular in V:
//! at full inflation the areas move like the square of the free section's length and
//! V_max - V like its fourth power (1 - sqrt(w) ~ (1 - w)/2, hence the fourth root), and at
//! the fold V - V_f grows like the square of the distance in s_l (the unknowns go like
//! sqrt(V - V_f) = sqrt(w) ~ 1 - tau^4). With this coordinate the outputs are smooth in tau at
//! both ends. tau = 0 is the exact inflated geometry for every load.
//!
//! Layout: `axes` (the range, the node axes and their spline weights, the fill coordinate),
//! `data` (the tabulated values, the build statistics and the packing of outputs), `build`
//! (the table build over the load columns), `paths` (a column's path on the table's
//! shooting, its fold estimate and bridges), `eval` (the interpolant above the floor) and
//! `low_fill` (the necked regime and the bridges below it).

mod axes;
mod build;
mod data;
mod eval;
mod low_fill;
mod paths;

pub use axes::ShapeRange;
pub(crate) use data::Table;
pub use data::TableStats;
pub use eval::ShapeFields;

use crate::bvp::{Bvp, ShapeSolution};
use crate::design::{LoadGroups, ShapeDesign, ShapeLoad, ShapeOutput};
use crate::error::ShapeError;
use crate::inflated::InflatedGeometry;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Tabulated values per node.
const NV: usize = 9;
const I_BETA: usize = 0;
const I_ZP: usize = 1;
const I_SL: usize = 2;
const I_RMAX: usize = 3;
const I_ASIDE: usize = 4;
const I_A3: usize = 5;
const I_A4: usize = 6;
const I_SW: usize = 7;
const I_H: usize = 8;

/// RK4 steps over the free section in every solve. Against 1600 steps, 64 steps err by at
/// most 7.5e-5 m2 in A_top, 2.2e-5 m2 in A_side, 1.0e-4 m2 in a node area and 8.0e-7 rad in
/// beta over the Nevada and Venus load corners (docs/model-shape.md, "Method"): 50 times
/// below the table's interpolation error at its best, at a third of the former 200 steps'
/// cost (the error goes like the step to the fourth power).
pub const BVP_STEPS: usize = 64;

/// RK4 steps of the shots along each load column's path (the continuation from full
/// inflation to the family's end). The path's shapes only seed the node solves, which are
/// made on [`BVP_STEPS`], and locate the family's end and branches, which the fold estimate,
/// the gap ends and the nodes refine on [`BVP_STEPS`]; at 32 steps its shapes err by about 16
/// times the 64-step error (docs/model-shape.md, "Method"), and the path costs half (a
/// quarter of the Venus table build; the table's errors against direct solves are
/// unchanged, docs/performance.md "Changed geometry").
const PATH_STEPS: usize = BVP_STEPS / 2;

/// The shape model: built once at initialisation (or taken from the process-wide cache,
/// [`ShapeModel::shared`], or from a serialized table, [`ShapeModel::from_bytes`]),
/// evaluated in the ODE right-hand side. The table is shared (`Arc`); the design's payload
/// and fittings enter only through M_net, so models of one geometry with different payloads
/// share one table. Serialized (the FMU state) with its table; a deserialized model owns a
/// fresh copy.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShapeModel {
    pub(crate) design: ShapeDesign,
    pub(crate) t: Arc<Table>,
}

impl ShapeModel {
    /// Inflated volume V_max = V_ZP,gas + V_SP at full inflation [m3].
    pub fn v_max(&self) -> f64 {
        self.t.bvp.v_max()
    }
    pub fn design(&self) -> &ShapeDesign {
        &self.design
    }
    pub fn geometry(&self) -> &InflatedGeometry {
        self.t.bvp.geometry()
    }
    pub fn range(&self) -> &ShapeRange {
        &self.t.range
    }
    pub fn stats(&self) -> &TableStats {
        &self.t.stats
    }
    /// The direct solver behind the table.
    pub fn bvp(&self) -> &Bvp {
        &self.t.bvp
    }
    /// ZP film mass (inflated film area times areal density) [kg].
    pub fn m_zp_film(&self) -> f64 {
        self.t.bvp.design.areal_density_zp * self.geometry().area()
    }
    /// SP film mass 4 pi R_SP^2 times areal density [kg].
    pub fn m_sp_film(&self) -> f64 {
        self.t.bvp.design.m_sp_film()
    }
    /// The fully inflated shape.
    pub fn full_output(&self) -> ShapeOutput {
        self.t.full
    }

    /// Direct (slow, exact) solve of the same state, started from the table's unknowns:
    /// used to measure the table's error. Falls back to nothing: errors are returned.
    pub fn solve_direct(&self, load: &ShapeLoad) -> Result<ShapeSolution, ShapeError> {
        let g = LoadGroups::new(&self.design, load)?;
        self.t.bvp.solve_volume(g, load.v_total)
    }
}

#[cfg(test)]
mod dimension_tests {
    use super::*;

    /// Regression for fuzz/deserialize_state: a restored table whose axis says 300 nodes
    /// over 56 columns panicked (index out of bounds) in the first evaluation. The check
    /// names what does not fit; the table as built passes.
    #[test]
    fn inconsistent_dimensions_are_found() {
        let d = ShapeDesign::nevada();
        let range = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
        let m = (*ShapeModel::with_grid(&d, &range, [2, 2, 3]).expect("a small Nevada table").t).clone();
        assert_eq!(m.check_dimensions(), Ok(()));
        let mut bad = m.clone();
        bad.ax.n = 300;
        let e = bad.check_dimensions().unwrap_err();
        assert!(e.contains("v_lo") && e.contains("load columns"), "{e}");
        let mut bad = m.clone();
        bad.data.pop();
        assert!(bad.check_dimensions().unwrap_err().contains("nodes"));
        let mut bad = m.clone();
        bad.at.n = 0;
        assert!(bad.check_dimensions().unwrap_err().contains("fill"));
        let mut bad = m;
        bad.ay.hi = f64::NAN;
        assert!(bad.check_dimensions().unwrap_err().contains("M_net"));
    }
}
