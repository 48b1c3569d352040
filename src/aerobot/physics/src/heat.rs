//! Heat transfer to the six thermal nodes, paper Eqs. 20-25.
//!
//! Nodes (paper Fig. 8, docs/requirements.md section 3): 1 the bottom, where the ZP film lies on the SP
//! (outer face ZP film to the atmosphere, inner face SP film to the SP gas); 2 the SP film
//! inside the ZP gas (inner face to the SP gas, outer face to the ZP gas); 3 the ZP side
//! from the end of node 1 up to the widest radius; 4 the ZP film above the widest radius.
//! Gas nodes: ZP gas, SP gas. Every heat flow is positive *into* the node it is booked on.
//!
//! All functions are pure, take plain numbers in SI units and allocate nothing. A zero
//! emissivity, absorptivity, area or view factor means "no exchange", never a division by
//! zero.

use crate::vars::ExternalConvection;

/// Stefan-Boltzmann constant [W/(m2 K4)] (crate `planet`).
pub use planet::SIGMA;

/// Reynolds number of the paper's laminar-turbulent switch in Eq. 25.
pub const RE_CRITICAL: f64 = 5.38e5;

/// Half-width of the band (relative, in Re) over which the factor-2 jump of the forced
/// Nusselt number at `RE_CRITICAL` is blended (a jump in the right-hand side makes an
/// error-controlled integrator reject steps; see docs/model.md).
pub const RE_BLEND: f64 = 0.05;

/// Environmental irradiances (the FMU inputs) and the sun's position.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Irradiance {
    /// Direct solar irradiance, normal to the beam [W/m2].
    pub solar_direct: f64,
    /// Upwelling (ground-reflected) solar [W/m2].
    pub solar_up: f64,
    /// Diffuse downwelling solar on a horizontal surface [W/m2] (sky light).
    pub solar_down: f64,
    /// Upwelling infrared (ground) [W/m2].
    pub ir_up: f64,
    /// Downwelling infrared (sky) [W/m2].
    pub ir_down: f64,
    /// Cosine and sine of the solar zenith angle (the beam's geometry, Eq. 21), kept
    /// instead of the angle so that a caller whose sun holds over a step computes them
    /// once ([`Irradiance::sun_trig`]).
    pub cos_zenith: f64,
    pub sin_zenith: f64,
}

impl Irradiance {
    /// `(cos, sin)` of the solar zenith angle `zenith` [rad], as the fields want them.
    pub fn sun_trig(zenith: f64) -> (f64, f64) {
        (zenith.cos(), zenith.sin())
    }

    /// This irradiance with the sun at `zenith` [rad].
    pub fn with_zenith(self, zenith: f64) -> Self {
        let (cos_zenith, sin_zenith) = Self::sun_trig(zenith);
        Self { cos_zenith, sin_zenith, ..self }
    }
}

/// Solar heat absorbed by the envelope nodes [W], paper Eq. 21 (index 0..3 = nodes 1..4).
///
/// The balloon is a cylinder over a flat diffuse ground under a point sun: node 1 (bottom)
/// sees the upwelling solar over its full area, node 3 (side) half the upwelling and
/// `1/pi` of the direct beam times `sin(theta_sun)`, node 4 (top) the direct beam times
/// `cos(theta_sun)`. The direct beam is zero with the sun at or below the horizon
/// (`cos(theta_sun) <= 0`). The diffuse downwelling solar `solar_down` heats the top in
/// full and the side at half, the rule the paper applies to the upwelling flux (mirrored).
/// Node 2 lies inside the ZP and receives no solar. All outer faces are ZP film,
/// absorptivity `alpha`.
pub fn solar(alpha: f64, area: &[f64; 4], e: &Irradiance) -> [f64; 4] {
    let cos_z = e.cos_zenith;
    let (direct_top, direct_side) =
        if cos_z > 0.0 { (e.solar_direct * cos_z, e.solar_direct * e.sin_zenith.abs()) } else { (0.0, 0.0) };
    [
        alpha * area[0] * e.solar_up,
        0.0,
        alpha * area[2] * (0.5 * (e.solar_up + e.solar_down) + direct_side / std::f64::consts::PI),
        alpha * area[3] * (direct_top + e.solar_down),
    ]
}

