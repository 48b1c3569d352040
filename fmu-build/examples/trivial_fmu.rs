//! Packages the fmi2 crate's test model (a first-order lag, `src/fmi2/tests/common/lag.rs`,
//! one `exp` per step) as `<target>/bench/trivial.fmu`: the "trivial FMU" that
//! `benches/fmpy_overhead.py` runs side by side with aerobot.fmu (docs/requirements.md section 7). Both
//! go through the same FMI layer (crate `fmi2`), so the difference between them is the
//! aerobot's physics and its larger variable table.
//!
//! ```text
//! cargo build --release -p fmi2 --example lag_fmu
//! cargo run -p fmu-build --example trivial_fmu [-- LIBRARY [OUT]]
//! ```
//!
//! LIBRARY defaults to `<target>/release/examples/liblag_fmu.so`, OUT to
//! `<target>/bench/trivial.fmu`, where `<target>` is `$CARGO_TARGET_DIR` or `target/`, as for
//! `fmu-build` itself (which writes `<target>/fmu/aerobot.fmu`).

#![allow(dead_code)]

#[path = "../../src/fmi2/tests/common/lag.rs"]
mod lag;

use std::collections::BTreeMap;
use std::path::PathBuf;

use fmu_build::package::{library_extension, platform, write_fmu, FmuContents};
use model_description::{DefaultExperiment, EnumerationType, Feedthrough, ModelDescription};

/// The cdylib's file stem, which FMI 2.0 requires to be the modelIdentifier.
const MODEL_IDENTIFIER: &str = "liblag_fmu";

fn description() -> ModelDescription {
    ModelDescription {
        model_name: "lag",
        model_identifier: MODEL_IDENTIFIER,
        description: "First-order lag y' = (k u - y) / tau, solved exactly over each step \
            (the fmi2 layer's test model; benchmark reference)"
            .to_string(),
        author: "aerobot FMU project",
        version: env!("CARGO_PKG_VERSION"),
        generation_tool: concat!("aerobot fmu-build ", env!("CARGO_PKG_VERSION"), " (trivial_fmu example)"),
        guid: lag::GUID.to_string(),
        // The aerobot's default experiment: a 2-hour flight in 1 s steps.
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 7200.0,
            tolerance: 1e-6,
            step_size: 1.0,
        },
        log_categories: fmi2::log_categories::<lag::Lag>(),
        units: Vec::new(),
        enumerations: vec![EnumerationType::new(
            "Mode",
            &[("normal", 1, "gain k"), ("doubled", 2, "gain 2 k")],
        )],
        variables: lag::variables(),
        // The lag's y is its state at the communication point (solved over the step), and
        // its other outputs do not read the input either.
        feedthrough: Feedthrough::None,
    }
}

fn main() {
    let mut args = std::env::args_os().skip(1);
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build is in the workspace")
        .to_path_buf();
    let platform = platform().unwrap_or_else(|e| fail(&e));
    let target = fmu_build::cli::target_dir(&root);
    let library = args.next().map(PathBuf::from).unwrap_or_else(|| {
        target.join("release/examples").join(format!("{MODEL_IDENTIFIER}.{}", library_extension(platform)))
    });
    let out = args.next().map(PathBuf::from).unwrap_or_else(|| target.join("bench/trivial.fmu"));
    let stem = library.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    if stem != MODEL_IDENTIFIER {
        fail(&format!(
            "{}: the library's file stem must be the modelIdentifier {MODEL_IDENTIFIER}",
            library.display()
        ));
    }
    let bytes = std::fs::read(&library).unwrap_or_else(|e| {
        fail(&format!(
            "{}: {e} (build it with `cargo build --release -p fmi2 --example lag_fmu`)",
            library.display()
        ))
    });
    let contents = FmuContents {
        model_description: description(),
        binaries: std::collections::BTreeMap::from([(platform.to_string(), bytes)]),
        documentation: BTreeMap::new(),
        resources: BTreeMap::new(),
        extra: BTreeMap::new(),
    };
    let size = write_fmu(&contents, &out).unwrap_or_else(|e| fail(&e));
    println!("{} ({size} bytes) from {}", out.display(), library.display());
}

fn fail(msg: &str) -> ! {
    eprintln!("trivial_fmu: {msg}");
    std::process::exit(1)
}
