//! Design parameters, run-time load and outputs of the shape model.

use crate::error::{check_nonneg, check_pos, ShapeError};
use crate::inflated::InflatedGeometry;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The balloon-in-balloon design the shape depends on (SI units, angles in rad).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeDesign {
    /// SP sphere radius [m].
    pub r_sp: f64,
    /// ZP upper sphere radius [m].
    pub r_zp_top: f64,
    /// ZP lower sphere radius [m] (>= r_sp: the SP rests in the ZP's bottom).
    pub r_zp_bottom: f64,
    /// ZP cone half-angle [rad].
    pub cone_half_angle: f64,
    /// ZP film areal density [kg/m2].
    pub areal_density_zp: f64,
    /// SP film areal density [kg/m2].
    pub areal_density_sp: f64,
    /// Payload hanging at the base [kg].
    pub m_payload: f64,
    /// Fittings (end fittings, poppet) hanging at the base with the payload [kg].
    pub m_fittings: f64,
}

impl ShapeDesign {
    /// The Nevada subscale prototype (docs/requirements.md section 4 defaults;
    /// presets/nevada.toml, checked by tests/shape/presets.rs).
    pub fn nevada() -> Self {
        Self {
            r_sp: 1.25,
            r_zp_top: 2.5,
            r_zp_bottom: 1.25,
            cone_half_angle: 30f64.to_radians(),
            areal_density_zp: 0.10,
            areal_density_sp: 0.35,
            m_payload: 26.5,
            m_fittings: 6.4,
        }
    }

    /// The Venus preset's design (presets/venus.toml; checked against it by
    /// tests/shape/presets.rs): the Nevada prototype scaled by 2.5, docs/venus-sizing.md.
    pub fn venus() -> Self {
        let nevada = Self::nevada();
        // the scale 2.5 is exact in binary: 3.125, 6.25 and 3.125 m
        let scaled = |r: f64| 2.5 * r;
        Self {
            r_sp: scaled(nevada.r_sp),
            r_zp_top: scaled(nevada.r_zp_top),
            r_zp_bottom: scaled(nevada.r_zp_bottom),
            areal_density_zp: 0.15,
            areal_density_sp: 0.93,
            m_payload: 100.0,
            m_fittings: 38.0,
            ..nevada
        }
    }

    /// The Venus design the shape crate's own tests and examples measure against (and
    /// docs/model-shape.md quotes): the first Venus preset's envelope and films, payload
    /// 100 kg, fittings 74 kg, SP film 0.55 kg/m2. The FMU's design point is
    /// [`ShapeDesign::venus`] (heavier SP film, lighter fittings).
    pub fn venus_reference() -> Self {
        Self { m_fittings: 74.0, areal_density_sp: 0.55, ..Self::venus() }
    }

    /// Checks every field; returns the inflated geometry.
    pub fn validate(&self) -> Result<InflatedGeometry, ShapeError> {
        check_pos("r_sp", self.r_sp)?;
        check_nonneg("areal_density_zp", self.areal_density_zp)?;
        check_nonneg("areal_density_sp", self.areal_density_sp)?;
        check_nonneg("m_payload", self.m_payload)?;
        check_nonneg("m_fittings", self.m_fittings)?;
        let g = InflatedGeometry::new(self.r_zp_bottom, self.r_zp_top, self.cone_half_angle)?;
        if self.r_zp_bottom < self.r_sp * (1.0 - 1e-12) {
            // The base-contact model (appendix) has the SP resting in the ZP's bottom apex;
            // a lower sphere tighter than the SP cannot hold it there.
            return Err(ShapeError::InvalidInput {
                name: "r_zp_bottom",
                value: self.r_zp_bottom,
                reason: "must be >= r_sp (the SP sphere rests in the ZP's lower sphere)",
            });
        }
        if g.volume() <= self.v_sp() {
            return Err(ShapeError::InvalidInput {
                name: "r_zp_top",
                value: self.r_zp_top,
                reason: "the inflated ZP volume must exceed the SP volume",
            });
        }
        Ok(g)
    }

