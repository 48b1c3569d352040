//! Parameter and input checks (names as in the FMU interface).

use super::*;

fn check(name: &'static str, value: f64, ok: bool, requirement: &'static str) -> Result<(), ModelError> {
    if !value.is_finite() {
        return Err(ModelError::InvalidParameter { name, value, requirement: "must be finite" });
    }
    if !ok {
        return Err(ModelError::InvalidParameter { name, value, requirement });
    }
    Ok(())
}

/// Checks the rules that relate several parameters (names as in the FMU interface).
///
/// The range of each single parameter (finite, min/max) is declared once, in the FMU's
/// variable table (crate `aerobot-variables`), which checks it on every `fmi2SetReal` and
/// for every preset. What the physics cannot evaluate at all is refused by the piece that
/// owns it: the shape design (radii, cone angle, areal densities; `ShapeDesign::validate`),
/// the integrator options (`h_max`, tolerances) and the atmosphere.
pub fn validate_params(p: &Params) -> Result<(), ModelError> {
    check("z0", p.z0, p.z0 >= p.site.z_ground, "must not be below z_ground")?;
    check("dP_ZP_max", p.dp_zp_max, p.dp_zp_max >= 0.0, "must be a non-negative pressure")?;
    check(
        "dP_pump_shutoff",
        p.dp_pump_shutoff,
        p.dp_pump_shutoff > p.dp_sp_max,
        "must be above dP_SP_max (the pump delivers its rated flow up to the SP's rating, then stalls)",
    )?;
    check(
        "sp_burst_factor",
        p.sp_burst_factor,
        p.sp_burst_factor >= 1.0,
        "must be at least 1 (no burst below the rating)",
    )?;
    check(
        "dP_SP0",
        p.dp_sp0,
        p.dp_sp0 < p.sp_burst_factor * p.dp_sp_max,
        "must be below the burst pressure sp_burst_factor * dP_SP_max",
    )?;
    Ok(())
}

/// Checks the inputs and returns them with the commands clamped to 0..1 (the clamped
/// values are reported as warnings). NaN or infinite inputs, negative irradiances and
/// (in the external atmosphere mode) non-positive pressure or temperature are errors.
pub fn validate_inputs(i: &Inputs, p: &Params) -> Result<(Inputs, InputWarnings), ModelError> {
    if plainly_valid(i, p) {
        // the common case, checked without the names an error needs
        return Ok((*i, InputWarnings::default()));
    }
    let bad = |name, value, requirement| Err(ModelError::InvalidInput { name, value, requirement });
    // (name, value, an irradiance)
    let fields = [
        ("pump_cmd", i.pump_cmd, false),
        ("vent_cmd", i.vent_cmd, false),
        ("E_solar_direct", i.e_solar_direct, true),
        ("E_solar_up", i.e_solar_up, true),
        ("E_solar_down", i.e_solar_down, true),
        ("E_ir_up", i.e_ir_up, true),
        ("E_ir_down", i.e_ir_down, true),
        ("sun_zenith", i.sun_zenith, false),
        ("wind_east", i.wind_east, false),
        ("wind_north", i.wind_north, false),
        ("wind_up", i.wind_up, false),
    ];
    if let Some(&(name, v, _)) = fields.iter().find(|f| !f.1.is_finite()) {
        return bad(name, v, "must be finite");
    }
    if let Some(&(name, v, _)) = fields.iter().find(|f| f.2 && f.1 < 0.0) {
        return bad(name, v, "an irradiance must be >= 0");
    }
    if p.external_atmosphere {
        for (name, v) in [("P_atm_in", i.p_atm_in), ("T_atm_in", i.t_atm_in)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v, "must be finite and > 0 with external_atmosphere");
            }
        }
        if !i.lapse_rate_in.is_finite() {
            return bad("dTdz_atm_in", i.lapse_rate_in, "must be finite");
        }
    }
    let mut w = InputWarnings::default();
    let mut out = *i;
    if !(0.0..=1.0).contains(&i.pump_cmd) {
        w.pump_cmd = Some(i.pump_cmd);
        out.pump_cmd = i.pump_cmd.clamp(0.0, 1.0);
    }
    if !(0.0..=1.0).contains(&i.vent_cmd) {
        w.vent_cmd = Some(i.vent_cmd);
        out.vent_cmd = i.vent_cmd.clamp(0.0, 1.0);
    }
    Ok((out, w))
}

/// Whether [`validate_inputs`] accepts `i` as it is: finite, irradiances >= 0, the commands
/// in 0..1, and no external atmosphere (whose inputs it checks too).
fn plainly_valid(i: &Inputs, p: &Params) -> bool {
    let irradiances = [i.e_solar_direct, i.e_solar_up, i.e_solar_down, i.e_ir_up, i.e_ir_down];
    let others = [i.sun_zenith, i.wind_east, i.wind_north, i.wind_up];
    !p.external_atmosphere
        && (0.0..=1.0).contains(&i.pump_cmd)
        && (0.0..=1.0).contains(&i.vent_cmd)
        && irradiances.iter().all(|e| (0.0..=f64::MAX).contains(e))
        && others.iter().all(|x| x.is_finite())
}

/// Inputs equal as far as the model reads them (the external atmosphere inputs matter only
/// in that mode, where every step restarts anyway).
/// With a built-in environment (`environment_inputs = false`) only the commands count.
pub(super) fn same_inputs(a: &Inputs, b: &Inputs, environment_inputs: bool) -> bool {
    a.pump_cmd == b.pump_cmd && a.vent_cmd == b.vent_cmd && (!environment_inputs || same_environment(a, b))
}

pub(super) fn same_environment(a: &Inputs, b: &Inputs) -> bool {
    a.e_solar_direct == b.e_solar_direct
        && a.e_solar_up == b.e_solar_up
        && a.e_solar_down == b.e_solar_down
        && a.e_ir_up == b.e_ir_up
        && a.e_ir_down == b.e_ir_down
        && a.sun_zenith == b.sun_zenith
        && a.wind_east == b.wind_east
        && a.wind_north == b.wind_north
        && a.wind_up == b.wind_up
}
