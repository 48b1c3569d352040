//! The environment's own contracts: one test binary, one module per area. (The aerobot
//! flown through this environment is tested with the aerobot: aerobot-physics's
//! `tests/physics/environment_*.rs`.)

mod no_alloc;

// no_alloc counts the test's own thread (testkit's counter is per thread).
#[global_allocator]
static ALLOC: testkit::CountingAllocator = testkit::CountingAllocator;