/// Net external infrared into the envelope nodes [W], paper Eq. 22: absorbed
/// environmental infrared minus the node's own emission `eps A sigma T^4` (index 0..3 =
/// nodes 1..4). Node 1 sees the ground, node 3 half ground and half sky, node 4 the sky;
/// node 2 is inside the ZP. The outer faces are ZP film, emissivity `eps`.
pub fn ir_external(eps: f64, area: &[f64; 4], t: &[f64; 4], e: &Irradiance) -> [f64; 4] {
    let out = |i: usize| eps * area[i] * SIGMA * t[i].powi(4);
    [
        eps * area[0] * e.ir_up - out(0),
        0.0,
        eps * area[2] * 0.5 * (e.ir_up + e.ir_down) - out(2),
        eps * area[3] * e.ir_down - out(3),
    ]
}

/// Radiative exchange conductance between two grey diffuse surfaces [W/K4], paper Eq. 24:
/// `G = sigma / ((1-e_i)/(e_i A_i) + 1/(f_ij A_i) + (1-e_j)/(e_j A_j))`, so that
/// `q_i->j = G (T_i^4 - T_j^4)`. Zero when either emissivity, either area or the view
/// factor is zero (one of the resistances is infinite).
pub fn ir_conductance(eps_i: f64, a_i: f64, eps_j: f64, a_j: f64, f_ij: f64) -> f64 {
    if eps_i <= 0.0 || eps_j <= 0.0 || a_i <= 0.0 || a_j <= 0.0 || f_ij <= 0.0 {
        return 0.0;
    }
    let r = (1.0 - eps_i) / (eps_i * a_i) + 1.0 / (f_ij * a_i) + (1.0 - eps_j) / (eps_j * a_j);
    SIGMA / r
}

/// Conductance for the infrared exchange between a wall of area `a` and the gas it bounds
/// [W/K4]. Helium is transparent in the infrared (gas emissivity default 0: no exchange).
/// For a non-zero gas emissivity `eps_gas` the gas is treated as a grey surface facing the
/// whole wall (Eq. 24 with `f = 1` and `A_gas = A_wall`: `sigma A / (1/e_w + 1/e_g - 1)`),
/// a first-order coupling that does not reduce the wall-to-wall exchange (docs/model.md).
pub fn ir_gas_conductance(eps_wall: f64, eps_gas: f64, a: f64) -> f64 {
    ir_conductance(eps_wall, a, eps_gas, a, 1.0)
}

/// Interior infrared view factors (paper Eq. 24 needs them; the paper does not give them).
///
/// SP enclosure (the sphere, bounded by the inner faces of nodes 1 and 2): for a sphere
/// every surface element sees every other in proportion to its area, so
/// `f_1->2 = A2/(A1+A2)`, `f_2->1 = A1/(A1+A2)`.
///
/// ZP enclosure (bounded by the outer face of node 2 and the inner faces of nodes 3, 4):
/// node 2 is convex (`f_2->2 = 0`) and sees 3 and 4 in proportion to their areas;
/// `f_3->2`, `f_4->2` follow by reciprocity (`A_i f_ij = A_j f_ji`), and the remainder
/// `1 - f_3->2` of node 3 (equally of node 4) is split between nodes 3 and 4 by area
/// fraction, which keeps reciprocity between 3 and 4 and every row summing to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ViewFactors {
    pub f12: f64,
    pub f21: f64,
    pub f23: f64,
    pub f24: f64,
    pub f32: f64,
    pub f33: f64,
    pub f34: f64,
    pub f42: f64,
    pub f43: f64,
    pub f44: f64,
}

/// The interior view factors for node areas `area` (index 0..3 = nodes 1..4).
pub fn view_factors(area: &[f64; 4]) -> ViewFactors {
    let [a1, a2, a3, a4] = *area;
    let mut v = ViewFactors::default();
    let sp = a1 + a2;
    if sp > 0.0 {
        v.f12 = a2 / sp;
        v.f21 = a1 / sp;
    }
    let side = a3 + a4;
    if side > 0.0 {
        v.f23 = a3 / side;
        v.f24 = a4 / side;
        // Reciprocity: A3 f32 = A2 f23 = A2 A3/(A3+A4). A convex body inside an enclosure is
        // smaller than it, so this is below 1; the clamp only guards degenerate input.
        let f_to_2 = (a2 / side).min(1.0);
        v.f32 = f_to_2;
        v.f42 = f_to_2;
        let rest = 1.0 - f_to_2;
        v.f33 = rest * a3 / side;
        v.f34 = rest * a4 / side;
        v.f43 = rest * a3 / side;
        v.f44 = rest * a4 / side;
    }
    v
}

