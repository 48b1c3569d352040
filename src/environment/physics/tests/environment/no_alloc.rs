//! `Environment::sample` allocates nothing, on either planet
//! and on the error path. The counting global allocator (main.rs) counts the allocations
//! of the test's own thread (the test harness's main thread allocates now and then while
//! the test runs, e.g. under load: 4 such allocations were seen once with a process-wide
//! count).

use environment_physics::{Environment, Params};

#[test]
fn sample_does_not_allocate() {
    let earth = Environment::new(&Params::nevada()).unwrap();
    let venus = Environment::new(&Params::venus()).unwrap();
    let mut sum = 0.0;
    testkit::assert_counting();
    let ((), n) = testkit::count_allocations(|| {
        for k in 0..2000 {
            let t = k as f64 * 97.0;
            let s = earth.sample(t, 1300.0 + k as f64, 40.87, -119.06).unwrap();
            sum += s.e_solar_direct + s.e_ir_up;
            let s = venus.sample(t * 400.0, 52_000.0 + 5.0 * k as f64, 5.0, -0.1 * k as f64).unwrap();
            sum += s.e_solar_direct + s.e_ir_up;
            assert!(earth.sample(t, f64::NAN, 0.0, 0.0).is_err());
            assert!(venus.sample(t, 1.0e6, 0.0, 0.0).is_err());
        }
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "{n} allocations in 8000 samples");
}
