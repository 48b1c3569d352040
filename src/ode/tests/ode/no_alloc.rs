//! No heap allocation in any integrator call: the counting global allocator (main.rs)
//! observes this thread while the integrator runs (including error paths).

use ode::{Dopri5, IntegratorError, Options};
use testkit::count_allocations;

#[test]
fn the_counter_sees_allocations() {
    testkit::assert_counting();
}

#[test]
fn no_allocation_in_any_call() {
    const N: usize = 15;
    let mut f = |t: f64, y: &[f64; N], dy: &mut [f64; N]| -> Result<(), &'static str> {
        if t > 50.0 {
            return Err("t > 50");
        }
        for i in 0..N {
            dy[i] = -0.1 * (i as f64 + 1.0) * y[i] + (t + y[(i + 1) % N]).sin();
        }
        Ok(())
    };
    let (_, n) = count_allocations(|| {
        let mut o = Options::<N>::scalar(1e-8, 1e-10);
        o.max_steps_per_call = 1_000_000;
        let mut d = Dopri5::with_options(0.0, [1.0; N], o);
        for k in 1..=100 {
            d.integrate_to(&mut f, 0.1 * k as f64).unwrap();
        }
        d.step(&mut f, f64::INFINITY).unwrap();
        let tm = 0.5 * (d.t() + d.t_prev());
        let _ = d.dense(tm);
        let _ = d.try_dense(-1.0);
        d.cut(tm).unwrap();
        d.restart(d.t(), *d.y());
        let err = d.integrate_to(&mut f, 100.0).unwrap_err();
        assert!(matches!(err, IntegratorError::Rhs { .. }));
        let _ = d.step(&mut f, -1.0);
        let c = d.clone();
        c.t()
    });
    assert_eq!(n, 0, "{n} heap allocations");
}