/// Gas properties needed for a Nusselt correlation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GasProps {
    /// Temperature [K] (the bulk temperature at which the properties are evaluated).
    pub t: f64,
    /// Density [kg/m3].
    pub rho: f64,
    /// Dynamic viscosity [Pa s].
    pub mu: f64,
    /// Thermal conductivity [W/(m K)].
    pub k: f64,
    /// Specific heat at constant pressure [J/(kg K)].
    pub cp: f64,
}

/// Rayleigh number `g beta |dT| L^3 / (nu alpha)` with the ideal-gas expansion coefficient
/// `beta = 1/T`: `Ra = g |dT| L^3 rho^2 cp / (T mu k)`.
pub fn rayleigh(g: f64, dt: f64, l: f64, p: &GasProps) -> f64 {
    if l <= 0.0 || p.mu <= 0.0 || p.k <= 0.0 || p.t <= 0.0 {
        return 0.0;
    }
    g * dt.abs() * l * l * l * p.rho * p.rho * p.cp / (p.t * p.mu * p.k)
}

/// Temperature difference below which `|dT|` in the natural-convection Rayleigh number is
/// rounded off [K] (see [`h_natural`]).
pub const DT_FLOOR: f64 = 0.01;

/// Reynolds number `rho v L / mu`.
pub fn reynolds(rho: f64, v: f64, l: f64, mu: f64) -> f64 {
    if mu <= 0.0 {
        return 0.0;
    }
    rho * v.abs() * l.max(0.0) / mu
}

/// Natural convection Nusselt number of a sphere, paper Eq. 25: `2 + 0.6 Ra^(1/4)`.
///
/// The laminar sphere law. The model uses it inside the envelopes (helium, Ra 1e8-1e9,
/// where it is within 20 % of [`nusselt_churchill`]); outside, at the envelope's Ra
/// 1e10-1e12, the full-range [`nusselt_churchill`] takes its place (docs/model.md,
/// "Convection, Eq. 25").
pub fn nusselt_natural(ra: f64) -> f64 {
    // x^(1/4) as two square roots: a few instructions against a hundred for `powf`, within
    // an ulp or two of it (the right-hand side makes up to eight per evaluation).
    2.0 + 0.6 * ra.max(0.0).sqrt().sqrt()
}

/// Prandtl number `mu cp / k` (0 for a gas without conductivity).
pub fn prandtl(p: &GasProps) -> f64 {
    if p.k <= 0.0 {
        return 0.0;
    }
    p.mu * p.cp / p.k
}

/// The Prandtl-number factors of Churchill's full-range free-convection law for a sphere,
/// [`nusselt_churchill`]: `psi = 1 + (0.469/Pr)^(9/16)` enters as `0.589 / psi^(4/9)` and
/// `7.44e-8 / psi^(16/9)`. They depend on the gas and its temperature only, so a caller
/// evaluating several nodes in the same air computes them once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChurchillSphere {
    /// `0.589 / psi^(4/9)`: the laminar (Ra^(1/4)) coefficient.
    pub laminar: f64,
    /// `7.44e-8 / psi^(16/9)`: sets the Ra where the turbulent Ra^(1/3) branch takes over.
    pub turbulent: f64,
}

impl ChurchillSphere {
    /// The factors for Prandtl number `pr` (a non-positive `pr` gives no convection
    /// beyond conduction, `Nu = 2`).
    pub fn new(pr: f64) -> Self {
        if pr <= 0.0 {
            return Self { laminar: 0.0, turbulent: 0.0 };
        }
        let psi = 1.0 + (0.469 / pr).powf(9.0 / 16.0);
        Self { laminar: 0.589 / psi.powf(4.0 / 9.0), turbulent: 7.44e-8 / psi.powf(16.0 / 9.0) }
    }

