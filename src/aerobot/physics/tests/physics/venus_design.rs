//! Design checks of the Venus preset (`presets/venus.toml`) against docs/requirements.md section 2:
//! "pumping and venting move the equilibrium altitude across about 52 to 62 km, with the
//! SP at a positive gauge pressure at 62 km, below its rated pressure at 52 km, and the ZP
//! not over-full at 62 km". The sizing itself is written down in `docs/venus-sizing.md`;
//! these tests recompute it from the preset with the model's own VIRA atmosphere, helium
//! constants and inflated geometry, so that an edit of the preset (or of the atmosphere,
//! the gas constants or the shape) that breaks the design fails here.
//!
//! Static model (docs/venus-sizing.md, section 3): both gases at the air temperature, the
//! ZP gas at the ambient pressure while the ZP is not full (zero-pressure balloon), the SP
//! a rigid sphere while taut, and the envelope modes of `thermal.rs` (ZP full: total volume
//! capped at `V_max`; SP slack: its gas at the ZP pressure). Neutral buoyancy (paper Eq. 1
//! with v = 0): `rho_atm V_total = m_dry + m_ZP + m_SP`.

use aerobot_physics::atmosphere::{AtmState, Atmosphere};
use aerobot_physics::gas::HELIUM;
use aerobot_physics::shape::InflatedGeometry;
use aerobot_physics::transfer::{orifice_mass_flow, pump_mass_flow};
use aerobot_physics::{Inputs, Params, Planet};
use std::f64::consts::PI;

use crate::preset;

/// The design quantities derived from the preset.
struct Design {
    p: Params,
    atm: Atmosphere,
    /// Specific gas constants of helium and of the atmosphere [J/(kg K)].
    r_he: f64,
    r_atm: f64,
    /// Inflated (ZP gas + SP) volume, SP sphere volume [m3].
    v_max: f64,
    v_sp: f64,
    /// ZP and SP film areas [m2].
    a_zp: f64,
    a_sp: f64,
    /// Everything but the helium: films, fittings, payload [kg].
    m_dry: f64,
    /// Helium at the start, set by the preset's initial conditions [kg].
    m_zp0: f64,
    m_sp0: f64,
}

impl Design {
    fn new(p: Params) -> Self {
        assert_eq!(p.site.planet, Planet::Venus, "the Venus preset must fly on Venus");
        assert!(!p.external_atmosphere, "the design check uses the built-in VIRA atmosphere");
        let geom =
            InflatedGeometry::new(p.r_zp_bottom, p.r_zp_top, p.cone_half_angle).expect("preset geometry");
        let v_sp = 4.0 / 3.0 * PI * p.r_sp.powi(3);
        let a_sp = 4.0 * PI * p.r_sp * p.r_sp;
        let a_zp = geom.area();
        let m_dry = p.m_payload + p.m_fittings + p.areal_density_zp * a_zp + p.areal_density_sp * a_sp;
        let atm = Atmosphere::built_in(p.site.planet, p.site.t_offset);
        let mut d = Design {
            r_he: HELIUM.r_specific,
            r_atm: atm.gas().r_specific,
            v_max: geom.volume(),
            v_sp,
            a_zp,
            a_sp,
            m_dry,
            m_zp0: 0.0,
            m_sp0: 0.0,
            atm,
            p,
        };
        // Initialization as docs/requirements.md section 4 prescribes: gases at the air temperature, the
        // SP mass from its gauge pressure, the ZP mass from the free lift
        // rho (V_ZP + V_SP) - m_dry - m_ZP - m_SP = free_lift0 with V_ZP = m_ZP R T / P.
        let a = d.air(d.p.z0);
        d.m_sp0 = (a.p + d.p.dp_sp0) * d.v_sp / (d.r_he * a.t);
        d.m_zp0 = (d.p.free_lift0 + d.m_dry + d.m_sp0 - a.rho * d.v_sp) / (d.k() - 1.0);
        d
    }

