//! `Simulation::do_step` and `Simulation::new` (docs/requirements.md section 7: "a doStep costs a few
//! microseconds", "no heap allocation in doStep"). Run with
//! `cargo bench -p aerobot-physics --bench do_step`; docs/performance.md has the numbers.
//!
//! The cruise state is the Nevada default flight advanced one hour with 1 s steps (the
//! aerobot floats near 2.4 km, film temperatures settled). Every timed iteration starts
//! from a clone of that state (`iter_batched_ref`: the clone and its drop are not timed),
//! so all samples see the same work. Two kinds of measurement:
//! - one `do_step` from the cruise state: what a single communication step costs there;
//! - 100 consecutive `do_step`s (throughput in elements = communication steps): the
//!   average over the steps that integrate and those served from the dense output of an
//!   internal step that reached past the communication point.
//!
//! The same 100-step runs for the Venus preset after one hour of 60 s steps (its default
//! experiment), with 1 s and 60 s communication steps.
//!
//! Before the timings the bench prints, without timers: the internal steps, right-hand
//! side evaluations and heap allocations per communication step (a counting global
//! allocator wraps the system one; testkit counts the bench thread's allocations, taken
//! around `do_step` calls only).

use std::hint::black_box;
use std::sync::{Arc, OnceLock};

use aerobot_physics::simulation::{Simulation, DEFAULT_SHORT_METHOD};
use aerobot_physics::{EnvironmentModel, Inputs, Params};
use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkGroup, Criterion, Throughput};
use environment_physics::Environment;

#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

/// Seconds of flight before the cruise measurements.
const CRUISE_AFTER: f64 = 3600.0;

/// The Nevada default flight after one hour of 1 s communication steps.
fn cruise() -> &'static Simulation {
    static SIM: OnceLock<Simulation> = OnceLock::new();
    SIM.get_or_init(|| {
        let inputs = Inputs::default();
        let mut sim = Simulation::new(&Params::nevada(), &inputs, 0.0).expect("Nevada defaults initialize");
        let n = CRUISE_AFTER as usize;
        for k in 1..=n {
            sim.do_step(k as f64, &inputs).unwrap_or_else(|e| panic!("do_step to {k} s: {e}"));
        }
        sim
    })
}

/// The Nevada default flight with its built-in environment (evaluated in every right-hand
/// side, as the FMU's default `environment = builtin`) after one hour of 1 s steps.
fn cruise_builtin() -> &'static Simulation {
    static SIM: OnceLock<Simulation> = OnceLock::new();
    SIM.get_or_init(|| {
        let p = Params::nevada();
        let env: Arc<dyn EnvironmentModel> = Arc::new(Environment::new(&p.site).expect("Nevada environment"));
        let inputs = Inputs::default();
        let mut sim = Simulation::with_environment(&p, &inputs, 0.0, Some(env)).expect("Nevada initializes");
        for k in 1..=CRUISE_AFTER as usize {
            sim.do_step(k as f64, &inputs).unwrap_or_else(|e| panic!("do_step to {k} s: {e}"));
        }
        sim
    })
}

/// The Venus preset's flight after one hour of 60 s steps (its default experiment's step).
fn venus_cruise() -> &'static Simulation {
    static SIM: OnceLock<Simulation> = OnceLock::new();
    SIM.get_or_init(|| {
        let (p, inputs) = venus();
        let mut sim = Simulation::new(&p, &inputs, 0.0).expect("the Venus preset initializes");
        for k in 1..=60 {
            let t = 60.0 * k as f64;
            sim.do_step(t, &inputs).unwrap_or_else(|e| panic!("Venus do_step to {t} s: {e}"));
        }
        sim
    })
}

/// The inputs of communication step `k` when the master changes one every step: the
/// direct solar irradiance drifts by 0.01 W/m2 per step (a master feeding a sun model),
/// which forces the restart from the communication point.
fn drifting(k: usize) -> Inputs {
    let mut i = Inputs::default();
    i.e_solar_direct += 0.01 * (k + 1) as f64;
    i
}

/// The Venus preset, read with the model's preset format (`aerobot_physics::preset`).
fn venus() -> (Params, Inputs) {
    let v = testkit::preset("venus", aerobot_physics::preset::Preset::from_toml).values;
    (v.params, v.inputs)
}