    /// `Nu = 2 + laminar Ra^(1/4) (1 + turbulent Ra)^(1/12)`.
    pub fn nusselt(&self, ra: f64) -> f64 {
        let ra = ra.max(0.0);
        // x^(1/4) as two square roots and x^(1/12) as the cube root of that (cheaper than
        // `powf`, within an ulp or two of it).
        let quarter = |x: f64| x.sqrt().sqrt();
        2.0 + self.laminar * quarter(ra) * quarter(1.0 + self.turbulent * ra).cbrt()
    }
}

/// Free convection Nusselt number of an isothermal sphere over the whole range of Ra,
/// S. W. Churchill, "Free convection around immersed bodies", Heat Exchanger Design
/// Handbook, section 2.5.7 (Hemisphere, 1983):
///
/// `Nu = 2 + 0.589 Ra^(1/4) / psi^(4/9) * (1 + 7.44e-8 Ra / psi^(16/9))^(1/12)`,
/// `psi = 1 + (0.469/Pr)^(9/16)`, Nu and Ra on the diameter.
///
/// It goes to 2 (conduction) as `Ra -> 0`, follows the laminar `Ra^(1/4)` law (Incropera's
/// `2 + 0.589 Ra^(1/4) / psi^(4/9)`, Ra below about 1e9) and turns to the turbulent
/// `Ra^(1/3)` above, with a smooth transition; the handbook gives it up to Ra 1e13. The
/// external convection of the envelope (Ra 1e10-1e12 on Earth and Venus) is in the
/// turbulent part, where the laminar law of paper Eq. 25 falls short by a factor 1.2-2.2.
pub fn nusselt_churchill(ra: f64, pr: f64) -> f64 {
    ChurchillSphere::new(pr).nusselt(ra)
}

/// Forced convection Nusselt number, paper Eq. 25: `0.37 Re^0.6` up to `Re = 5.38e5` and
/// `0.74 Re^0.6` above. The factor-2 jump is blended with a smoothstep over
/// `Re = 5.38e5 (1 +- 0.05)`, so the relation is C1 (the paper's values outside the band).
pub fn nusselt_forced(re: f64) -> f64 {
    let re = re.max(0.0);
    let lo = RE_CRITICAL * (1.0 - RE_BLEND);
    let hi = RE_CRITICAL * (1.0 + RE_BLEND);
    let factor = if re <= lo {
        1.0
    } else if re >= hi {
        2.0
    } else {
        let x = (re - lo) / (hi - lo);
        1.0 + x * x * (3.0 - 2.0 * x)
    };
    0.37 * factor * re.powf(0.6)
}

/// Natural convection coefficient [W/(m2 K)] between a gas and a wall `dt` warmer or
/// colder, characteristic length `l`: `Nu_natural k / l`, with `|dT|` in the Rayleigh
/// number taken as `sqrt(dT^2 + DT_FLOOR^2)`.
///
/// The heat flow `h dT` goes as `dT |dT|^(1/4)`, whose second derivative is infinite at
/// `dT = 0`; gas and wall temperatures cross each other all the time, and the rounding
/// keeps the right-hand side smooth for the integrator. It changes the heat flow by less
/// than 1e-4 W/m2 (only `|dT|` below about 0.05 K is affected).
pub fn h_natural(g: f64, dt: f64, l: f64, p: &GasProps) -> f64 {
    if l <= 0.0 {
        return 0.0;
    }
    nusselt_natural(rayleigh_rounded(g, dt, l, p)) * p.k / l
}

/// The Rayleigh number with `|dT|` rounded off as `sqrt(dT^2 + DT_FLOOR^2)` (see
/// [`h_natural`]).
fn rayleigh_rounded(g: f64, dt: f64, l: f64, p: &GasProps) -> f64 {
    // sqrt(dT^2 + floor^2) directly: no overflow or underflow to guard against here, so
    // `hypot`'s care is not needed (a tenth of its cost).
    rayleigh(g, (dt * dt + DT_FLOOR * DT_FLOOR).sqrt(), l, p)
}

/// External natural convection coefficient [W/(m2 K)] of the envelope in the air, a wall
/// `dt` warmer or colder than the air, length `l`: Churchill's full-range sphere law
/// ([`nusselt_churchill`]) with the Prandtl factors `churchill` of the air, `Nu k / l`,
/// with `|dT|` rounded off as in [`h_natural`].
pub fn h_natural_external(g: f64, dt: f64, l: f64, p: &GasProps, churchill: &ChurchillSphere) -> f64 {
    if l <= 0.0 {
        return 0.0;
    }
    churchill.nusselt(rayleigh_rounded(g, dt, l, p)) * p.k / l
}

