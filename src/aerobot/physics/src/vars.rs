//! The model's parameters, inputs and outputs as plain Rust structs.
//!
//! These structs are the model-side half of the FMU interface contract (docs/requirements.md section 4).
//! Defaults are the Nevada prototype (paper Section II); every default cites its source or
//! is marked as an assumption, and `docs/model.md` repeats the reasoning. The FMU's start
//! values are read from `Params::default()` / `Inputs::default()` through the variable
//! table, so each default is written here once.

use serde::{Deserialize, Serialize};

pub use planet::{Planet, Site};

/// External (atmosphere to envelope) convection relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ExternalConvection {
    /// Paper Eq. 25: forced convection only.
    Forced = 1,
    /// max(forced, natural): keeps a physical floor when the relative wind is near zero.
    Max = 2,
}

/// Where the sun, flux and wind inputs come from (docs/model.md, "Environment").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnvironmentSource {
    /// The built-in physical environment (crate `environment-physics`), evaluated at the
    /// aerobot's own time and position inside the right-hand side.
    Builtin = 1,
    /// The FMU inputs (an environment FMU, measured data, a master's own model), held
    /// over each communication step.
    Inputs = 2,
}

/// How the node temperatures are set at release (docs/model.md, "Initialization").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThermalInit {
    /// The steady state of the six-node thermal network in the environment at the start,
    /// as released: on the pad, where the balloon has sat inflated (paper Section II, the
    /// free lift trimmed "directly from the balloon buoyancy in the minutes before launch").
    Equilibrium = 1,
    /// Every node at the air temperature.
    Air = 2,
}

/// Which of the shape model's regimes the envelope is in (docs/model-shape.md): the output
/// `shape_regime`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeRegime {
    /// The ZP is fully inflated: the fabricated geometry.
    Full = 1,
    /// The paper's slack shape (Eqs. 6-8: one free, zero-hoop-stress section).
    #[default]
    Slack = 2,
    /// Between the slack shapes and the necked regime, where both exist: the snap from one
    /// to the other spread over a narrow band of fills ("Transition").
    Transition = 3,
    /// The necked low-fill regime: the SP wrapped in the ZP film, a collapsed column, the
    /// gas in a bubble at the top ("Necked regime").
    Necked = 4,
    /// No shape of the model exists for this load and fill: an interpolation between the
    /// nearest shapes stands in (the branch gap near full inflation, the bridge where
    /// neither family has a shape, the necked family's lowest shape held, a borrowed
    /// family). The design ranges' flights do not meet it (docs/model-shape.md).
    StandIn = 5,
}

impl ShapeRegime {
    /// The regime of a shape model's output: the shape model's, without the kind of
    /// stand-in.
    pub fn of(s: &crate::shape::ShapeOutput) -> Self {
        use crate::shape::Regime;
        match s.regime {
            Regime::Full => Self::Full,
            Regime::Slack => Self::Slack,
            Regime::Transition => Self::Transition,
            Regime::Necked => Self::Necked,
            Regime::StandIn(_) => Self::StandIn,
        }
    }
}