    /// SP volume 4/3 pi R_SP^3 [m3].
    pub fn v_sp(&self) -> f64 {
        4.0 / 3.0 * PI * self.r_sp.powi(3)
    }
    /// SP film area 4 pi R_SP^2 [m2] (paper Eq. 8, A_SP).
    pub fn a_sp(&self) -> f64 {
        4.0 * PI * self.r_sp * self.r_sp
    }
    /// SP film mass [kg].
    pub fn m_sp_film(&self) -> f64 {
        self.areal_density_sp * self.a_sp()
    }
    /// ZP film mass: the inflated geometry's film area times the areal density [kg].
    pub fn m_zp_film(&self) -> Result<f64, ShapeError> {
        Ok(self.areal_density_zp * self.validate()?.area())
    }

    /// Net mass hanging in the ZP film at the base, without the ZP film itself (paper Eq. 8
    /// bracket minus the w_ZP A_ZP(s0) term): payload + fittings + SP film + SP gas minus the
    /// SP's buoyancy in the ZP gas [kg].
    pub fn m_net(&self, m_sp_gas: f64, rho_zp_gas: f64) -> f64 {
        self.m_payload + self.m_fittings + self.m_sp_film() + m_sp_gas - rho_zp_gas * self.v_sp()
    }
}

/// What the shape depends on at run time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeLoad {
    /// Enclosed volume V_ZP,gas + V_SP [m3].
    pub v_total: f64,
    /// Atmospheric density [kg/m3].
    pub rho_atm: f64,
    /// ZP gas density [kg/m3].
    pub rho_zp_gas: f64,
    /// SP gas mass [kg].
    pub m_sp_gas: f64,
    /// Gravitational acceleration [m/s2] (cancels out of the shape; checked only).
    pub g: f64,
}

/// The two load groups the shape depends on besides the volume (g cancels from Eqs. 6-8):
/// lambda = w_ZP / rho_diff [m] and mu = M_net / rho_diff [m3].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadGroups {
    pub lambda: f64,
    pub mu: f64,
}

impl LoadGroups {
    /// Groups of `load` for `design`, with input checks.
    pub fn new(design: &ShapeDesign, load: &ShapeLoad) -> Result<Self, ShapeError> {
        let (rho_diff, m_net) = Self::load_coords(design, load)?;
        Ok(Self { lambda: design.areal_density_zp / rho_diff, mu: m_net / rho_diff })
    }

    /// The checked (rho_diff, M_net) of `load` for `design` that [`LoadGroups::new`] groups.
    pub fn load_coords(design: &ShapeDesign, load: &ShapeLoad) -> Result<(f64, f64), ShapeError> {
        check_pos("v_total", load.v_total)?;
        check_pos("rho_atm", load.rho_atm)?;
        check_nonneg("rho_zp_gas", load.rho_zp_gas)?;
        check_nonneg("m_sp_gas", load.m_sp_gas)?;
        check_pos("g", load.g)?;
        let rho_diff = load.rho_atm - load.rho_zp_gas;
        if rho_diff <= 0.0 {
            return Err(ShapeError::InvalidInput {
                name: "rho_diff",
                value: rho_diff,
                reason: "rho_atm - rho_zp_gas must be > 0 (the ZP gas must be buoyant)",
            });
        }
        let m_net = design.m_net(load.m_sp_gas, load.rho_zp_gas);
        if m_net <= 0.0 {
            return Err(ShapeError::InvalidInput {
                name: "M_net",
                value: m_net,
                reason: "payload + fittings + SP film + SP gas - SP buoyancy must be > 0 \
                         (the SP must hang in the ZP film)",
            });
        }
        Ok((rho_diff, m_net))
    }
}

/// Number of thermal envelope nodes (paper Fig. 7a).
pub const NODES: usize = 4;