/// Reynolds number below which the forced relation is regularised (see [`h_forced`]).
pub const RE_FLOOR: f64 = 1.0e3;

/// Forced convection coefficient [W/(m2 K)] for a relative air speed `v`, length `l`:
/// `Nu_forced(Re_eff) k / l` with `Re_eff = sqrt(Re^2 + RE_FLOOR^2)`.
///
/// `Re^0.6` has an infinite slope at `Re = 0`; a floating balloon bobs through zero
/// relative speed, and a right-hand side that is not Lipschitz there defeats the
/// integrator's error control (results then depend on the step sequence at the 1e-3 K
/// level). The floor `Re = 1000` (0.004 m/s for the Nevada balloon at 1 kg/m3) changes
/// the coefficient by less than 1 % above `Re = 7000` and leaves at rest a floor of
/// `0.37 * 1000^0.6 k / l`, about 0.1 W/(m2 K), against the 2-3 W/(m2 K) of a climb
/// (docs/model.md).
pub fn h_forced(v: f64, l: f64, p: &GasProps) -> f64 {
    if l <= 0.0 {
        return 0.0;
    }
    let re = reynolds(p.rho, v, l, p.mu);
    nusselt_forced((re * re + RE_FLOOR * RE_FLOOR).sqrt()) * p.k / l
}

/// Everything the heat balance needs at one instant.
#[derive(Clone, Copy, Debug)]
pub struct HeatInput {
    /// Node areas [m2], index 0..3 = nodes 1..4.
    pub area: [f64; 4],
    /// Temperatures [K]: T1, T2, T3, T4, T_ZP, T_SP.
    pub t: [f64; 6],
    pub irradiance: Irradiance,
    /// ZP film solar absorptivity and infrared emissivity (both faces), SP film emissivity
    /// (both faces), gas infrared emissivity.
    pub alpha_zp: f64,
    pub eps_zp: f64,
    pub eps_sp: f64,
    pub eps_gas: f64,
    /// Atmosphere properties at the balloon (its `t` is the air temperature).
    pub atm: GasProps,
    pub zp_gas: GasProps,
    pub sp_gas: GasProps,
    /// Characteristic lengths [m]: outer (external convection), ZP gas, SP gas
    /// (internal natural convection).
    pub l_outer: f64,
    pub l_zp: f64,
    pub l_sp: f64,
    /// Air speed relative to the balloon [m/s] (3D magnitude of v - wind).
    pub v_rel: f64,
    /// Local gravity [m/s2] (buoyancy in the Rayleigh number).
    pub g: f64,
    /// Multiplies every convective coefficient.
    pub convection_scale: f64,
    pub external: ExternalConvection,
}

/// Net heat flow into each node [W]: T1..T4, ZP gas, SP gas (paper Eqs. 19-20).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeatFlows {
    pub q: [f64; 6],
    /// Total solar absorbed [W] (diagnostic).
    pub solar: f64,
    /// The outside films of the envelope nodes ([`external_films`]).
    pub external: [ExternalFilm; 4],
}

/// The outside (atmosphere to envelope) convection of one envelope node.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExternalFilm {
    /// Convective coefficient [W/(m2 K)], `convection_scale` included.
    pub h: f64,
    /// Rayleigh number of the air on the outer length with the node's `|T_air - T_node|`
    /// (not rounded off).
    pub ra: f64,
    /// Reynolds number of the relative air speed on the outer length (without the
    /// regularisation floor of [`h_forced`]).
    pub re: f64,
}