    fn air(&self, z: f64) -> AtmState {
        self.atm.at(z).expect("VIRA")
    }
    /// R_He / R_atm: the lift of 1 kg of helium at ambient pressure and temperature is k - 1.
    fn k(&self) -> f64 {
        self.r_he / self.r_atm
    }
    fn m_he(&self) -> f64 {
        self.m_zp0 + self.m_sp0
    }
    /// Total floating mass m_dry + m_He [kg].
    fn m_float(&self) -> f64 {
        self.m_dry + self.m_he()
    }

    /// Displaced volume V_ZP,gas + V_SP [m3] at altitude `z` with the given split, both
    /// gases at the air temperature. SP taut: `V_ZP + V_SP`; SP slack (its gas at ambient
    /// pressure would fill less than the sphere): both gases at ambient pressure; either
    /// way capped at the inflated volume (ZP full).
    fn v_total(&self, z: f64, m_zp: f64, m_sp: f64) -> f64 {
        let a = self.air(z);
        let per_kg = self.r_he * a.t / a.p;
        let taut = m_zp * per_kg + self.v_sp;
        let slack = (m_zp + m_sp) * per_kg;
        taut.min(slack).min(self.v_max)
    }

    /// Net lift [kg] (buoyancy minus weight over g) at rest at `z`.
    fn lift(&self, z: f64, m_zp: f64, m_sp: f64) -> f64 {
        self.air(z).rho * self.v_total(z, m_zp, m_sp) - self.m_dry - m_zp - m_sp
    }

