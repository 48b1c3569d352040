//! Balloon-in-balloon shape of the FLOATS aerobot (paper Eqs. 6-8 and the appendix).
//!
//! * [`InflatedGeometry`]: the as-fabricated sphere-cone-sphere ZP meridian by arc length
//!   from the bottom apex, with closed-form volume, film area and silhouette below any s.
//! * [`Bvp`]: the direct shape solver. Base section on the SP sphere up to polar angle
//!   beta, zero-hoop-stress free section (Eq. 6) from s0 = R_SP beta to s_l, taut apex on the
//!   inflated meridian (shifted vertically) from s_l to the top. Unknowns (beta, z_p) [and
//!   s_l for a volume target]; start Eq. 7 with the tension of Eq. 8; end theta, r equal to
//!   the inflated meridian's at s_l. Convention: z_p is the height of the zero-pressure
//!   level above the bottom apex, P_in - P_out = g rho_diff (z - z_p) in Eq. 6 and in the
//!   appendix (the paper's Eq. 6 offset is -z_p). See `docs/model-shape.md`.
//! * [`ShapeModel`]: built once at initialisation from a [`ShapeDesign`] and a
//!   [`ShapeRange`]; [`ShapeModel::eval`] (no allocation, C1 in its inputs above the table's floor,
//!   continuous across it, exact at full inflation) returns a [`ShapeOutput`] for a [`ShapeLoad`], below the BVP's lowest fill the
//!   necked regime ([`necked`]: the SP wrapped in the ZP film, a collapsed column, the gas
//!   bubble on top; [`Regime::Necked`]) and a bridge to it ([`StandIn::Bridge`]);
//!   [`ShapeModel::solve_direct`] is the slow exact solve of the same state.
//!
//! ```no_run
//! use aerobot_shape::*;
//! let d = ShapeDesign::nevada();
//! let range = ShapeRange::for_flight(&d, [0.85, 1.15], [0.13, 0.15], [0.5, 3.0], None);
//! let model = ShapeModel::new(&d, &range).unwrap();
//! let out = model.eval(&ShapeLoad { v_total: 60.0, rho_atm: 1.0, rho_zp_gas: 0.14,
//!                                   m_sp_gas: 1.5, g: 9.79 }).unwrap();
//! println!("A_top {} A_side {} nodes {:?}", out.a_top, out.a_side, out.node_area);
//! ```
//!
//! g cancels from the shape: it depends on lambda = w_ZP/rho_diff, mu = M_net/rho_diff and
//! the volume, with M_net = m_payload + m_fittings + w_SP A_SP + m_SP,gas - rho_ZP V_SP
//! ([`ShapeDesign::m_net`]; the fittings hang at the base with the payload).

#![forbid(unsafe_code)]

pub mod bvp;
pub mod design;
pub mod error;
pub mod inflated;
pub mod necked;
pub mod store;
pub mod table;
pub use bvp::{f_buoy, Bvp, PathResult, ShapeSolution, ShapeUnknowns, END_RESIDUAL_TOL};
pub use design::{LoadGroups, Regime, ShapeDesign, ShapeLoad, ShapeOutput, StandIn, NODES};
pub use error::ShapeError;
pub use inflated::{InflatedGeometry, MeridianPoint};
pub use necked::{NeckSolution, NeckUnknowns};
pub use store::{seal, TableKey, TABLE_FORMAT_VERSION};
pub use table::{ShapeFields, ShapeModel, ShapeRange, TableStats, BVP_STEPS};
