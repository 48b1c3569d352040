//! Ideal-gas properties of the lifting gas and the two planets' atmospheres.
//!
//! The FLOATS model (paper Section III.B) treats helium and the atmosphere as calorically
//! perfect ideal gases: `c_p` for enthalpies, `c_v` for internal energies, `k = c_p/c_v`
//! (text after Eq. 18), and `p = rho R T` for densities. The convective heat transfer
//! (Eqs. 24-25) needs the dynamic viscosity (Reynolds and Rayleigh numbers) and the
//! thermal conductivity (Nusselt number to heat transfer coefficient) as functions of
//! temperature; those laws and their sources are given with each constant below. All are
//! fitted to, and tested against, tabulated data over about 150-500 K, the range of the
//! Nevada flights (250-310 K) and the Venus cloud layer (230-370 K).

// Units are written in brackets, `[m]`, `[Pa]`: not intra-doc links.
#![allow(rustdoc::broken_intra_doc_links)]

/// Molar gas constant [J/(mol K)] (CODATA 2018, exact since the 2019 SI redefinition).
pub const R_UNIVERSAL: f64 = 8.314_462_618;

/// Temperature dependence of the transport properties of a gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transport {
    /// Power laws `mu = mu_a T^mu_n`, `k = k_a T^k_n` (T in K, SI results).
    PowerLaw { mu_a: f64, mu_n: f64, k_a: f64, k_n: f64 },
    /// Sutherland's law, `x = x0 (T/t0)^1.5 (t0 + S)/(T + S)`, with separate Sutherland
    /// constants for viscosity and conductivity (the form of White, *Viscous Fluid Flow*).
    Sutherland { t0: f64, mu0: f64, s_mu: f64, k0: f64, s_k: f64 },
    /// The US Standard Atmosphere 1976 laws for air: viscosity Eq. 51
    /// `mu = 1.458e-6 T^1.5/(T + 110.4)`, conductivity Eq. 53
    /// `k = 2.64638e-3 T^1.5/(T + 245.4 10^(-12/T))`.
    Us1976Air,
}

/// A calorically perfect ideal gas with temperature-dependent transport properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gas {
    pub name: &'static str,
    /// Specific gas constant `R = R_universal / M` [J/(kg K)].
    pub r_specific: f64,
    /// Specific heat at constant pressure [J/(kg K)], constant (calorically perfect gas).
    pub cp: f64,
    /// Viscosity and conductivity laws.
    pub transport: Transport,
}

impl Gas {
    /// Specific heat at constant volume, `c_v = c_p - R` [J/(kg K)] (ideal gas).
    pub fn cv(&self) -> f64 {
        self.cp - self.r_specific
    }

    /// Ratio of specific heats `k = c_p / c_v` (the paper's `k`, Eqs. 12-18).
    pub fn gamma(&self) -> f64 {
        self.cp / self.cv()
    }

    /// Ideal-gas density `rho = p / (R T)` [kg/m3] for `p` [Pa], `t` [K].
    pub fn density(&self, p: f64, t: f64) -> f64 {
        p / (self.r_specific * t)
    }

    /// Dynamic viscosity [Pa s] at temperature `t` [K]. Valid for about 150-500 K;
    /// `t` must be positive (callers validate their temperatures).
    pub fn viscosity(&self, t: f64) -> f64 {
        self.transport_at(t).0
    }

    /// Thermal conductivity [W/(m K)] at temperature `t` [K]. Valid for about 150-500 K;
    /// `t` must be positive.
    pub fn conductivity(&self, t: f64) -> f64 {
        self.transport_at(t).1
    }

    /// Dynamic viscosity [Pa s] and thermal conductivity [W/(m K)] at temperature `t` [K],
    /// together: the right-hand side needs both for each gas (Eqs. 24-25), and the power
    /// laws then share one `ln T` (`T^n = exp(n ln T)`, within a few ulps of `powf` at a
    /// third of its cost).
    #[inline]
    pub fn transport_at(&self, t: f64) -> (f64, f64) {
        match self.transport {
            Transport::PowerLaw { mu_a, mu_n, k_a, k_n } => {
                let ln_t = t.ln();
                (mu_a * (mu_n * ln_t).exp(), k_a * (k_n * ln_t).exp())
            }
            Transport::Sutherland { t0, mu0, s_mu, k0, s_k } => {
                (sutherland(mu0, t0, s_mu, t), sutherland(k0, t0, s_k, t))
            }
            // US 1976 Eq. 51 (beta = 1.458e-6 kg/(s m K^0.5), S = 110.4 K) and Eq. 53, its
            // 10^(-12/T) as exp(-12 ln(10)/T).
            Transport::Us1976Air => {
                let t15 = t * t.sqrt();
                (
                    1.458e-6 * t15 / (t + 110.4),
                    2.646_38e-3 * t15 / (t + 245.4 * (-12.0 * core::f64::consts::LN_10 / t).exp()),
                )
            }
        }
    }

