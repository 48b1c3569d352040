//! The launch: the thermal equilibrium of the release (docs/model.md, section 6), the
//! atmosphere and shape table of a run, and `Simulation::new`.

use super::*;

/// Largest node temperature rate [K/s] accepted as the thermal steady state (1 K in 30
/// years: the rates of the released state are zero to the integrator's resolution).
const EQUILIBRIUM_TOL: f64 = 1e-9;
/// Newton and pseudo-transient iterations of the steady solve before it gives up.
const EQUILIBRIUM_ITERATIONS: usize = 100;
/// Largest node temperature change per iteration [K], and how far the gas may settle from
/// the air [K]: a sanity bound only (a thin-air release in full sun settles 30-40 K warm);
/// the shape table's coverage is checked by evaluating each trial state.
const EQUILIBRIUM_MAX_STEP: f64 = 20.0;
const EQUILIBRIUM_GAS_SPAN: f64 = 100.0;

/// Solves `a x = b` (6 x 6, partial pivoting); `None` if `a` is singular.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for c in 0..6 {
        let piv = (c..6).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if !(a[piv][c].abs() > 1e-300) {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        let s: f64 = (r + 1..6).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

impl Ctx<'_> {
    /// Sets the six node temperatures of `y` to the steady state of the thermal network
    /// (Eqs. 12-25 with every rate zero) for the environment at time `t0`, the aerobot in
    /// `modes` with the velocity of `y` (on the ground at rest in the wind; in the air moving
    /// with it) and the pump and vent off, and the helium masses to the free-lift fill of
    /// that state (docs/model.md, "Initialization").
    ///
    /// Newton on the node rates with a finite-difference Jacobian and a backtracking line
    /// search; where Newton stalls, pseudo-transient continuation (implicit Euler steps
    /// `(I/h - J) dx = r` with a growing pseudo-time step `h`), which follows the
    /// network's own relaxation and so reaches any stable steady state.
    pub(super) fn thermal_equilibrium(
        &self,
        y: &mut [f64; N],
        atm: &AtmState,
        t0: f64,
        modes: Modes,
    ) -> Result<(), ModelError> {
        let mut held = *self.inputs;
        held.pump_cmd = 0.0;
        held.vent_cmd = 0.0;
        let ctx = Ctx { inputs: &held, ..*self };
        let t_air = atm.t;
        let base = *y;
        let state = |x: &[f64; 6]| -> Result<[f64; N], ModelError> {
            let mut yy = base;
            yy[T1..=TSP].copy_from_slice(x);
            (yy[MZP], yy[MSP]) = fill(ctx.p, ctx.fixed, atm, x[4], x[5])?;
            Ok(yy)
        };
        let rates = |x: &[f64; 6]| -> Result<[f64; 6], ModelError> {
            let e = ctx.evaluate(modes, &state(x)?, t0)?;
            let mut r = [0.0; 6];
            r.copy_from_slice(&e.dy[T1..=TSP]);
            Ok(r)
        };
        let norm = |r: &[f64; 6]| r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let admissible = |x: &[f64; 6]| {
            x.iter().all(|v| v.is_finite() && *v > 0.0)
                && x[4..].iter().all(|v| (v - t_air).abs() <= EQUILIBRIUM_GAS_SPAN)
        };

        let mut x = [t_air; 6];
        let mut r = rates(&x)?;
        let mut h = 30.0; // pseudo-time step [s] once Newton stalls
        let mut newton = true;
        for _ in 0..EQUILIBRIUM_ITERATIONS {
            if norm(&r) <= EQUILIBRIUM_TOL {
                break;
            }
            // Jacobian d(rate)/dT by forward differences; a node without film has no rate
            // (zero column) and is held at the air temperature.
            let mut jac = [[0.0; 6]; 6];
            let mut fixed_node = [false; 6];
            for k in 0..6 {
                let d = 1e-4 * x[k].abs().max(1.0);
                let mut xk = x;
                xk[k] += d;
                let rk = rates(&xk)?;
                for i in 0..6 {
                    jac[i][k] = (rk[i] - r[i]) / d;
                }
                fixed_node[k] = (0..6).all(|i| jac[i][k] == 0.0);
            }
            let mut a = jac;
            let mut b = r.map(|v| -v);
            for k in 0..6 {
                if fixed_node[k] {
                    a[k] = [0.0; 6];
                    a[k][k] = 1.0;
                    b[k] = t_air - x[k];
                } else if !newton {
                    a[k][k] -= 1.0 / h;
                }
            }
            let Some(mut dx) = solve6(a, b) else {
                if newton {
                    newton = false;
                    continue;
                }
                break;
            };
            let big = norm(&dx);
            if big > EQUILIBRIUM_MAX_STEP {
                dx = dx.map(|v| v * EQUILIBRIUM_MAX_STEP / big);
            }
            // Newton: the first of 1, 1/2, ... 1/64 of the step that lowers the largest
            // rate; pseudo-transient: the full step if the state stays admissible.
            let mut accepted = None;
            let mut lambda = 1.0;
            for _ in 0..7 {
                let xt: [f64; 6] = std::array::from_fn(|k| x[k] + lambda * dx[k]);
                if admissible(&xt) {
                    if let Ok(rt) = rates(&xt) {
                        if !newton || norm(&rt) < norm(&r) {
                            accepted = Some((xt, rt));
                            break;
                        }
                    }
                }
                if !newton {
                    break;
                }
                lambda *= 0.5;
            }
            match accepted {
                Some((xt, rt)) => {
                    x = xt;
                    r = rt;
                    if !newton {
                        h *= 2.0;
                    }
                }
                None if newton => newton = false,
                None => h *= 0.25,
            }
        }
        if !(norm(&r) <= EQUILIBRIUM_TOL) {
            let mut i = held;
            if let Some(env) = self.env {
                // What the environment gave at the launch point (its error already failed above).
                let _ =
                    write_inputs(env, (t0, base[Z], base[LAT].to_degrees(), base[LON].to_degrees()), &mut i);
            }
            let mut environment = format!(
                "E_solar_direct = {:.1} W/m2, sun_zenith = {:.2} deg, E_solar_down = {:.1} W/m2, \
                 E_solar_up = {:.1} W/m2, E_ir_up = {:.1} W/m2, E_ir_down = {:.1} W/m2, T_atm = {:.2} K",
                i.e_solar_direct,
                i.sun_zenith.to_degrees(),
                i.e_solar_down,
                i.e_solar_up,
                i.e_ir_up,
                i.e_ir_down,
                t_air
            );
            if let Some(env) = self.env {
                environment = format!("{} at t = {t0} s: {environment}", env.describe());
            }
            return Err(ModelError::NoThermalEquilibrium { environment, residual: norm(&r) });
        }
        *y = state(&x)?;
        Ok(())
    }
}

