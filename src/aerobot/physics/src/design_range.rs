//! The design range: the launch states and loads a design is flown with across a campaign
//! (docs/model-shape.md, "Design range"), and the one shape-table range that covers them.
//!
//! A shape table depends on the envelope geometry, the films and the load range it covers.
//! If that range came from one run's payload, free lift and launch state, every Monte Carlo
//! run would need its own table. Instead the range is the union of the ranges of the corner
//! runs of the planet's design range (every combination of the span ends below, the other
//! parameters as given): a run inside the design range then uses that one table (the same
//! table for all of them, so the table also ships with the FMU); a run outside it, or with
//! the external atmosphere, gets a table for its own range.

use crate::atmosphere::Atmosphere;
use crate::free_lift::start;
use crate::shape::ShapeRange;
use crate::vars::{Params, Planet, ThermalInit};

/// The file in an FMU's `resources/` that holds the preset's shape table over its design
/// range (written by `fmu-build`, read by the FMU's binary).
pub const SHAPE_TABLE_FILE: &str = "shape-table.bin";

/// The spans a campaign varies, per planet (the presets' design points inside them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignRange {
    /// Launch altitude z0 [m].
    pub z0: [f64; 2],
    /// Payload [kg].
    pub m_payload: [f64; 2],
    /// Fittings [kg].
    pub m_fittings: [f64; 2],
    /// Free lift at launch [kg].
    pub free_lift0: [f64; 2],
    /// SP gauge pressure at launch [Pa].
    pub dp_sp0: [f64; 2],
}

impl DesignRange {
    /// Earth: the Nevada prototype (26.5 kg payload, 6.4 kg fittings, Flight 2 free lift
    /// 0.42 kg, launch at 1.3 km) with launches from sea level to 3 km, payload and
    /// fittings +-10 %, free lift 0-2 kg, SP launched slack to 2 kPa. Venus: the 12.5 m
    /// aerobot (100 kg gondola, 38.0 kg fittings, 5 kPa SP) deployed anywhere in the
    /// paper's 52-62 km band, payload +-10 %, fittings 34.0-41.6 kg (about +-10 %), free
    /// lift 0-2 kg, SP 4-8 kPa.
    pub fn of(planet: Planet) -> Self {
        match planet {
            Planet::Earth => Self {
                z0: [0.0, 3000.0],
                m_payload: [23.85, 29.15],
                m_fittings: [5.76, 7.04],
                free_lift0: [0.0, 2.0],
                dp_sp0: [0.0, 2000.0],
            },
            Planet::Venus => Self {
                z0: [52000.0, 62000.0],
                m_payload: [90.0, 110.0],
                m_fittings: [34.02, 41.58],
                free_lift0: [0.0, 2.0],
                dp_sp0: [4000.0, 8000.0],
            },
        }
    }

    /// The runs at the corners of the range: `p` with each combination of the span ends.
    fn corners(&self, p: &Params) -> Vec<Params> {
        let spans = [self.z0, self.m_payload, self.m_fittings, self.free_lift0, self.dp_sp0];
        (0..1usize << spans.len())
            .map(|bits| {
                let end = |i: usize| spans[i][(bits >> i) & 1];
                Params {
                    z0: end(0),
                    m_payload: end(1),
                    m_fittings: end(2),
                    free_lift0: end(3),
                    dp_sp0: end(4),
                    ..p.clone()
                }
            })
            .collect()
    }
}

/// Margins added to the union of the corner runs' ranges: the corners start with the gas at
/// the air's temperature, a run in thermal equilibrium (the default) holds another helium
/// mass for the same free lift, and its range reaches up to 1.5 % lower in rho_diff and 6.7 %
/// of the M_net span higher at the span ends (and never beyond the other ends; test
/// `runs_at_the_design_range_corners_share_its_table`, docs/model-shape.md "Design range").
/// The margins are about twice that, on those ends only: a wider M_net span makes the
/// table's 4 M_net columns coarser.
const RHO_DIFF_MARGIN_LOW: f64 = 0.03;
const M_NET_MARGIN_HIGH: f64 = 0.1;

/// The shape range of `p`'s design over the design range of its planet: the union of the
/// corner runs' ranges (a corner that cannot be initialized, e.g. more free lift than the
/// full envelope gives at the top of the band, is left out), widened by the margins above.
/// None with the external atmosphere (known only at the run's own z0) or when no corner can
/// start.
pub fn shape_range(p: &Params, atmosphere: &Atmosphere) -> Option<ShapeRange> {
    if p.external_atmosphere {
        return None;
    }
    let mut out: Option<ShapeRange> = None;
    for c in DesignRange::of(p.site.planet).corners(p) {
        // the corners at the air's temperature: the design range is the same whichever
        // launch state a run asks for (the margins below cover the equilibrium launches; a
        // run that still needs more is checked against it by Simulation::new and builds its
        // own table)
        let c = Params { thermal_init: ThermalInit::Air, ..c };
        let Ok(s) = start(&c, atmosphere) else { continue };
        let r = s.range;
        out = Some(match out {
            None => r,
            Some(o) => ShapeRange {
                rho_diff: [o.rho_diff[0].min(r.rho_diff[0]), o.rho_diff[1].max(r.rho_diff[1])],
                m_net: [o.m_net[0].min(r.m_net[0]), o.m_net[1].max(r.m_net[1])],
                v_min: o.v_min,
            },
        });
    }
    out.map(|r| ShapeRange {
        rho_diff: [r.rho_diff[0] * (1.0 - RHO_DIFF_MARGIN_LOW), r.rho_diff[1]],
        m_net: [r.m_net[0], r.m_net[1] + M_NET_MARGIN_HIGH * (r.m_net[1] - r.m_net[0])],
        ..r
    })
}
