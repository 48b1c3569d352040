//! Initialization by free lift (docs/requirements.md section 4): the fixed masses and
//! volumes of a design, the helium masses of a launch, and the shape range the run needs.
//! Shared by the simulation and the design range (`design_range`).

use serde::{Deserialize, Serialize};

use crate::atmosphere::{AtmState, Atmosphere};
use crate::errors::ModelError;
use crate::gas::{Gas, HELIUM};
use crate::shape::{ShapeDesign, ShapeRange};
use crate::vars::{Params, ThermalInit};

/// Shape table range (docs/model.md, "Shape table range"; docs/model-shape.md): the
/// atmospheric density from `rho_low` times the density at which the full envelope floats
/// (`m_total / V_max`; a slack envelope is found below it only in a transient overshoot)
/// to `rho_high` times the launch density, and the SP helium from `m_sp_low` times its
/// initial mass to all the helium (SP and ZP). A state outside the table stops the step
/// with a clear error; full inflation needs no table (see `Ctx::evaluate`).
struct ShapeSpan {
    rho_low: f64,
    rho_high: f64,
    m_sp_low: f64,
}

const SHAPE_SPAN: ShapeSpan = ShapeSpan { rho_low: 0.95, rho_high: 2.0, m_sp_low: 0.0 };

/// ZP gas density over air density, as factors of the ratio at equal temperature and
/// pressure. The table serves only the slack envelope, where `P_ZP = P_atm`, so the ratio
/// is `(R_atm T_atm)/(R_He T_ZP)`: 0.9..1.1 covers the gas 30 K warmer or colder than
/// the air.
const SHAPE_GAS_RATIO: [f64; 2] = [0.9, 1.1];

pub(crate) const GAS: Gas = HELIUM;

/// Constants derived from the parameters once.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Fixed {
    /// Taut SP sphere volume [m3].
    pub(crate) v_sphere: f64,
    /// Fully inflated envelope volume, ZP gas plus SP [m3].
    pub(crate) v_max: f64,
    /// Film masses [kg], fixed from the inflated geometry.
    pub(crate) m_film_zp: f64,
    pub(crate) m_film_sp: f64,
    /// Films, fittings and payload [kg]: everything but the helium.
    pub(crate) m_dry: f64,
    /// Planet radius [m] (latitude/longitude rates).
    pub(crate) radius: f64,
}

/// The helium masses `(m_ZP, m_SP)` for the free lift `free_lift0` at `z0` with the ZP gas
/// at `t_zp` and the SP gas at `t_sp` (the SP at its initial gauge `dP_SP0` against the
/// ZP gas, the ZP at the air's pressure).
pub(crate) fn fill(
    p: &Params,
    fixed: &Fixed,
    atm: &AtmState,
    t_zp: f64,
    t_sp: f64,
) -> Result<(f64, f64), ModelError> {
    let r = GAS.r_specific;
    let m_sp = (atm.p + p.dp_sp0) * fixed.v_sphere / (r * t_sp);
    let rho_he = atm.p / (r * t_zp);
    let lift_without_zp = atm.rho * fixed.v_sphere - fixed.m_dry - m_sp;
    let m_zp = (p.free_lift0 - lift_without_zp) / (atm.rho / rho_he - 1.0);
    if !(m_zp > 0.0) {
        return Err(ModelError::FreeLiftTooSmall { free_lift0: p.free_lift0, lift_without_zp });
    }
    let v_needed = m_zp / rho_he + fixed.v_sphere;
    if v_needed > fixed.v_max {
        return Err(ModelError::FreeLiftTooLarge { free_lift0: p.free_lift0, v_needed, v_max: fixed.v_max });
    }
    Ok((m_zp, m_sp))
}

/// What the free-lift initialization fixes before the shape table exists.
pub(crate) struct Start {
    pub(crate) design: ShapeDesign,
    pub(crate) fixed: Fixed,
    /// Air temperature at the start [K].
    pub(crate) t: f64,
    pub(crate) m_zp: f64,
    pub(crate) m_sp: f64,
    /// The shape range this run needs (docs/model.md, "Shape table range").
    pub(crate) range: ShapeRange,
}

/// Initialization by free lift (docs/requirements.md section 4) with every temperature at the
/// air's (the start of `thermal_init = equilibrium` too), the SP at its initial gauge pressure, the ZP helium at zero pressure such that
/// rho_atm (V_ZP + V_SP) - m_total = free_lift0 with V_ZP = m_ZP / rho_He; and the shape
/// range the run needs.
pub(crate) fn start(p: &Params, atmosphere: &Atmosphere) -> Result<Start, ModelError> {
    start_in(p, atmosphere, &atmosphere.at(p.z0)?)
}

/// [`start`] in the air `atm` at `z0` (the built-in environment's at the start time).
pub(crate) fn start_in(p: &Params, atmosphere: &Atmosphere, atm: &AtmState) -> Result<Start, ModelError> {
    let design = ShapeDesign {
        r_sp: p.r_sp,
        r_zp_top: p.r_zp_top,
        r_zp_bottom: p.r_zp_bottom,
        cone_half_angle: p.cone_half_angle,
        areal_density_zp: p.areal_density_zp,
        areal_density_sp: p.areal_density_sp,
        m_payload: p.m_payload,
        m_fittings: p.m_fittings,
    };
    let geometry = design.validate()?;
    let v_sphere = design.v_sp();
    let m_film_zp = design.m_zp_film()?;
    let m_film_sp = design.m_sp_film();
    let fixed = Fixed {
        v_sphere,
        v_max: geometry.volume(),
        m_film_zp,
        m_film_sp,
        m_dry: m_film_zp + m_film_sp + p.m_fittings + p.m_payload,
        radius: atmosphere.constants().radius,
    };
    let atm = *atm;
    let t = atm.t;
    let air_fill = fill(p, &fixed, &atm, t, t)?;
    // The shape table must cover the flight (docs/model.md, "Shape range"). In equilibrium
    // mode the launch gas may be up to 30 K off the air (the range the gas ratio of the
    // table covers), so the table spans the helium of both extremes.
    let (m_total_low, m_helium_high) = match p.thermal_init {
        ThermalInit::Air => (fixed.m_dry + air_fill.0 + air_fill.1, air_fill.0 + air_fill.1),
        ThermalInit::Equilibrium => {
            let warm = fill(p, &fixed, &atm, t + 30.0, t + 30.0).unwrap_or(air_fill);
            let cold = fill(p, &fixed, &atm, t - 30.0, t - 30.0).unwrap_or(air_fill);
            (
                fixed.m_dry + (warm.0 + warm.1).min(air_fill.0 + air_fill.1),
                (cold.0 + cold.1).max(air_fill.0 + air_fill.1),
            )
        }
    };
    let he_over_air = atmosphere.gas().r_specific.recip() * GAS.r_specific;
    let span = &SHAPE_SPAN;
    let range = ShapeRange::for_flight(
        &design,
        [span.rho_low * m_total_low / fixed.v_max, span.rho_high * atm.rho],
        [SHAPE_GAS_RATIO[0] / he_over_air, SHAPE_GAS_RATIO[1] / he_over_air],
        [span.m_sp_low * air_fill.1, m_helium_high],
        None,
    );
    let (m_zp, m_sp) = air_fill;
    Ok(Start { design, fixed, t, m_zp, m_sp, range })
}
