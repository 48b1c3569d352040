//! fmu-build: archive contents, reproducibility and the command line, with a stand-in
//! library (bytes that name every FMI symbol), so the tests do not need the cdylib.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use aerobot_variables as aerobot;
use fmu_build::aerobot::contents;
use fmu_build::cli::{parse_args, run, Options};
use fmu_build::package::{archive_files, missing_symbols, zip_bytes, REQUIRED_SYMBOLS};
use fmu_build::references::Document;

fn fake_library() -> Vec<u8> {
    // A 64-bit little-endian ELF header with no sections (so no symbol versions needed),
    // then the names.
    let mut lib = b"\x7fELF\x02\x01\x01".to_vec();
    lib.resize(64, 0);
    for s in REQUIRED_SYMBOLS {
        lib.extend_from_slice(s.as_bytes());
        lib.push(0);
    }
    lib
}

fn linux64(lib: Vec<u8>) -> BTreeMap<String, Vec<u8>> {
    BTreeMap::from([("linux64".to_string(), lib)])
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fmu-build-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn unzip(bytes: &[u8]) -> BTreeMap<String, (Vec<u8>, Option<u32>, zip::DateTime)> {
    let mut a = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut out = BTreeMap::new();
    for i in 0..a.len() {
        let mut f = a.by_index(i).unwrap();
        let mut data = Vec::new();
        f.read_to_end(&mut data).unwrap();
        out.insert(f.name().unwrap().to_string(), (data, f.unix_mode(), f.last_modified().unwrap()));
    }
    out
}

#[test]
fn archive_has_the_fmi_layout() {
    let docs = [Document::new("model.md", "# Model\n\nThe ZP gas: $m c_p dT/dt = q$.\n")];
    let c = contents(&testkit::preset_text("nevada"), linux64(fake_library()), &docs).unwrap();
    let files = archive_files(&c).unwrap();
    let names: Vec<&str> = files.keys().map(|s| s.as_str()).collect();
    assert_eq!(
        names,
        [
            "binaries/linux64/aerobot.so",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/preset.toml",
            "resources/start-values.bin"
        ]
    );
    assert_eq!(files["resources/preset.toml"], testkit::preset_text("nevada").as_bytes());
    let baked = fmi2::start_values::decode(&files["resources/start-values.bin"], aerobot::validate).unwrap();
    assert_eq!(baked, aerobot::load_preset(&testkit::preset_text("nevada")).unwrap());
    assert_eq!(files["binaries/linux64/aerobot.so"], fake_library());

    // The XML is the one the binary will reproduce from the preset: same GUID.
    let xml = String::from_utf8(files["modelDescription.xml"].clone()).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let values = aerobot::load_preset(&testkit::preset_text("nevada")).unwrap();
    assert_eq!(doc.root_element().attribute("guid"), Some(aerobot::guid(&values).as_str()));
    let de = doc.descendants().find(|n| n.has_tag_name("DefaultExperiment")).unwrap();
    assert_eq!(de.attribute("stopTime"), Some("7200.0"));

    // The documentation names every variable, has the model text and the preset.
    let html = String::from_utf8(files["documentation/index.html"].clone()).unwrap();
    for e in aerobot::table() {
        assert!(html.contains(&format!("id=\"var-{}\"", e.name)), "{} missing from the docs", e.name);
    }
    assert!(html.contains("The ZP gas"));
    assert!(html.contains("class=\"math math-inline\""), "math is kept as a span");
    assert!(html.contains("Nevada prototype"));
    assert!(html.contains("Every parameter and input has the default"));
    assert!(
        !html.contains("http://") && !html.contains("https://") && !html.contains("<script"),
        "self-contained page"
    );
    assert!(html.contains("<td class=\"small\"><code>params.r_sp</code></td>"), "preset keys shown");
    // A start value with its display unit.
    assert!(html.contains("0.523599 (30 deg)"), "cone half-angle shown in degrees");
}

#[test]
fn venus_docs_list_the_design_differences() {
    let c = contents(&testkit::preset_text("venus"), linux64(fake_library()), &[]).unwrap();
    assert_eq!(c.model_description.default_experiment.stop_time, 86400.0);
    let html = String::from_utf8(archive_files(&c).unwrap()["documentation/index.html"].clone()).unwrap();
    assert!(html.contains("Venus 12.5 m design"));
    assert!(html.contains("<a href=\"#var-R_ZP_top\"><code>R_ZP_top</code></a></td><td class=\"num\">6.25</td><td class=\"num\">2.5</td>"),
        "R_ZP_top listed as a difference");
    assert!(html.contains("Venus (2)"));
}

#[test]
fn zip_is_reproducible_sorted_and_fixed() {
    let archive_of = |preset: &str| {
        let docs = [Document::new("doc.md", "# Doc\n")];
        let c = contents(&testkit::preset_text(preset), linux64(fake_library()), &docs).unwrap();
        zip_bytes(&archive_files(&c).unwrap()).unwrap()
    };
    let a = archive_of("venus");
    // Rebuild everything from scratch: same bytes.
    let b = archive_of("venus");
    assert_eq!(a, b, "byte-identical archives");

    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(&a)).unwrap();
    let names: Vec<String> =
        (0..archive.len()).map(|i| archive.by_index(i).unwrap().name().unwrap().to_string()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted, "entries in sorted order");
    for (name, (_, mode, time)) in unzip(&a) {
        assert_eq!(
            (time.year(), time.month(), time.day(), time.hour(), time.minute(), time.second()),
            (1980, 1, 1, 0, 0, 0),
            "{name}"
        );
        let expected = if name.ends_with('/') { 0o755 } else { 0o644 };
        assert_eq!(mode.unwrap() & 0o777, expected, "{name}");
    }
    // A different input gives a different archive (the test can fail).
    assert_ne!(archive_of("nevada"), a);
}