/// The outside films of the envelope nodes (index 0..3 = nodes 1..4; node 2 lies inside
/// the ZP and keeps the default, all zero).
///
/// `ExternalConvection::Forced` is paper Eq. 25, [`h_forced`]. `ExternalConvection::Max`
/// takes per node the larger of that and Churchill's full-range natural convection
/// ([`h_natural_external`]): the Eq. 25 sphere law `2 + 0.6 Ra^(1/4)` is a laminar law and
/// the envelope's outside Ra is 1e10-1e12 (docs/model.md, "Convection, Eq. 25").
pub fn external_films(h: &HeatInput) -> [ExternalFilm; 4] {
    let scale = h.convection_scale.max(0.0);
    let h_f = h_forced(h.v_rel, h.l_outer, &h.atm);
    let re = reynolds(h.atm.rho, h.v_rel, h.l_outer, h.atm.mu);
    let churchill = match h.external {
        ExternalConvection::Forced => None,
        ExternalConvection::Max => Some(ChurchillSphere::new(prandtl(&h.atm))),
    };
    let mut films = [ExternalFilm::default(); 4];
    for i in [0usize, 2, 3] {
        let dt = h.atm.t - h.t[i];
        let coef = match &churchill {
            None => h_f,
            // Plain max: a kink, not a jump; the integrator handles it (docs/model.md).
            Some(c) => h_f.max(h_natural_external(h.g, dt, h.l_outer, &h.atm, c)),
        };
        films[i] = ExternalFilm { h: scale * coef, ra: rayleigh(h.g, dt, h.l_outer, &h.atm), re };
    }
    films
}

/// The heat balance of paper Eqs. 19-25.
pub fn heat_flows(h: &HeatInput) -> HeatFlows {
    let a = h.area;
    let [t1, t2, t3, t4, _, _] = h.t;
    let mut q = [0.0; 6];

    // Eq. 21 and Eq. 22: the outer faces (nodes 1, 3, 4).
    let qs = solar(h.alpha_zp, &a, &h.irradiance);
    let qi = ir_external(h.eps_zp, &a, &[t1, t2, t3, t4], &h.irradiance);
    for i in 0..4 {
        q[i] += qs[i] + qi[i];
    }

    // Eq. 24, interior surfaces: node 1 <-> 2 inside the SP sphere (SP film faces),
    // 2 <-> 3, 2 <-> 4, 3 <-> 4 inside the ZP (SP film outer face, ZP film inner face).
    let vf = view_factors(&a);
    let t4p = |t: f64| t * t * t * t;
    let mut exchange = |i: usize, j: usize, g: f64| {
        let flow = g * (t4p(h.t[i]) - t4p(h.t[j]));
        q[i] -= flow;
        q[j] += flow;
    };
    exchange(0, 1, ir_conductance(h.eps_sp, a[0], h.eps_sp, a[1], vf.f12));
    exchange(1, 2, ir_conductance(h.eps_sp, a[1], h.eps_zp, a[2], vf.f23));
    exchange(1, 3, ir_conductance(h.eps_sp, a[1], h.eps_zp, a[3], vf.f24));
    exchange(2, 3, ir_conductance(h.eps_zp, a[2], h.eps_zp, a[3], vf.f34));
    // Gas infrared (Eq. 20 terms i -> ZP, i -> SP), zero for transparent helium.
    if h.eps_gas > 0.0 {
        exchange(0, 5, ir_gas_conductance(h.eps_sp, h.eps_gas, a[0]));
        exchange(1, 5, ir_gas_conductance(h.eps_sp, h.eps_gas, a[1]));
        exchange(1, 4, ir_gas_conductance(h.eps_sp, h.eps_gas, a[1]));
        exchange(2, 4, ir_gas_conductance(h.eps_zp, h.eps_gas, a[2]));
        exchange(3, 4, ir_gas_conductance(h.eps_zp, h.eps_gas, a[3]));
    }

    // Eq. 25, convection. Internal: natural convection of each gas to its walls.
    let scale = h.convection_scale.max(0.0);
    let external = external_films(h);
    if scale > 0.0 {
        let mut convect = |gas: usize, wall: usize, props: &GasProps, l: f64| {
            let dt = h.t[gas] - h.t[wall];
            let flow = scale * h_natural(h.g, dt, l, props) * a[wall] * dt;
            q[gas] -= flow;
            q[wall] += flow;
        };
        convect(5, 0, &h.sp_gas, h.l_sp);
        convect(5, 1, &h.sp_gas, h.l_sp);
        convect(4, 1, &h.zp_gas, h.l_zp);
        convect(4, 2, &h.zp_gas, h.l_zp);
        convect(4, 3, &h.zp_gas, h.l_zp);
        // External: the atmosphere to the outer faces (nodes 1, 3, 4).
        for i in [0usize, 2, 3] {
            q[i] += external[i].h * a[i] * (h.atm.t - h.t[i]);
        }
    }
    HeatFlows { q, solar: qs.iter().sum(), external }
}

#[cfg(test)]
mod tests;