/// Design and configuration parameters (FMI causality `parameter`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    // --- environment -------------------------------------------------------------------
    /// The site: planet, `T_offset`, ground, air of the day, wind, the start in time and
    /// the release longitude `lon0` ([`Site`]; in a preset and as FMU variables its fields
    /// stand beside the others, `[params] z_ground = 1300.0`).
    pub site: Site,
    /// Use `P_atm_in`/`T_atm_in` instead of the built-in atmosphere.
    pub external_atmosphere: bool,
    /// Source of the sun, flux and wind inputs (default: the built-in environment).
    pub environment: EnvironmentSource,

    // --- geometry (paper Section II.A) --------------------------------------------------
    /// SP sphere radius [m] (2.5 m diameter).
    pub r_sp: f64,
    /// ZP upper sphere radius [m] (5 m upper diameter).
    pub r_zp_top: f64,
    /// ZP lower sphere radius [m] (2.5 m lower diameter).
    pub r_zp_bottom: f64,
    /// ZP cone half-angle [rad] ("60-degree sphere-cone-sphere": 30 deg half-angle).
    pub cone_half_angle: f64,

    // --- masses -------------------------------------------------------------------------
    /// Payload below the balloon [kg] (BCM 19.5 + gondola 7.0).
    pub m_payload: f64,
    /// ZP film areal density [kg/m2] (assumption, see docs/model.md).
    pub areal_density_zp: f64,
    /// SP film areal density [kg/m2] (assumption, see docs/model.md).
    pub areal_density_sp: f64,
    /// Fittings and poppet [kg]: makes films + fittings the paper's 21.3 kg balloon system.
    pub m_fittings: f64,
    /// Specific heat of the ZP film [J/(kg K)] (Kapton/FEP, assumption).
    pub c_zp: f64,
    /// Specific heat of the SP film [J/(kg K)] (Vectran/urethane, assumption).
    pub c_sp: f64,

    // --- optical ------------------------------------------------------------------------
    /// ZP solar absorptivity (measured 0.08, paper Section II.A).
    pub alpha_zp: f64,
    /// ZP infrared emissivity (measured 0.52, paper Section II.A).
    pub eps_zp: f64,
    /// SP infrared emissivity (unmetalised urethane, assumption).
    pub eps_sp: f64,
    /// Infrared emissivity of the helium gas nodes (0: helium is transparent).
    pub gas_ir_emissivity: f64,

    // --- heat transfer ------------------------------------------------------------------
    /// Multiplies every convective coefficient [1].
    pub convection_scale: f64,
    pub external_convection: ExternalConvection,

    // --- aerodynamics (paper Section III.B.3) ------------------------------------------
    pub cd_top: f64,
    pub cd_side: f64,
    /// Virtual mass coefficient (paper Eq. 11).
    pub cm: f64,

    // --- gas transfer (paper Eqs. 3-4, Table 2) ----------------------------------------
    /// Rated pump volume flow [m3/s] (two Boxer 3KQ pumps, assumption).
    pub v_dot_pump: f64,
    /// Vent orifice diameter [m] (7 mm, Table 2).
    pub d_vent: f64,
    /// Vent discharge coefficient (sharp-edged orifice, assumption).
    pub cd_vent: f64,
    /// Vent flow is linearised below this pressure difference [Pa] (regularisation).
    pub dp_vent_linear: f64,
    /// SP rated gauge pressure [Pa] (proof test 14 kPa, paper Section II.A).
    pub dp_sp_max: f64,
    /// ZP rated superpressure [Pa]: the pressure at which the most loaded film carries its
    /// rated tension, dP = T_rated / R_ZP_top: the cone's hoop resultant where it meets the
    /// upper sphere is p R_ZP_top, twice the sphere's p R / 2 (conical shell, Roark;
    /// docs/model.md, "ZP superpressure"). Nevada: 25 um Kapton at its 69 MPa yield stress
    /// (DuPont Kapton HN datasheet, 3 % elongation, 23 C), T_rated = 1725 N/m, R = 2.5 m:
    /// 690 Pa (film thickness: assumption).
    pub dp_zp_max: f64,
    /// Pump shut-off head [Pa]: the pressure rise SP over ZP at which the pump delivers
    /// nothing. Up to the SP's rating `dp_sp_max` the pump moves paper Eq. 3's rated
    /// displacement flow (the flights' validated range), above it its delivery stalls
    /// smoothly to nothing at this head (`transfer::pump_flow_fraction`). Approximation:
    /// the paper names the pumps (two Boxer 3KQ diaphragm pumps, Table 3) but not their
    /// curve; 50 kPa lies below the 61 kPa an identical SP held (paper Section II.A), so a
    /// held pump command stalls the pump before the SP bursts (docs/robustness.md, "The
    /// pump against the SP").
    pub dp_pump_shutoff: f64,
    /// The SP bursts (a terminal event) above `sp_burst_factor * dp_sp_max` [1]. Default
    /// 61/14: an SP identical to the 14 kPa proof-tested flight SP was taken to 61 kPa
    /// (paper Section II.A), the highest gauge pressure known to be survived, so the model
    /// calls the SP burst beyond it (conservative: the true burst is at or above it).
    pub sp_burst_factor: f64,

    // --- initial conditions -------------------------------------------------------------
    /// Node temperatures at release: thermal equilibrium (default) or the air's.
    pub thermal_init: ThermalInit,
    /// Launch altitude [m].
    pub z0: f64,
    /// Free lift at release [kg] (Flight 2, tailored: 0.42 kg).
    pub free_lift0: f64,
    /// Initial SP gauge pressure [Pa] (assumption: nearly slack at launch; the gauge grows
    /// by ~1 kPa per 100 m of climb, and the flights reached 2.4-2.8 km ASL below the 14 kPa
    /// proof pressure).
    pub dp_sp0: f64,
    /// Initial latitude [deg] (the initial longitude is the site's `lon0`).
    pub lat0: f64,

    // --- numerics -----------------------------------------------------------------------
    /// Relative tolerance of the internal integrator.
    pub rtol: f64,
    /// Largest internal integrator step [s] (assumption: 60 s, a few thermal time
    /// constants; it bounds how far a step reaches past a communication point and keeps
    /// a short-lived envelope mode change from being stepped over unseen).
    pub h_max: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self::nevada()
    }
}