/// The shape quantities the rest of the model needs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeOutput {
    /// Area projected from above: pi r_max^2 [m2].
    pub a_top: f64,
    /// Silhouette area seen from the side [m2].
    pub a_side: f64,
    /// Node surface areas [m2]: 1 base contact (ZP on SP), 2 SP above it, 3 ZP film from the
    /// contact's end to the widest radius, 4 ZP film above the widest radius.
    pub node_area: [f64; NODES],
    /// Film mass of each node [kg]: node 1 holds both films of the contact (ZP material up to
    /// s0 plus the SP cap); nodes 3 and 4 the ZP material between their arc-length bounds.
    pub node_film_mass: [f64; NODES],
    /// Polar angle of the end of the base contact on the SP, from its bottom [rad].
    pub beta: f64,
    /// Height of the zero-pressure level above the bottom apex [m]:
    /// P_in - P_out = g rho_diff (z - z_p). At full inflation the limit of the slack family.
    pub z_p: f64,
    /// Arc length of the free-section end s_l (start of the taut apex section) [m].
    pub s_l: f64,
    /// Arc length (ZP material coordinate) of the ZP film's widest radius: node 3/4 border [m].
    pub s_widest: f64,
    /// Widest radius of the envelope [m].
    pub r_max: f64,
    /// Height of the envelope, bottom apex to top apex [m].
    pub height: f64,
    /// Convective length of the ZP gas: diameter of the sphere of the ZP gas volume [m].
    pub l_zp: f64,
    /// Convective length of the SP gas: 2 R_SP [m].
    pub l_sp: f64,
    /// External convective length: the widest diameter 2 r_max [m].
    pub l_outer: f64,
    /// Which model the outputs come from.
    pub regime: Regime,
}

/// Which model a shape's outputs come from (docs/model-shape.md): one state per output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Regime {
    /// The envelope is fully inflated: the fabricated geometry, no free section.
    Full,
    /// The paper's slack shape (Eqs. 6-8: one free, zero-hoop-stress section).
    Slack,
    /// Between the paper's slack shapes and the necked regime (docs/model-shape.md
    /// "Transition"): the band (0.01-0.05 V_max) between the table's floor and the necked
    /// family's top where a slack shape exists at every fill and both at its bottom; the
    /// table blends the floor's slack shape into the necked top shape, linearly in V_total
    /// (the envelope's snap from one to the other, spread over the band so the outputs stay
    /// continuous).
    Transition,
    /// The necked low-fill regime (docs/model-shape.md "Necked regime"): the SP wrapped in
    /// the ZP film, the film above it collapsed into a column, the ZP gas in a bubble at the
    /// top. A solution of Eq. 6 with the wrapped SP's load (not of the paper's
    /// single-free-section BVP); node 2 (SP film exposed to ZP gas) is empty.
    Necked,
    /// No solution of a physical model for this load and fill exists: an interpolation
    /// between the nearest shapes stands in.
    StandIn(StandIn),
}

/// What stands in where no shape of the model exists ([`Regime::StandIn`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StandIn {
    /// Inside a branch gap near full inflation (docs/model-shape.md "Branch gap"): for heavy
    /// loads at low density no zero-hoop-stress shape of Eqs. 6-8 exists between the cone
    /// branch's end V_c and the upper-sphere branch's start V_s < V_c (the free film would
    /// exceed its fabricated circumference); the table bridges the two exact end shapes
    /// linearly in V_total there.
    Gap,
    /// Below the table's floor (docs/model-shape.md "Necked regime"): the bridge in V_total
    /// from the floor shape to the necked family's top where it is not the transition, or,
    /// in a table without a necked section, the blend of the floor shape into a collapsed
    /// limit.
    Bridge,
    /// A necked shape of another load or fill: the necked family's lowest shape held below
    /// its range, or a necked column borrowed from a neighbouring load.
    Necked,
}

impl Regime {
    /// True for a necked shape (the SP wrapped, node 2 empty), a stand-in's included.
    pub fn is_necked(self) -> bool {
        matches!(self, Regime::Necked | Regime::StandIn(StandIn::Necked))
    }
}