/// Counts over `n` consecutive communication steps of `dt` from the cruise state.
fn census(base: &Simulation, label: &str, dt: f64, n: usize, inputs: impl Fn(usize) -> Inputs) {
    let mut sim = base.clone();
    let (eval0, acc0, rej0) =
        (sim.integrator().n_eval(), sim.integrator().n_accept(), sim.integrator().n_reject());
    let mut internal = Vec::with_capacity(n);
    let mut allocations = 0u64;
    let t0 = sim.time();
    for k in 0..n {
        let u = inputs(k);
        let (report, n) = testkit::count_allocations(|| sim.do_step(t0 + (k + 1) as f64 * dt, &u));
        allocations += n;
        let report = report.expect("cruise step");
        internal.push(report.internal_steps);
    }
    let ode = sim.integrator();
    let zero = internal.iter().filter(|&&s| s == 0).count();
    let total: u32 = internal.iter().sum();
    println!(
        "{label}: {n} steps of {dt} s: internal steps per step mean {:.3} (max {}, {} of {n} served \
         from the dense output), RHS evaluations per step {:.2}, rejected internal steps {}, \
         accepted {}, final h = {:.3} s, heap allocations in do_step: {allocations}",
        total as f64 / n as f64,
        internal.iter().max().unwrap(),
        zero,
        (ode.n_eval() - eval0) as f64 / n as f64,
        ode.n_reject() - rej0,
        ode.n_accept() - acc0,
        ode.h(),
    );
}

/// Prints the state a census starts from.
fn print_state(label: &str, sim: &Simulation) {
    let o = sim.outputs();
    println!(
        "{label} state at t = {} s: z = {:.1} m, v_z = {:.4} m/s, T_ZP = {:.2} K, internal step h = {:.2} s",
        sim.time(),
        o.z,
        o.v_z,
        o.t_zp,
        sim.integrator().h()
    );
}

fn diagnostics() {
    let sim = cruise();
    print_state("cruise", sim);
    for dt in [0.1, 1.0, 10.0] {
        census(sim, "unchanged inputs", dt, (1000.0 / dt.max(1.0)) as usize, |_| Inputs::default());
    }
    census(sim, "an input changes every step", 1.0, 1000, drifting);
    let builtin = cruise_builtin();
    print_state("built-in environment", builtin);
    for dt in [1.0, 10.0] {
        census(builtin, "built-in environment", dt, 1000, |_| Inputs::default());
    }
    let venus = venus_cruise();
    let held = *venus.inputs();
    print_state("Venus", venus);
    for dt in [1.0, 60.0] {
        census(venus, "Venus, unchanged inputs", dt, 1000, |_| held);
    }
}

fn do_step(c: &mut Criterion) {
    diagnostics();
    let base = cruise();
    let t0 = base.time();
    let inputs = Inputs::default();

    let mut single = c.benchmark_group("do_step from the cruise state");
    for dt in [0.1, 1.0, 10.0] {
        single.bench_function(format!("dt = {dt} s, inputs unchanged"), |b| {
            b.iter_batched_ref(
                || base.clone(),
                |sim| black_box(sim.do_step(black_box(t0 + dt), &inputs).unwrap()),
                BatchSize::LargeInput,
            )
        });
    }
    let changed = drifting(0);
    single.bench_function("dt = 1 s, an input changed (restart)", |b| {
        b.iter_batched_ref(
            || base.clone(),
            |sim| black_box(sim.do_step(black_box(t0 + 1.0), &changed).unwrap()),
            BatchSize::LargeInput,
        )
    });
    single.finish();

    let held = vec![inputs; RUN];
    let mut run = consecutive_group(c, "100 consecutive do_steps from the cruise state");
    for dt in [0.1, 1.0, 10.0] {
        consecutive(&mut run, format!("dt = {dt} s, inputs unchanged"), base, dt, &held);
    }
    let schedule: Vec<Inputs> = (0..RUN).map(drifting).collect();
    consecutive(&mut run, "dt = 1 s, an input changes every step".into(), base, 1.0, &schedule);
    run.finish();

    let builtin = cruise_builtin();
    let mut g =
        consecutive_group(c, "100 consecutive do_steps, Nevada with the built-in environment after 1 h");
    for dt in [1.0, 10.0] {
        consecutive(&mut g, format!("dt = {dt} s"), builtin, dt, &held);
    }
    g.finish();

    let venus = venus_cruise();
    let held = vec![*venus.inputs(); RUN];
    let mut g = consecutive_group(c, "100 consecutive do_steps, Venus after 1 h");
    for dt in [1.0, 60.0] {
        consecutive(&mut g, format!("dt = {dt} s, inputs unchanged"), venus, dt, &held);
    }
    g.finish();
}