    /// Prandtl number `Pr = mu c_p / k` at temperature `t` [K].
    pub fn prandtl(&self, t: f64) -> f64 {
        self.viscosity(t) * self.cp / self.conductivity(t)
    }
}

fn sutherland(x0: f64, t0: f64, s: f64, t: f64) -> f64 {
    let r = t / t0;
    x0 * r * r.sqrt() * (t0 + s) / (t + s)
}

/// Helium-4, the lifting gas of both balloons.
///
/// - `R = R_universal / 4.002602 g/mol` (IUPAC atomic weight) = 2077.26 J/(kg K).
/// - `c_p = 5/2 R` = 5193.2 J/(kg K): monatomic ideal gas, exact for helium at these
///   pressures and temperatures; `gamma = 5/3`.
/// - Transport: the dilute-gas correlations of H. Petersen, "The properties of helium:
///   density, specific heats, viscosity, and thermal conductivity at pressures from 1 to
///   100 bar and from room temperature to about 1800 K", Risø Report 224 (1970):
///   `mu = 3.674e-7 T^0.7` Pa s, `k = 2.682e-3 T^0.71` W/(m K) (the pressure factor
///   `(1 + 1.123e-3 P[bar])` of the conductivity is below 0.02% at balloon pressures and is
///   dropped). They reproduce the tabulated values within 1% from 200 to 500 K
///   (tests/physics/atmosphere.rs).
pub const HELIUM: Gas = Gas {
    name: "helium",
    r_specific: R_UNIVERSAL * 1.0e3 / 4.002_602,
    cp: 2.5 * R_UNIVERSAL * 1.0e3 / 4.002_602,
    transport: Transport::PowerLaw { mu_a: 3.674e-7, mu_n: 0.7, k_a: 2.682e-3, k_n: 0.71 },
};

/// Dry air as defined by the US Standard Atmosphere 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562).
///
/// - `R = R* / M0` with the standard's own `R* = 8.31432 J/(mol K)` and
///   `M0 = 28.9644 g/mol`: 287.0531 J/(kg K). (ISO 2533 states 287.05287; the two differ
///   by 7e-7 relative, far below the standard's tabulated digits. The standard's constant
///   is used so that its density column is reproduced exactly.)
/// - `c_p = 7/2 R` = 1004.7 J/(kg K), `gamma = 1.4` (the standard's value for the speed of
///   sound; tabulated dry air is 1005-1007 J/(kg K) over 200-350 K).
/// - Transport: the standard's Eqs. 51 (Sutherland viscosity) and 53 (conductivity).
pub const EARTH_AIR: Gas = Gas {
    name: "air (US 1976)",
    r_specific: 8_314.32 / 28.9644,
    cp: 3.5 * 8_314.32 / 28.9644,
    transport: Transport::Us1976Air,
};

/// The Venus atmosphere below 100 km: 96.5% CO2, 3.5% N2 by volume (VIRA, Seiff et al.
/// 1985, Adv. Space Res. 5(11):3-58).
///
/// - `R = 191.4 J/(kg K)`: the mean-atmosphere value VIRA states (M = 43.44 g/mol; the
///   mole fractions above give 43.45 g/mol).
/// - `c_p = 850 J/(kg K)`: the ideal-gas mixture at 300 K from NIST-JANAF molar heat
///   capacities (CO2 37.22, N2 29.12 J/(mol K)): 36.94 J/(mol K) / 43.45 g/mol. Over the
///   cloud layer (230-370 K) CO2's c_p varies from about 790 to 900 J/(kg K); the model
///   treats the gas as calorically perfect like the paper does.
/// - Transport: Sutherland laws for CO2 from F. M. White, *Viscous Fluid Flow* (Tables 1-2
///   and 1-3): `mu0 = 1.370e-5 Pa s`, `S = 222 K`; `k0 = 0.0146 W/(m K)`, `S = 1800 K`, at
///   `t0 = 273 K` (stated accuracy 2% over about 200-1000 K). The 3.5% N2 raises the
///   mixture's viscosity by about 0.5% and its conductivity by about 1% (Wilke's mixing
///   rule), within that accuracy, so the pure-CO2 laws are used.
pub const VENUS_CO2_N2: Gas = Gas {
    name: "Venus CO2-N2 (96.5/3.5)",
    r_specific: 191.4,
    cp: 850.0,
    transport: Transport::Sutherland { t0: 273.0, mu0: 1.370e-5, s_mu: 222.0, k0: 0.0146, s_k: 1800.0 },
};
