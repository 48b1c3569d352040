//! Random parameter sets through initialization: a preset's FMU, random values set in
//! initialization mode for every parameter but the envelope geometry (R_SP, R_ZP_top,
//! R_ZP_bottom, cone_half_angle stay the preset's), random inputs and experiment setup,
//! outputs read in initialization mode, fmi2ExitInitializationMode, every getter, two 60 s steps in one input of 256 (`STEP_ONE_IN`), every
//! getter, terminate, free.
//!
//! Initialization takes the shape table from the process-wide cache when the launch lies
//! in the preset's design range (docs/model-shape.md, "Design range"; the harness ships the
//! baked table as the FMU does) and otherwise builds one, about a second each. So by
//! default:
//! - the parameters that fix the table's key or its design range (the films, the planet,
//!   its atmosphere's `T_offset`, the external-atmosphere switch, `z_ground`) are set only
//!   to illegal values (NaN, infinite, outside the declared range);
//! - the launch parameters the design range spans (`z0`, `m_payload`, `m_fittings`,
//!   `free_lift0`, `dP_SP0`) take legal values inside the span
//!   (`aerobot_physics::design_range::DesignRange`) or illegal ones;
//!
//! and every illegal value of a parameter must be refused by its fmi2SetReal at once
//! (fmi2Error, before any table work). Every other parameter and input takes any value. With
//! `AEROBOT_FUZZ_ALL_PARAMS=1` in the environment every parameter but the geometry takes any
//! value, and most initializing inputs build a table of their own (a few to twenty
//! executions per second; fuzz/README.md).
//! A refused set or initialization is fmi2Error (never fmi2Fatal), and after fmi2OK every
//! Real read is finite.
#![no_main]

use aerobot_fuzz::*;
use aerobot_physics::design_range::DesignRange;
use aerobot_variables as table;
use arbitrary::{Arbitrary, Unstructured};
use fmi2::model_description::{Causality, VarType};
use libfuzzer_sys::fuzz_target;

/// The parameters that fix the envelope's shape (and so the cost of its table).
const GEOMETRY: [&str; 4] = ["R_SP", "R_ZP_top", "R_ZP_bottom", "cone_half_angle"];
/// The other parameters that fix the table's key (the films) or its design range (the
/// atmosphere of the band it covers), and those that move the air the launch sees in the
/// built-in environment away from the atmosphere the design range was computed in (the
/// daily temperatures, the inversion, the launch site and so its time of day): by default
/// set only to illegal values.
const TABLE: [&str; 11] = [
    "areal_density_ZP",
    "areal_density_SP",
    "planet",
    "T_offset",
    "external_atmosphere",
    "z_ground",
    "T_air_max",
    "T_air_min",
    "inversion_depth",
    "lat0",
    "lon0",
];
/// By default the experiment starts within this many seconds of time 0 (the time of day of
/// the launch moves its air as the parameters above do).
const START_SPAN: i16 = 600;

/// One input in this many (by the CRC-32 of its bytes, so that the mutants of such an input
/// step only by chance) takes two 60 s steps after the initialization; the others stop at
/// the getters of the initialized state. A legal but extreme parameter (a drag coefficient
/// of 1e9, a convection scale of 1e6) makes the integrator crawl, and any step of it, even
/// 10 ms, then ends at the FMU's budget of 100 000 integrator steps, seconds each; the
/// fuzzer keeps such inputs, and their mutants keep the parameter (fuzz/README.md).
const STEP_ONE_IN: u32 = 256;

/// The span of the preset's design range over the launch parameter `name`, if it is one.
fn design_span(name: &str, d: &DesignRange) -> Option<[f64; 2]> {
    Some(match name {
        "z0" => d.z0,
        "m_payload" => d.m_payload,
        "m_fittings" => d.m_fittings,
        "free_lift0" => d.free_lift0,
        "dP_SP0" => d.dp_sp0,
        _ => return None,
    })
}

type Var = fmi2::model_description::Entry<aerobot_physics::ModelValues>;

/// How a parameter is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Draw {
    /// Any value, legal or not.
    Any,
    /// Only illegal values (a parameter of the table).
    Illegal,
    /// Legal values inside this span of the design range, or illegal ones.
    Span([f64; 2]),
}

#[derive(Arbitrary, Debug)]
enum Val {
    /// A fraction of the declared range (most sets are legal).
    InRange(u16),
    /// Any f64: NaN, infinities, out of range.
    Raw(f64),
    /// Integers, booleans and enumerations.
    Int(i32),
}

#[derive(Arbitrary, Debug)]
struct Input {
    venus: bool,
    tolerance: Option<f64>,
    start: i16,
    sets: Vec<(u8, Val)>,
    read_in_init: bool,
}

fn all_params() -> bool {
    static A: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *A.get_or_init(|| std::env::var_os("AEROBOT_FUZZ_ALL_PARAMS").is_some_and(|v| v == "1"))
}