fn atmosphere_for(p: &Params, inputs: &Inputs) -> Result<Atmosphere, ModelError> {
    Ok(if p.external_atmosphere {
        Atmosphere::external(p.site.planet, p.z0, inputs.p_atm_in, inputs.t_atm_in, inputs.lapse_rate_in)?
    } else {
        Atmosphere::built_in(p.site.planet, p.site.t_offset)
    })
}

/// The design range's shape range when it covers the run's (shared by every run that varies
/// only what the design range spans, and baked into the FMU), else the run's own
/// (docs/model-shape.md, "Design range").
fn choose_range(p: &Params, atmosphere: &Atmosphere, run_range: ShapeRange) -> ShapeRange {
    match crate::design_range::shape_range(p, atmosphere) {
        Some(d) if d.covers(&run_range) => d,
        _ => run_range,
    }
}

/// The shape design and range that [`Simulation::new`] builds (or takes from the cache) its
/// table for: what `fmu-build` bakes into the FMU for a preset.
pub fn shape_table_for(params: &Params, inputs: &Inputs) -> Result<(ShapeDesign, ShapeRange), ModelError> {
    validate_params(params)?;
    let (inputs, _) = validate_inputs(inputs, params)?;
    let atmosphere = atmosphere_for(params, &inputs)?;
    let s = start(params, &atmosphere)?;
    let range = choose_range(params, &atmosphere, s.range);
    Ok((s.design, range))
}

impl Simulation {
    /// Builds the shape model and the initial state (free-lift initialization,
    /// docs/requirements.md section 4) at time `t0`, with the environment from `inputs`.
    pub fn new(params: &Params, inputs: &Inputs, t0: f64) -> Result<Self, ModelError> {
        Self::with_environment(params, inputs, t0, None)
    }