    /// The altitude [m] of neutral buoyancy for a split, by bisection in 30-80 km (the
    /// lift does not increase with altitude: the ZP gas term rho V_ZP = k m_ZP is constant
    /// and rho V_SP, rho V_max fall). None if the lift has one sign over the whole range.
    fn equilibrium(&self, m_zp: f64, m_sp: f64) -> Option<f64> {
        let (mut lo, mut hi) = (30_000.0, 80_000.0);
        if self.lift(lo, m_zp, m_sp) < 0.0 || self.lift(hi, m_zp, m_sp) > 0.0 {
            return None;
        }
        while hi - lo > 0.01 {
            let mid = 0.5 * (lo + hi);
            if self.lift(mid, m_zp, m_sp) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// The SP helium mass [kg] that makes the aerobot neutral at `z` (the rest of the
    /// inventory in the ZP), by bisection: more SP helium is less lift.
    fn split_at(&self, z: f64) -> f64 {
        let m = self.m_he();
        let (mut lo, mut hi) = (0.0, m);
        assert!(
            self.lift(z, m - hi, hi) < 0.0,
            "even with all {m:.2} kg of helium in the SP the aerobot floats above {z} m"
        );
        assert!(
            self.lift(z, m - lo, lo) > 0.0,
            "even with all {m:.2} kg of helium in the ZP the aerobot sinks below {z} m"
        );
        while hi - lo > 1e-9 {
            let mid = 0.5 * (lo + hi);
            if self.lift(z, m - mid, mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The helium (ZP, SP) [kg] of the split neutral at `z`.
    fn neutral_fill(&self, z: f64) -> (f64, f64) {
        let m_sp = self.split_at(z);
        (self.m_he() - m_sp, m_sp)
    }

    /// Rise of the equilibrium SP gauge pressure per kelvin of both gases above the air
    /// [Pa/K], `M R_He / V_SP` (docs/venus-sizing.md section 7): the SP gas's own pressure
    /// rise plus the ZP gas's extra lift, which raises the aerobot into lower pressure.
    fn dp_per_kelvin(&self) -> f64 {
        self.m_he() * self.r_he / self.v_sp
    }

    /// SP gauge pressure against the (ambient) ZP gas [Pa] for `m_sp` at `z`.
    fn sp_gauge(&self, z: f64, m_sp: f64) -> f64 {
        let a = self.air(z);
        m_sp * self.r_he * a.t / self.v_sp - a.p
    }
    /// ZP gas volume over its capacity V_max - V_SP at `z` (1 = full).
    fn zp_fill(&self, z: f64, m_zp: f64) -> f64 {
        let a = self.air(z);
        m_zp * self.r_he * a.t / a.p / (self.v_max - self.v_sp)
    }

    /// Quasi-static transfer time [s] to move the SP helium from `m_from` to `m_to`
    /// (pump if increasing, vent if decreasing), the aerobot following its equilibrium
    /// altitude: the vertical response (minutes) is fast compared with the transfer
    /// (hours). Pump: Eq. 3 at the ZP gas density; vent: Eq. 4 at the equilibrium SP
    /// gauge pressure. Midpoint rule in the SP mass.
    fn transfer_time(&self, m_from: f64, m_to: f64) -> f64 {
        let n = 400;
        let dm = (m_to - m_from) / n as f64;
        let m = self.m_he();
        let mut t = 0.0;
        for i in 0..n {
            let m_sp = m_from + (i as f64 + 0.5) * dm;
            let z = self.equilibrium(m - m_sp, m_sp).expect("equilibrium on the path");
            let a = self.air(z);
            let mdot = if dm > 0.0 {
                pump_mass_flow(1.0, HELIUM.density(a.p, a.t), self.p.v_dot_pump)
            } else {
                let p_sp = a.p + self.sp_gauge(z, m_sp);
                let rho_sp = HELIUM.density(p_sp, a.t);
                orifice_mass_flow(self.p.cd_vent, self.p.d_vent, rho_sp, p_sp - a.p)
            };
            t += dm.abs() / mdot;
        }
        t
    }
}

fn design() -> Design {
    Design::new(preset("venus").0)
}

const KM: f64 = 1000.0;

/// Prints the sizing numbers of docs/venus-sizing.md (run with `-- --nocapture`) and checks
/// the bookkeeping they rest on.
#[test]
fn sizing_numbers() {
    let d = design();
    let m = d.m_he();
    println!("V_max {:.2} m3, V_SP {:.2} m3, A_ZP {:.2} m2, A_SP {:.2} m2", d.v_max, d.v_sp, d.a_zp, d.a_sp);
    println!(
        "films ZP {:.2} kg, SP {:.2} kg; m_dry {:.2} kg; He {:.3} kg (ZP {:.3}, SP {:.3}); m_float {:.2} kg",
        d.p.areal_density_zp * d.a_zp,
        d.p.areal_density_sp * d.a_sp,
        d.m_dry,
        m,
        d.m_zp0,
        d.m_sp0,
        d.m_float()
    );
    println!("excess lift of the helium at ambient pressure L = {:.3} kg", (d.k() - 1.0) * m - d.m_dry);
    for z in [52.0 * KM, 55.0 * KM, 62.0 * KM] {
        let a = d.air(z);
        let m_sp = d.split_at(z);
        println!(
            "z {:.0} m: P {:.0} Pa T {:.2} K rho {:.5}; split SP {:.3} kg ZP {:.3} kg; dP_SP {:.0} Pa; ZP fill {:.4}; P_SP {:.0} Pa",
            z, a.p, a.t, a.rho, m_sp, m - m_sp, d.sp_gauge(z, m_sp), d.zp_fill(z, m - m_sp),
            a.p + d.sp_gauge(z, m_sp)
        );
    }
    println!("ceiling (all vented) {:.1} m", d.equilibrium(m, 0.0).unwrap());
    println!("all helium pumped into the SP: {:?} m", d.equilibrium(0.0, m));
    let (m52, m62) = (d.split_at(52.0 * KM), d.split_at(62.0 * KM));
    println!(
        "pump 62->52 km: {:.3} kg in {:.2} h; vent 52->62 km in {:.2} h",
        m52 - m62,
        d.transfer_time(m62, m52) / 3600.0,
        d.transfer_time(m52, m62) / 3600.0
    );
    let a55 = d.air(55.0 * KM);
    println!(
        "pump at 55 km: {:.4} kg/h",
        3600.0 * pump_mass_flow(1.0, HELIUM.density(a55.p, a55.t), d.p.v_dot_pump)
    );

    // The initial state must be one the model accepts: the ZP not over-full at z0.
    assert!(d.m_zp0 > 0.0 && d.m_sp0 > 0.0);
    assert!(d.zp_fill(d.p.z0, d.m_zp0) < 1.0);
    // The payload is the paper's 100 kg gondola (Section V) and the geometry the Nevada
    // prototype scaled to a 12.5 m upper diameter (docs/requirements.md section 2).
    assert_eq!(d.p.m_payload, 100.0);
    assert!((2.0 * d.p.r_zp_top - 12.5).abs() < 1e-12);
    assert!((d.p.r_sp / d.p.r_zp_top - 0.5).abs() < 1e-12);
    assert!((d.p.r_zp_bottom - d.p.r_sp).abs() < 1e-12);
    assert!((d.p.cone_half_angle - 30f64.to_radians()).abs() < 1e-12);
}

/// The preset's initial split is neutral where the preset says it is (free_lift0 at z0).
#[test]
fn initial_state_floats_at_z0() {
    let d = design();
    let lift = d.lift(d.p.z0, d.m_zp0, d.m_sp0);
    assert!((lift - d.p.free_lift0).abs() < 1e-9, "lift {lift} vs free_lift0 {}", d.p.free_lift0);
    if d.p.free_lift0 == 0.0 {
        let z = d.equilibrium(d.m_zp0, d.m_sp0).unwrap();
        assert!((z - d.p.z0).abs() < 1.0, "equilibrium {z} m vs z0 {} m", d.p.z0);
    }
}

/// Venting everything the SP can give (its gauge pressure down to zero) takes the aerobot
/// to its ceiling, where the ZP is full: about 62 km, and above 62 km so that the ZP is not
/// over-full there.
#[test]
fn all_vented_ceiling_is_just_above_62_km() {
    let d = design();
    let z_c = d.equilibrium(d.m_he(), 0.0).expect("a ceiling in 30-80 km");
    assert!((62.0 * KM..=63.0 * KM).contains(&z_c), "ceiling {z_c} m");
    // At the ceiling the whole envelope is inflated: rho V_max = m_dry + m_He.
    let a = d.air(z_c);
    assert!((a.rho * d.v_max / d.m_float() - 1.0).abs() < 1e-4);
}

/// The top of the range: neutral at 62 km with the ZP slack (not over-full) and the SP
/// taut at a positive gauge pressure, with a margin for cooling: the SP stays taut unless
/// the gases are more than 6 K colder than the air, against at most 3.6 K measured at night
/// across the range in the built-in environment (docs/venus-sizing.md section 7).
#[test]
fn top_of_range_62_km() {
    let d = design();
    let z = 62.0 * KM;
    let (m_zp, m_sp) = d.neutral_fill(z);
    let fill = d.zp_fill(z, m_zp);
    assert!(fill < 1.0, "ZP over-full at 62 km: fill {fill}");
    assert!(fill > 0.8, "ZP fill {fill} at 62 km: the design wastes envelope volume");
    let dp = d.sp_gauge(z, m_sp);
    assert!(dp > 0.0, "SP gauge {dp} Pa at 62 km");
    let cold_margin = dp / d.dp_per_kelvin();
    assert!(cold_margin > 6.0, "SP goes slack if the gases are {cold_margin} K below the air");
    // Static stability: the lift falls as the aerobot rises (the SP's superpressure).
    assert!(d.lift(z + 100.0, m_zp, m_sp) < 0.0 && d.lift(z - 100.0, m_zp, m_sp) > 0.0);
}

/// The bottom of the range: the pump can bring the aerobot down to 52 km (the inventory
/// suffices with helium left in the ZP), and the SP is there below its rated pressure,
/// with a margin for day-time warming (the gases at least 25 K above the air, the noon
/// estimate of docs/venus-sizing.md section 7, before the rating is reached).
#[test]
fn bottom_of_range_52_km() {
    let d = design();
    let z = 52.0 * KM;
    let (m_zp, m_sp) = d.neutral_fill(z);
    assert!(m_zp > 0.1 * d.m_he(), "only {m_zp} kg left in the ZP at 52 km");
    let dp = d.sp_gauge(z, m_sp);
    assert!(dp > 0.0 && dp < d.p.dp_sp_max, "SP gauge {dp} Pa at 52 km, rated {}", d.p.dp_sp_max);
    let warm_margin = (d.p.dp_sp_max - dp) / d.dp_per_kelvin();
    assert!(warm_margin > 25.0, "SP reaches its rating with the gases {warm_margin} K above the air");
    // The equilibrium with this split is 52 km and it is stable.
    let z_eq = d.equilibrium(m_zp, m_sp).unwrap();
    assert!((z_eq - z).abs() < 1.0);
    assert!(d.lift(z + 100.0, m_zp, m_sp) < 0.0 && d.lift(z - 100.0, m_zp, m_sp) > 0.0);
    // Pumping everything into the SP would go lower still: 52 km is inside the pump's
    // authority, not at the end of the helium.
    let z_all = d.equilibrium(0.0, d.m_he()).expect("floor with all helium in the SP");
    assert!(z_all < 51.0 * KM, "all-pumped floor {z_all} m");
}

/// The static equilibrium follows the SP helium monotonically from the 52 km split to
/// the ceiling: every altitude in between is reachable by pumping or venting, and the SP
/// never exceeds its rating nor goes slack on the way.
#[test]
fn range_is_continuous_between_52_and_62_km() {
    let d = design();
    let m = d.m_he();
    let (m52, m62) = (d.split_at(52.0 * KM), d.split_at(62.0 * KM));
    assert!(m52 > m62);
    let mut z_prev = f64::INFINITY;
    for i in 0..=50 {
        let m_sp = m62 + (m52 - m62) * i as f64 / 50.0;
        let z = d.equilibrium(m - m_sp, m_sp).unwrap();
        assert!(z < z_prev + 1e-6, "equilibrium not monotone in the SP mass");
        let dp = d.sp_gauge(z, m_sp);
        assert!(dp > 0.0 && dp < d.p.dp_sp_max, "SP gauge {dp} Pa at {z} m");
        z_prev = z;
    }
}

/// Gas-transfer sizing: the pump moves about 10 kg of helium within hours at 55 km, and the
/// full 52-62 km traverse takes hours (not minutes, not days) either way.
#[test]
fn pump_and_vent_move_the_range_in_hours() {
    let d = design();
    let a = d.air(55.0 * KM);
    let mdot = pump_mass_flow(1.0, HELIUM.density(a.p, a.t), d.p.v_dot_pump);
    let t10 = 10.0 / mdot / 3600.0;
    assert!((1.0..=6.0).contains(&t10), "10 kg at 55 km in {t10} h");
    let (m52, m62) = (d.split_at(52.0 * KM), d.split_at(62.0 * KM));
    let t_pump = d.transfer_time(m62, m52) / 3600.0;
    let t_vent = d.transfer_time(m52, m62) / 3600.0;
    assert!((1.0..=12.0).contains(&t_pump), "pump 62 -> 52 km in {t_pump} h");
    assert!((0.5..=12.0).contains(&t_vent), "vent 52 -> 62 km in {t_vent} h");
}

/// The default environment is Venus-like and consistent with the air at z0: the IR
/// brackets the local blackbody flux (the atmosphere is optically thick in the thermal
/// IR), and no direct sun (diffuse sources only, paper Section V).
#[test]
fn default_inputs_are_venus_diffuse() {
    let (p, i) = preset("venus");
    let d = Design::new(p);
    // The infrared brackets the blackbody flux of the air at an altitude within 1 km of z0
    // (where the aerobot floats with these inputs), net upwards.
    let t_ir = ((i.e_ir_up + i.e_ir_down) / 2.0 / aerobot_physics::heat::SIGMA).powf(0.25);
    let (t_hi, t_lo) = (d.air(d.p.z0 - 1000.0).t, d.air(d.p.z0 + 1000.0).t);
    assert!((t_lo..=t_hi).contains(&t_ir), "IR temperature {t_ir} K vs air {t_lo}-{t_hi} K");
    assert!(i.e_ir_up > i.e_ir_down);
    assert_eq!((i.pump_cmd, i.vent_cmd), (0.0, 0.0));
    // The diffuse downward solar is carried by the beam input at the zenith angle where
    // the top node sees E_down and the side half of it, like the upwelling (heat.rs solar).
    let e_down = i.e_solar_direct * i.sun_zenith.cos();
    let e_side = i.e_solar_direct * i.sun_zenith.sin() / PI;
    assert!((e_side / e_down - 0.5).abs() < 1e-6, "side/top {}", e_side / e_down);
    assert!(e_down > i.e_solar_up && e_down < 2601.0 / PI);
}

// ---------------------------------------------------------------------------------------
// Dynamic checks: the full model (thermal nodes, drag, envelope modes) flown from the
// preset's initial state.
// ---------------------------------------------------------------------------------------

use aerobot_physics::simulation::Simulation;
use aerobot_physics::Outputs;

/// The environment an environment model would supply across the range (docs/venus-sizing.md
/// section 9): the preset's diffuse solar, and infrared that follows the local air, the
/// blackbody flux at the air temperature split by the preset's net upward flux.
fn environment(preset: &Inputs, o: &Outputs) -> Inputs {
    let bb = aerobot_physics::heat::SIGMA * o.t_atm.powi(4);
    let half_net = 0.5 * (preset.e_ir_up - preset.e_ir_down);
    Inputs { e_ir_up: bb + half_net, e_ir_down: bb - half_net, ..*preset }
}

/// Flies `sim` for `duration` [s] in 60 s communication steps, the inputs from `inputs`
/// (given the last outputs), stopping early when `stop` says so; checks every output on
/// the way: finite, SP within its rating, off the ground.
fn fly(
    sim: &mut Simulation,
    duration: f64,
    mut inputs: impl FnMut(&Outputs) -> Inputs,
    mut stop: impl FnMut(&Outputs) -> bool,
) {
    let t_end = sim.time() + duration;
    while sim.time() < t_end - 1e-9 {
        let t = (sim.time() + 60.0).min(t_end);
        let u = inputs(sim.outputs());
        sim.do_step(t, &u).unwrap_or_else(|e| panic!("do_step to {t} s: {e}"));
        let o = sim.outputs();
        assert!(o.z.is_finite() && o.dp_sp.is_finite() && o.t_zp.is_finite() && o.t_sp.is_finite());
        assert!(!o.sp_overpressure, "SP above its rating at t = {t} s: {o:?}");
        assert!(!o.on_ground, "on the ground at t = {t} s");
        if stop(o) {
            return;
        }
    }
}

/// The standalone flight (the preset's constant inputs): deployed neutral at 55 km, the
/// aerobot warms in the diffuse sunlight (ZP gas about 7 K, SP gas about 11 K above the
/// air), rises a few hundred metres and floats there, the SP well below its rating.
#[test]
fn dynamic_deployment_floats_near_55_km() {
    let (p, i) = preset("venus");
    let mut sim = Simulation::new(&p, &i, 0.0).expect("Venus preset initializes");
    fly(&mut sim, 2.0 * 3600.0, |_| i, |_| false);
    let o = *sim.outputs();
    assert!((o.z - p.z0).abs() < 1000.0, "z {} m after 2 h", o.z);
    assert!(o.v_z.abs() < 0.05, "still moving: v_z {} m/s", o.v_z);
    assert!(o.dp_sp > 0.0 && o.dp_sp < 0.75 * p.dp_sp_max && !o.zp_full && !o.sp_slack, "{o:?}");
    for t in [o.t_zp, o.t_sp] {
        assert!((0.0..15.0).contains(&(t - o.t_atm)), "gas {t} K vs air {} K", o.t_atm);
    }
}

/// The preset from its launch at 55 km with its inputs `commanded` until the SP's helium
/// mass has `reached` the target, then 2 h with the preset's inputs: the outputs then
/// and the hours the command took. The helium (ZP + SP) must be conserved against the
/// launch fill (the equilibrium launch state fills for the free lift at its own gas
/// temperatures, not the sizing's air temperature).
fn command_then_hold(commanded: impl Fn(&mut Inputs), reached: impl Fn(f64) -> bool) -> (Outputs, f64) {
    let (p, i) = preset("venus");
    let mut sim = Simulation::new(&p, &i, 0.0).unwrap();
    let m_he0 = sim.outputs().m_zp + sim.outputs().m_sp;
    let mut command = i;
    commanded(&mut command);
    fly(&mut sim, 4.0 * 3600.0, |o| environment(&command, o), |o| reached(o.m_sp));
    let hours = sim.time() / 3600.0;
    assert!(reached(sim.outputs().m_sp), "too slow: m_SP {} kg", sim.outputs().m_sp);
    fly(&mut sim, 2.0 * 3600.0, |o| environment(&i, o), |_| false);
    let o = *sim.outputs();
    assert!((o.m_zp + o.m_sp - m_he0).abs() < 1e-9 * m_he0, "helium not conserved");
    (o, hours)
}

/// Vent from 55 km until the SP holds the static 62 km split, then close the vent: the
/// aerobot climbs to about 62 km (by day, with the ZP gas warmer than the air, to the
/// 62.3 km ceiling) and stays there with the SP taut.
#[test]
fn dynamic_vent_climbs_to_62_km() {
    let m62 = design().split_at(62.0 * KM);
    let (o, hours) = command_then_hold(|i| i.vent_cmd = 1.0, |m_sp| m_sp <= m62);
    println!("vented in {hours:.2} h; 2 h later: {o:?}");
    assert!((61_500.0..=62_600.0).contains(&o.z), "z {} m", o.z);
    assert!(o.dp_sp > 0.0 && !o.sp_slack, "SP gauge {} Pa", o.dp_sp);
}

/// Pump from 55 km until the SP holds the static 52 km split, then stop: the aerobot
/// descends and settles at about 52 km with the SP below its rating (checked at every
/// step by `fly`).
#[test]
fn dynamic_pump_descends_to_52_km() {
    let m52 = design().split_at(52.0 * KM);
    let (o, hours) = command_then_hold(|i| i.pump_cmd = 1.0, |m_sp| m_sp >= m52);
    println!("pumped in {hours:.2} h; 2 h later: {o:?}");
    assert!((51_000.0..=53_000.0).contains(&o.z), "z {} m", o.z);
    assert!(o.dp_sp > 0.0 && o.dp_sp < preset("venus").0.dp_sp_max, "SP gauge {} Pa", o.dp_sp);
}

/// Extremes of a flight: altitude range, lowest SP gauge pressure, whether the SP ever went
/// slack, and the altitude range over the last hour (the settling check).
struct Excursion {
    z_min: f64,
    z_max: f64,
    dp_min: f64,
    slack: bool,
    z_last_hour: (f64, f64),
}

/// From the deployment state: `cmd` (pump or vent) at full rate for 30 min, then 4 h of
/// holding, the inputs from `env` (given the commanded inputs and the last outputs): the
/// e2e scenario of tests/e2e/test_physics.py.
fn half_hour_then_hold(cmd: Inputs, hold: Inputs, env: impl Fn(&Inputs, &Outputs) -> Inputs) -> Excursion {
    let (p, i) = preset("venus");
    let mut sim = Simulation::new(&p, &i, 0.0).unwrap();
    let mut e = Excursion {
        z_min: f64::INFINITY,
        z_max: f64::NEG_INFINITY,
        dp_min: f64::INFINITY,
        slack: false,
        z_last_hour: (f64::INFINITY, f64::NEG_INFINITY),
    };
    let t_end = 1800.0 + 4.0 * 3600.0;
    let mut track = |o: &Outputs, t: f64| {
        e.z_min = e.z_min.min(o.z);
        e.z_max = e.z_max.max(o.z);
        e.dp_min = e.dp_min.min(o.dp_sp);
        e.slack |= o.sp_slack;
        if t >= t_end - 3600.0 - 1e-9 {
            e.z_last_hour = (e.z_last_hour.0.min(o.z), e.z_last_hour.1.max(o.z));
        }
    };
    fly(
        &mut sim,
        1800.0,
        |o| env(&cmd, o),
        |o| {
            track(o, 0.0);
            false
        },
    );
    let mut t = 1800.0;
    fly(
        &mut sim,
        4.0 * 3600.0,
        |o| env(&hold, o),
        |o| {
            t += 60.0;
            track(o, t);
            false
        },
    );
    e
}

/// The SP must stay taut (gauge pressure at least this) through every transient: its rigid
/// volume is what makes the float altitude-stable (docs/venus-sizing.md section 7).
const DP_TAUT: f64 = 1000.0;

fn check_excursion(what: &str, e: &Excursion) {
    println!(
        "{what}: z {:.0}-{:.0} m, last hour {:.0}-{:.0} m, min dP_SP {:.0} Pa",
        e.z_min, e.z_max, e.z_last_hour.0, e.z_last_hour.1, e.dp_min
    );
    assert!(e.z_min > 51.0 * KM && e.z_max < 63.0 * KM, "{what}: z in [{}, {}] m", e.z_min, e.z_max);
    assert!(e.dp_min > DP_TAUT && !e.slack, "{what}: SP gauge fell to {} Pa", e.dp_min);
    assert!(
        e.z_last_hour.1 - e.z_last_hour.0 < 200.0,
        "{what}: not settled, z {:?} m in the last hour",
        e.z_last_hour
    );
}

/// Half an hour of venting, then holding, with the constant inputs: the aerobot climbs to
/// the ceiling and stays there with the SP taut and the ZP not bursting past it.
#[test]
fn dynamic_half_hour_vent_then_hold_stays_taut() {
    let (_, i) = preset("venus");
    let e = half_hour_then_hold(Inputs { vent_cmd: 1.0, ..i }, i, |u, _| *u);
    check_excursion("vent 30 min, constant inputs", &e);
    assert!(e.z_last_hour.0 > 60.0 * KM, "venting did not raise the float");
}

/// The Venus preset's inputs without sunlight.
fn venus_night() -> Inputs {
    let (_, i) = preset("venus");
    Inputs { e_solar_direct: 0.0, e_solar_up: 0.0, ..i }
}

/// The same pump transient at night (no sunlight, infrared following the air): the gases
/// run colder than by day, and the SP must still stay taut.
#[test]
fn dynamic_night_pump_then_hold_stays_taut() {
    let night = venus_night();
    let e = half_hour_then_hold(Inputs { pump_cmd: 1.0, ..night }, night, environment);
    check_excursion("pump 30 min at night, IR following the air", &e);
}

/// Venting at night (infrared following the air): the climb ends below 63 km with the SP
/// taut.
#[test]
fn dynamic_night_vent_then_hold_stays_taut() {
    let night = venus_night();
    let e = half_hour_then_hold(Inputs { vent_cmd: 1.0, ..night }, night, environment);
    check_excursion("vent 30 min at night, IR following the air", &e);
}