/// Communication steps per iteration of the consecutive-step benches.
const RUN: usize = 100;

/// A group of `RUN`-step benches, its throughput counted in communication steps.
fn consecutive_group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(RUN as u64));
    g
}

/// Times consecutive `do_step`s of `dt` from a fresh clone of `base` (not timed), step k
/// with `schedule[k]`.
fn consecutive(
    g: &mut BenchmarkGroup<'_, WallTime>,
    label: String,
    base: &Simulation,
    dt: f64,
    schedule: &[Inputs],
) {
    let t0 = base.time();
    g.bench_function(label, |b| {
        b.iter_batched_ref(
            || base.clone(),
            |sim| {
                for (k, u) in schedule.iter().enumerate() {
                    black_box(sim.do_step(t0 + (k + 1) as f64 * dt, u).unwrap());
                }
            },
            BatchSize::LargeInput,
        )
    });
}

/// `E_ir_down` of `held` alternately times 1.001 and its value (the coupled case of
/// docs/performance.md, "Through the C ABI").
fn alternating(held: &Inputs, k: usize) -> Inputs {
    Inputs { e_ir_down: if k.is_multiple_of(2) { held.e_ir_down * 1.001 } else { held.e_ir_down }, ..*held }
}

/// The FMU's step (`Simulation::step_to`: outputs only when read) in cruise, 100
/// consecutive steps of 1 s, inputs held and one changing every step, outputs read or not,
/// with the default short steps after an input change and with DOPRI5 steps only (the
/// stepping without the short step), for Nevada (environment from the inputs) and Venus.
fn step_to(c: &mut Criterion) {
    let cases: [(&str, &'static Simulation); 2] = [("Nevada", cruise()), ("Venus", venus_cruise())];
    let mut g = consecutive_group(c, "step_to, 100 consecutive steps of 1 s in cruise");
    for (preset, base) in cases {
        let (t0, held) = (base.time(), *base.inputs());
        let schedule: Vec<Inputs> = (0..RUN).map(|k| alternating(&held, k)).collect();
        for (method, short) in [("short steps", DEFAULT_SHORT_METHOD), ("DOPRI5 only", None)] {
            for changing in [false, true] {
                for read in [false, true] {
                    if !changing && short.is_none() {
                        continue; // the same as with short steps: they act only after a change
                    }
                    let label = format!(
                        "{preset}, {}, {}{}",
                        if changing { "E_ir_down changing every step" } else { "inputs held" },
                        method,
                        if read { ", outputs read" } else { "" }
                    );
                    g.bench_function(label, |b| {
                        b.iter_batched_ref(
                            || {
                                let mut sim = base.clone();
                                sim.set_short_method(short);
                                sim
                            },
                            |sim| {
                                for k in 0..RUN {
                                    let u = if changing { &schedule[k] } else { &held };
                                    black_box(sim.step_to(t0 + (k + 1) as f64, u).unwrap());
                                    if read {
                                        black_box(sim.try_outputs().unwrap());
                                    }
                                }
                            },
                            BatchSize::LargeInput,
                        )
                    });
                }
            }
        }
    }
    g.finish();
}

fn new(c: &mut Criterion) {
    let mut g = c.benchmark_group("Simulation::new");
    g.sample_size(10);
    let nevada = Params::nevada();
    let inputs = Inputs::default();
    g.bench_function("Nevada", |b| b.iter(|| black_box(Simulation::new(&nevada, &inputs, 0.0).unwrap())));
    let air = Params { thermal_init: aerobot_physics::ThermalInit::Air, ..Params::nevada() };
    g.bench_function("Nevada, nodes at the air temperature", |b| {
        b.iter(|| black_box(Simulation::new(&air, &inputs, 0.0).unwrap()))
    });
    let env: Arc<dyn EnvironmentModel> =
        Arc::new(Environment::new(&nevada.site).expect("Nevada environment"));
    g.bench_function("Nevada, built-in environment", |b| {
        b.iter(|| {
            black_box(Simulation::with_environment(&nevada, &inputs, 0.0, Some(Arc::clone(&env))).unwrap())
        })
    });
    let (venus_p, venus_i) = venus();
    g.bench_function("Venus", |b| b.iter(|| black_box(Simulation::new(&venus_p, &venus_i, 0.0).unwrap())));
    g.finish();
}

criterion_group!(benches, do_step, step_to, new);
criterion_main!(benches);