    /// As [`Simulation::new`], with the sun, flux and wind inputs from `env` (evaluated at
    /// the aerobot's own time and position in every right-hand side) when it is given.
    pub fn with_environment(
        params: &Params,
        inputs: &Inputs,
        t0: f64,
        env: Option<Arc<dyn EnvironmentModel>>,
    ) -> Result<Self, ModelError> {
        validate_params(params)?;
        if !t0.is_finite() {
            return Err(ModelError::InvalidParameter {
                name: "start time",
                value: t0,
                requirement: "must be finite",
            });
        }
        let (inputs, _) = validate_inputs(inputs, params)?;
        let p = params;
        let atmosphere = atmosphere_for(p, &inputs)?;
        // The environment at the launch point: the built-in one's at t0, else the inputs; its
        // air unless the atmosphere is external.
        let mut at_launch = inputs;
        let env_air = match env.as_deref() {
            Some(e) => Some(
                write_inputs(e, (t0, p.z0, p.lat0, p.site.lon0), &mut at_launch)
                    .map_err(RhsError::Environment)?
                    .air,
            ),
            None => None,
        };
        let atm = match env_air {
            Some(air) if !p.external_atmosphere => air,
            _ => atmosphere.at(p.z0)?,
        };
        let Start { design, mut fixed, t, m_zp, m_sp, range: run_range } = start_in(p, &atmosphere, &atm)?;
        let range = choose_range(p, &atmosphere, run_range.clone());
        // one table per geometry and films in the process (docs/model-shape.md, "cache").
        // The design range is wider than the run's: where its table cannot be built (a
        // solve at its light-load, high-density corner fails), the run's own range, which
        // depends on this run's parameters only, as the design range does.
        let shape = match ShapeModel::shared(&design, &range) {
            Err(_) if range != run_range => ShapeModel::shared(&design, &run_range)?,
            r => r?,
        };
        let shape = Arc::new(shape);
        fixed.v_max = shape.v_max();
        let mut y = [0.0; N];
        y[Z] = p.z0;
        y[LAT] = p.lat0.to_radians();
        y[LON] = p.site.lon0.to_radians();
        y[T1..=TSP].fill(t);
        (y[MZP], y[MSP]) = (m_zp, m_sp);
        // A release in the air starts moving with it (docs/model.md, "Initialization"); one on
        // the ground is held there at rest, in the wind.
        let airborne = p.z0 > p.site.z_ground;
        if airborne {
            (y[VE], y[VN]) = (at_launch.wind_east, at_launch.wind_north);
        }
        if p.thermal_init == ThermalInit::Equilibrium {
            let ctx = Ctx {
                p,
                fixed: &fixed,
                shape: &shape,
                atmosphere: &atmosphere,
                inputs: &inputs,
                env: env.as_deref(),
                memo: None,
            };
            ctx.thermal_equilibrium(&mut y, &atm, t0, Modes { on_ground: !airborne, ..Modes::default() })?;
        }
        let (m_zp, m_sp) = (y[MZP], y[MSP]);
        let mut options = Options::new(p.rtol, atol(p.rtol, m_zp, m_sp));
        options.h_max = p.h_max;
        let ode = Dopri5::with_options(t0, y, options);
        let mut sim = Simulation {
            params: p.clone(),
            fixed,
            shape,
            core: Core {
                t: t0,
                y,
                modes: Modes::default(),
                ode,
                inputs,
                atmosphere,
                flags: Flags::default(),
            },
            env,
            clock: None,
            outputs: OnceLock::new(),
            short: DEFAULT_SHORT_METHOD,
            sample: None,
            air_at: None,
        };
        let mut report = StepReport::default();
        let mut modes = Modes::default();
        {
            let ctx = sim.ctx();
            ctx.settle(&mut modes, &mut y, t0, &mut report)?;
        }
        sim.core.modes = modes;
        sim.core.y = y;
        sim.core.ode.restart(t0, y);
        sim.core.flags = sim.flags(None)?;
        sim.outputs = OnceLock::from(sim.compute_outputs()?);
        Ok(sim)
    }
}