/// The parameters and inputs the target sets for a preset: table index and how it is drawn.
fn settable(p: Preset) -> &'static [(usize, Draw)] {
    static NEVADA: std::sync::OnceLock<Vec<(usize, Draw)>> = std::sync::OnceLock::new();
    static VENUS: std::sync::OnceLock<Vec<(usize, Draw)>> = std::sync::OnceLock::new();
    let cell = if p == Preset::Venus { &VENUS } else { &NEVADA };
    cell.get_or_init(|| {
        let planet = table::parse_preset(p.toml()).expect("the preset loads").values.params.site.planet;
        let range = DesignRange::of(planet);
        table::table()
            .iter()
            .enumerate()
            .filter(|(_, e)| matches!(e.causality, Causality::Parameter | Causality::Input))
            .filter(|(_, e)| !GEOMETRY.contains(&e.name))
            .map(|(i, e)| {
                let draw = match design_span(e.name, &range) {
                    _ if all_params() => Draw::Any,
                    _ if TABLE.contains(&e.name) => Draw::Illegal,
                    // The central half: at the span's ends the launch air of the built-in
                    // environment (not the atmosphere's) can need a wider range.
                    Some([lo, hi]) => Draw::Span([lo + 0.25 * (hi - lo), hi - 0.25 * (hi - lo)]),
                    None => Draw::Any,
                };
                (i, draw)
            })
            // Non-Real table parameters (planet, external_atmosphere) have no illegal value
            // that reaches the model as a number; they stay the preset's.
            .filter(|&(i, draw)| draw != Draw::Illegal || table::table()[i].var_type() == VarType::Real)
            .collect()
    })
}

/// Whether the FMU must refuse `x` for the Real parameter `e` at once: not a number, or
/// outside the declared range (fuzz/README.md).
fn illegal(e: &Var, x: f64) -> bool {
    !x.is_finite() || e.min.is_some_and(|lo| x < lo) || e.max.is_some_and(|hi| x > hi)
}

/// The Real value `v` stands for under `draw` (in the span, or made illegal, where the
/// draw asks for it).
fn real_value(e: &Var, draw: Draw, v: &Val) -> f64 {
    let x = match (draw, v) {
        (Draw::Span([lo, hi]), Val::InRange(f)) => return lo + (hi - lo) * (*f as f64 / 65535.0),
        (_, Val::InRange(f)) => {
            let lo = e.min.unwrap_or(-1e3);
            let hi = e.max.unwrap_or(lo.abs().max(1.0) * 1e3);
            lo + (hi - lo) * (*f as f64 / 65535.0)
        }
        (_, Val::Raw(x)) => *x,
        (_, Val::Int(k)) => *k as f64,
    };
    match draw {
        Draw::Any => x,
        _ if illegal(e, x) => x,
        // A legal value of a table parameter becomes an illegal one: below the declared
        // minimum, or NaN where there is none.
        Draw::Illegal => e.min.map_or(f64::NAN, |lo| lo - 1.0 - x.abs()),
        // The low 16 bits of a legal value as the fraction of the span.
        Draw::Span([lo, hi]) => lo + (hi - lo) * ((x.to_bits() & 0xffff) as f64 / 65535.0),
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(inp) = Input::arbitrary_take_rest(Unstructured::new(data)) else {
        return;
    };
    let steps = if crc32fast::hash(data) % STEP_ONE_IN == 0 { 2 } else { 0 };
    let preset = if inp.venus {
        Preset::Venus
    } else {
        Preset::Nevada
    };
    let c = instantiate(preset, false);
    unsafe {
        let (tol_defined, tol) = match inp.tolerance {
            Some(t) => (fmi2True, t),
            None => (fmi2False, 0.0),
        };
        let start = if all_params() { inp.start } else { inp.start % START_SPAN };
        let st = fmi2SetupExperiment(c, tol_defined, tol, start as f64, fmi2False, 0.0);
        assert!(st != fmi2Fatal);
        if st <= fmi2Warning {
            assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
            let settable = settable(preset);
            for (i, v) in inp.sets.iter().take(32) {
                let (k, draw) = settable[*i as usize % settable.len()];
                let e = &table::table()[k];
                let vr = e.value_reference;
                let st = match (e.var_type(), v) {
                    (VarType::Real, v) => {
                        let x = real_value(e, draw, v);
                        let st = fmi2SetReal(c, &vr, 1, &x);
                        if e.causality == Causality::Parameter && illegal(e, x) {
                            assert_eq!(st, fmi2Error, "fmi2SetReal({} = {x:?}) must be refused", e.name);
                        }
                        st
                    }
                    (VarType::Boolean, v) => {
                        let b = match v {
                            Val::Int(k) => *k,
                            Val::InRange(f) => (*f & 1) as i32,
                            Val::Raw(x) => x.to_bits() as i32,
                        };
                        fmi2SetBoolean(c, &vr, 1, &b)
                    }
                    (VarType::Integer | VarType::Enumeration(_), v) => {
                        let k = match v {
                            Val::Int(k) => *k,
                            Val::InRange(f) => (*f % 4) as i32,
                            Val::Raw(x) => *x as i32,
                        };
                        fmi2SetInteger(c, &vr, 1, &k)
                    }
                    (VarType::String, _) => fmi2OK,
                };
                assert!(st != fmi2Fatal, "set {} returned fmi2Fatal", e.name);
            }
            if inp.read_in_init {
                get_all(c, "in initialization mode");
            }
            let st = fmi2ExitInitializationMode(c);
            assert!(
                st != fmi2Fatal,
                "fmi2ExitInitializationMode returned fmi2Fatal"
            );
            if st <= fmi2Warning {
                get_all(c, "after initialization");
                let t0 = start as f64;
                for k in 0..steps {
                    let st = fmi2DoStep(c, t0 + 60.0 * k as f64, 60.0, fmi2True);
                    assert!(st != fmi2Fatal, "fmi2DoStep returned fmi2Fatal");
                    if st > fmi2Warning {
                        break;
                    }
                    get_all(c, "after a step");
                }
                fmi2Terminate(c);
            }
        }
        fmi2FreeInstance(c);
    }
});