impl Params {
    /// The Nevada subscale prototype (paper Section II), Flight 2 trim.
    pub fn nevada() -> Self {
        Self {
            // Black Rock, at its longitude (the site's own default is the environment
            // FMU's reference, 0).
            site: Site { lon0: -119.06, ..Site::nevada() },
            external_atmosphere: false,
            environment: EnvironmentSource::Builtin,
            r_sp: 1.25,
            r_zp_top: 2.5,
            r_zp_bottom: 1.25,
            cone_half_angle: 30f64.to_radians(),
            m_payload: 26.5,
            areal_density_zp: 0.10,
            areal_density_sp: 0.35,
            m_fittings: 6.4,
            c_zp: 1100.0,
            c_sp: 1300.0,
            alpha_zp: 0.08,
            eps_zp: 0.52,
            eps_sp: 0.8,
            gas_ir_emissivity: 0.0,
            convection_scale: 1.0,
            // A float balloon barely moves through the air, so forced convection alone
            // goes to zero (docs/model.md, "External convection").
            external_convection: ExternalConvection::Max,
            cd_top: 0.8,
            cd_side: 1.0,
            cm: 0.2,
            v_dot_pump: 1.3e-4,
            d_vent: 0.007,
            cd_vent: 0.6,
            dp_vent_linear: 10.0,
            dp_sp_max: 14000.0,
            thermal_init: ThermalInit::Equilibrium,
            dp_zp_max: 690.0,
            dp_pump_shutoff: 50_000.0,
            sp_burst_factor: 61.0 / 14.0,
            z0: 1300.0,
            free_lift0: 0.42,
            dp_sp0: 500.0,
            lat0: 40.87,
            rtol: 1e-6,
            h_max: 60.0,
        }
    }
}

/// Time-varying inputs (FMI causality `input`). Defaults are the standalone flight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Inputs {
    /// Pump command [1], 0..1.
    pub pump_cmd: f64,
    /// Vent command [1], 0..1.
    pub vent_cmd: f64,
    /// Direct solar irradiance [W/m2].
    pub e_solar_direct: f64,
    /// Upwelling (ground-reflected) solar irradiance [W/m2].
    pub e_solar_up: f64,
    /// Diffuse downwelling solar irradiance on a horizontal surface [W/m2].
    pub e_solar_down: f64,
    /// Upwelling infrared irradiance [W/m2].
    pub e_ir_up: f64,
    /// Downwelling infrared irradiance [W/m2].
    pub e_ir_down: f64,
    /// Solar zenith angle [rad]; the direct sun is off when above pi/2.
    pub sun_zenith: f64,
    pub wind_east: f64,
    pub wind_north: f64,
    pub wind_up: f64,
    /// External atmosphere pressure at the aerobot [Pa] (read when `external_atmosphere`).
    pub p_atm_in: f64,
    /// External atmosphere temperature at the aerobot [K].
    pub t_atm_in: f64,
    /// External atmosphere temperature lapse rate dT/dz [K/m] (optional, 0 = isothermal step).
    pub lapse_rate_in: f64,
}

impl Default for Inputs {
    /// A clear Nevada summer morning about an hour after sunrise (assumption, see
    /// docs/model.md): sun 25 deg above the horizon with 800 W/m2 direct beam; the playa
    /// reflects ~35 % of the horizontal beam (800 cos 65 deg = 338 W/m2 -> 120 W/m2);
    /// infrared from a ~300 K ground (emissivity 0.95: 450 W/m2) and a clear sky cooler
    /// than the ground (370 W/m2), as the paper reports for both flights (Section III.C).
    /// With these the films stay within a few kelvin of the +20 K air, and the default
    /// flight climbs to float near the paper's Flight 2 altitude (2.4 km ASL).
    fn default() -> Self {
        Self {
            pump_cmd: 0.0,
            vent_cmd: 0.0,
            e_solar_direct: 800.0,
            e_solar_up: 120.0,
            e_solar_down: 0.0,
            e_ir_up: 450.0,
            e_ir_down: 370.0,
            sun_zenith: 65f64.to_radians(),
            wind_east: 0.0,
            wind_north: 0.0,
            wind_up: 0.0,
            p_atm_in: 86_000.0,
            t_atm_in: 300.0,
            lapse_rate_in: 0.0,
        }
    }
}