#[test]
fn a_library_without_fmi_symbols_is_refused() {
    assert!(missing_symbols(&fake_library()).is_empty());
    let mut lib = fake_library();
    // Remove fmi2DoStep; fmi2GetReal stays only as part of fmi2GetRealStatus.
    let s = String::from_utf8_lossy(&lib).replace("fmi2DoStep\0", "").replace("fmi2GetReal\0", "");
    lib = s.into_bytes();
    assert_eq!(missing_symbols(&lib), ["fmi2GetReal", "fmi2DoStep"]);
    let c = contents(&testkit::preset_text("nevada"), linux64(lib), &[]).unwrap();
    let err = archive_files(&c).unwrap_err();
    assert!(err.contains("fmi2DoStep"), "{err}");
}

#[test]
fn command_line() {
    let a = |v: &[&str]| parse_args(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    assert_eq!(a(&[]).unwrap(), Options::default());
    let o = a(&["--preset", "p.toml", "--out", "x.fmu", "--skip-cargo"]).unwrap();
    assert_eq!(o.preset, Some(PathBuf::from("p.toml")));
    assert_eq!(o.out, Some(PathBuf::from("x.fmu")));
    assert!(o.skip_cargo);
    assert!(!o.all_platforms);
    assert!(a(&["--all-platforms"]).unwrap().all_platforms);
    assert!(a(&["--bogus"]).unwrap_err().contains("--bogus"));
    assert!(a(&["--preset"]).unwrap_err().contains("--preset needs a value"));
    assert!(a(&["--out", "x.fmu"]).is_err());
}

/// The command line that packages `preset` into `out` with the library `lib`.
fn build_args(preset: &Path, out: &Path, lib: &Path) -> Vec<String> {
    let path = |p: &Path| p.to_str().unwrap().to_string();
    vec!["--preset".into(), path(preset), "--out".into(), path(out), "--lib".into(), path(lib)]
}

#[test]
fn custom_preset_end_to_end() {
    let dir = tmpdir("custom");
    let lib = dir.join("libaerobot.so");
    std::fs::write(&lib, fake_library()).unwrap();
    let preset = dir.join("partner.toml");
    std::fs::write(&preset, "[preset]\nname = \"Partner <team>\"\n[params]\nm_payload = 30.0\n").unwrap();
    let out = dir.join("out/partner.fmu");
    let args = build_args(&preset, &out, &lib);
    run(&args).unwrap();
    let first = std::fs::read(&out).unwrap();
    run(&args).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), first, "rebuilding gives the same bytes");
    let files = unzip(&first);
    let xml = String::from_utf8(files["modelDescription.xml"].0.clone()).unwrap();
    assert!(xml.contains("design point: Partner &lt;team&gt;"));
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let payload = doc
        .descendants()
        .find(|n| n.attribute("name") == Some("m_payload"))
        .unwrap()
        .children()
        .find(|n| n.is_element())
        .unwrap();
    assert_eq!(payload.attribute("start"), Some("30.0"));

    // A preset's own documentation is packaged after the model docs.
    std::fs::write(dir.join("sizing.md"), "# Partner sizing\n\nThe *envelope* was sized so.\n").unwrap();
    std::fs::write(&preset, "[preset]\nname = \"P\"\ndocumentation = [\"sizing.md\"]\n").unwrap();
    run(&args).unwrap();
    let html = String::from_utf8(unzip(&std::fs::read(&out).unwrap())["documentation/index.html"].0.clone())
        .unwrap();
    assert!(html.contains("<h1>Partner sizing</h1>") && html.contains("<em>envelope</em>"));
    std::fs::write(&preset, "[preset]\ndocumentation = [\"missing.md\"]\n").unwrap();
    assert!(run(&args).unwrap_err().contains("missing.md"));

    // A bad preset is an error naming the file and the key; nothing is written.
    std::fs::write(&preset, "[params]\nm_paylod = 30.0\n").unwrap();
    let out2 = dir.join("bad.fmu");
    let args = build_args(&preset, &out2, &lib);
    let err = run(&args).unwrap_err();
    assert!(err.contains("partner.toml") && err.contains("m_paylod"), "{err}");
    assert!(!out2.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The XML's LogCategories are what the binary logs under: the fmi2 layer's list
/// followed by the model's (fmi2::log_categories::<Model>() in the glue).
#[test]
fn log_categories_match_the_fmi2_layer() {
    let layer: Vec<_> = fmi2::LAYER_LOG_CATEGORIES.to_vec();
    let md = aerobot::log_categories();
    assert_eq!(&md[..layer.len()], &layer[..], "the layer's categories, in its order");
    assert_eq!(&md[layer.len()..], aerobot::MODEL_LOG_CATEGORIES);
}

#[test]
fn extra_files_go_under_extra_and_leave_the_rest_alone() {
    let plain = contents(&testkit::preset_text("nevada"), linux64(fake_library()), &[]).unwrap();
    let mut c = plain.clone();
    c.extra = fmu_build::reference::extra_files(&testkit::repo_root(), "aerobot").unwrap();
    let (a, b) = (archive_files(&plain).unwrap(), archive_files(&c).unwrap());
    let added: Vec<&str> = b.keys().filter(|k| !a.contains_key(*k)).map(|k| k.as_str()).collect();
    assert_eq!(
        added,
        [
            "extra/org.fmi-standard.fmi-ls-ref/aerobot_out.csv",
            "extra/org.fmi-standard.fmi-ls-ref/aerobot_settings.json",
            "extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml"
        ]
    );
    // Everything else, the model description (its GUID) and the binary included, is unchanged.
    assert!(a.iter().all(|(k, v)| b.get(k) == Some(v)));
    c.extra.insert("../escape.txt".into(), Vec::new());
    assert!(archive_files(&c).unwrap_err().contains("extra/../escape.txt"));
}

/// Every preset value, strings included, is checked at build time by the code that checks
/// it at initialization: a start_utc that is no date fails the build, naming it.
#[test]
fn a_preset_with_a_bad_start_utc_fails_at_build_time_naming_it() {
    let text = testkit::preset_text("nevada");
    let bad = text
        .lines()
        .map(|l| if l.starts_with("start_utc") { "start_utc = \"yesterday\"" } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(bad, text, "the preset sets start_utc");
    let out = tmpdir("bad-start-utc").join("bad.fmu");
    let dir = testkit::repo_root().join("presets");
    let preset = fmu_build::cli::PresetText { text: &bad, dir: &dir, source: "bad.toml" };
    let e = fmu_build::cli::package_preset(&preset, &linux64(fake_library()), &out, &[], BTreeMap::new())
        .unwrap_err();
    assert!(e.contains("start_utc") && e.contains("yesterday"), "{e}");
    assert!(!out.exists());
}

#[test]
fn every_default_fmu_has_its_reference() {
    use fmu_build::reference::{extra_files, LS_NAME};
    let root = testkit::repo_root();
    let stems = fmu_build::aerobot::DEFAULT_BUILDS
        .iter()
        .map(|(_, f)| *f)
        .chain(fmu_build::environment::DEFAULT_BUILDS.iter().map(|(_, f)| *f))
        .chain([fmu_build::controller::FMU_FILE])
        .map(|f| f.trim_end_matches(".fmu"));
    for stem in stems {
        let files = extra_files(&root, stem).unwrap();
        assert_eq!(files.len(), 3, "{stem}: {:?}", files.keys());
        let csv = String::from_utf8(files[&format!("{LS_NAME}/{stem}_out.csv")].clone()).unwrap();
        assert!(csv.starts_with("time,"), "{stem}: {}", &csv[..csv.len().min(80)]);
    }
}
