//! The integrator through its public API: one test binary, one module per area; the
//! right-hand sides several areas use are here.

mod api;
mod closed_form;
mod events;
mod no_alloc;
mod prop_linear;
mod reference;
mod serde_roundtrip;
mod short_step;

use std::convert::Infallible;

// The allocation checks count the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;

type Res = Result<(), Infallible>;

fn lorenz(_t: f64, y: &[f64; 3], dy: &mut [f64; 3]) -> Res {
    let (s, r, b) = (10.0, 28.0, 8.0 / 3.0);
    dy[0] = s * (y[1] - y[0]);
    dy[1] = y[0] * (r - y[2]) - y[1];
    dy[2] = y[0] * y[1] - b * y[2];
    Ok(())
}

/// The unit oscillator y'' = -y, with the error type `E` a test's right-hand side needs.
fn oscillator_with<E>(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Result<(), E> {
    dy[0] = y[1];
    dy[1] = -y[0];
    Ok(())
}

/// The unit oscillator, which cannot fail.
fn oscillator(t: f64, y: &[f64; 2], dy: &mut [f64; 2]) -> Res {
    oscillator_with(t, y, dy)
}