/// Everything the FMU reports (FMI causality `output`), refreshed after every step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    pub z: f64,
    pub v_z: f64,
    pub lat: f64,
    pub lon: f64,
    pub v_east: f64,
    pub v_north: f64,
    pub t1: f64,
    pub t2: f64,
    pub t3: f64,
    pub t4: f64,
    pub t_zp: f64,
    pub t_sp: f64,
    pub m_zp: f64,
    pub m_sp: f64,
    /// SP absolute pressure [Pa].
    pub p_sp: f64,
    /// SP gauge pressure against the ZP gas [Pa].
    pub dp_sp: f64,
    /// ZP superpressure: ZP gas minus atmosphere at the aerobot's altitude z, the ZP's base
    /// (zero while the ZP is slack) [Pa].
    pub dp_zp: f64,
    /// SP gauge pressure against the atmosphere (dp_sp + dp_zp) [Pa].
    pub dp_sp_atm: f64,
    /// ZP gas volume [m3].
    pub v_zp: f64,
    /// Displaced volume V_ZP + V_SP [m3].
    pub v_total: f64,
    pub p_atm: f64,
    pub t_atm: f64,
    pub rho_atm: f64,
    /// Net lift (buoyancy minus weight) expressed in kg.
    pub free_lift: f64,
    pub f_buoyancy: f64,
    /// Vertical aerodynamic drag force on the aerobot, upward positive [N] (minus the
    /// paper's F_drag of Eq. 1).
    pub f_drag_z: f64,
    pub mdot_pump: f64,
    pub mdot_vent: f64,
    pub pump_power: f64,
    pub pump_energy: f64,
    pub a_top: f64,
    pub a_side: f64,
    /// The shape model's regime (docs/model-shape.md).
    pub shape_regime: ShapeRegime,
    /// Envelope limit flags (docs/requirements.md section 3, "Limits of the envelopes").
    pub zp_full: bool,
    pub sp_slack: bool,
    pub sp_overpressure: bool,
    pub zp_overpressure: bool,
    pub on_ground: bool,
    /// The pump is commanded but works against at least 90 % of its shut-off head
    /// (it delivers under a tenth of its commanded flow).
    pub pump_stalled: bool,
    /// The pump has drawn the ZP (nearly) empty and starves: it delivers what is left
    /// (`transfer::PUMP_STARVE_TIME`).
    pub zp_exhausted: bool,
    /// The sun is above the horizon at the aerobot (its direct irradiance is on).
    pub sun_up: bool,
    /// The SP gauge pressure passed `sp_burst_factor * dp_sp_max`: the SP burst, the
    /// flight is over (the step that reached it returned fmi2Discard with fmi2Terminated).
    pub sp_burst: bool,
    /// Local solar time at the aerobot [h] (from the built-in environment; 0 with the
    /// environment from the inputs, which carry no clock).
    pub local_solar_time: f64,
    /// Outside convective coefficient of node 4, the ZP film above the widest radius
    /// [W/(m2 K)], `convection_scale` included (`heat::external_films`).
    pub h_ext: f64,
    /// Rayleigh number of the air on the outer length with node 4's temperature
    /// difference to the air [1].
    pub ra_ext: f64,
    /// Reynolds number of the air speed relative to the aerobot on the outer length [1].
    pub re_ext: f64,
}

impl Outputs {
    /// Every Real output with its FMU name (the Booleans and the mode flags aside): what
    /// the simulation checks is finite before handing the outputs out.
    pub fn reals(&self) -> [(&'static str, f64); 36] {
        [
            ("z", self.z),
            ("v_z", self.v_z),
            ("lat", self.lat),
            ("lon", self.lon),
            ("v_east", self.v_east),
            ("v_north", self.v_north),
            ("T1", self.t1),
            ("T2", self.t2),
            ("T3", self.t3),
            ("T4", self.t4),
            ("T_ZP", self.t_zp),
            ("T_SP", self.t_sp),
            ("m_ZP", self.m_zp),
            ("m_SP", self.m_sp),
            ("P_SP", self.p_sp),
            ("dP_SP", self.dp_sp),
            ("V_ZP", self.v_zp),
            ("V_total", self.v_total),
            ("P_atm", self.p_atm),
            ("T_atm", self.t_atm),
            ("rho_atm", self.rho_atm),
            ("free_lift", self.free_lift),
            ("F_buoyancy", self.f_buoyancy),
            ("F_drag_z", self.f_drag_z),
            ("mdot_pump", self.mdot_pump),
            ("mdot_vent", self.mdot_vent),
            ("pump_power", self.pump_power),
            ("pump_energy", self.pump_energy),
            ("A_top", self.a_top),
            ("A_side", self.a_side),
            ("dP_ZP", self.dp_zp),
            ("dP_SP_atm", self.dp_sp_atm),
            ("local_solar_time", self.local_solar_time),
            ("h_ext", self.h_ext),
            ("Ra_ext", self.ra_ext),
            ("Re_ext", self.re_ext),
        ]
    }
}

/// Every value the FMU exposes: what the variable table's accessors read and write.
/// The FMU keeps one of these per instance; `outputs` is refreshed from the simulation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelValues {
    pub params: Params,
    pub inputs: Inputs,
    pub outputs: Outputs,
}
