//! What the three fuzz targets share: an importer's side of aerobot.fmu (callbacks, the
//! design-point resources, the GUID), called through the library's exported FMI 2.0
//! functions exactly as a C importer calls them.
//!
//! The FMU's two builds differ only in `resources/preset.toml` and the shape table baked
//! from it (docs/architecture.md), so a directory holding both under the system temp
//! directory stands in for an unpacked FMU.
#![feature(c_variadic)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::PathBuf;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

pub use aerobot::*;
pub use fmi2::ffi::*;
use aerobot_variables as table;
use fmi2::model_description::{Causality, VarType};
use fmi2::Fmi2Model;

/// The two design points of the two FMUs (fmu-build: nevada -> aerobot.fmu, venus ->
/// aerobot-venus.fmu).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    Nevada,
    Venus,
}

impl Preset {
    pub fn toml(self) -> &'static str {
        match self {
            Preset::Nevada => include_str!("../../presets/nevada.toml"),
            Preset::Venus => include_str!("../../presets/venus.toml"),
        }
    }
    fn name(self) -> &'static str {
        match self {
            Preset::Nevada => "nevada",
            Preset::Venus => "venus",
        }
    }
}

/// A resources directory holding the preset as the FMU's `resources/preset.toml` and its
/// baked shape table (`resources/shape-table.bin`), its file URI (NUL-terminated) and the GUID the FMU computes for it.
pub struct Resources {
    pub dir: PathBuf,
    pub uri: CString,
    pub guid: CString,
}

fn make_resources(p: Preset) -> Resources {
    let dir =
        std::env::temp_dir().join(format!("aerobot-fuzz-{}-{}", std::process::id(), p.name()));
    std::fs::create_dir_all(&dir).expect("create the resources directory");
    std::fs::write(dir.join(aerobot::PRESET_FILE), p.toml()).expect("write preset.toml");
    let values = aerobot_variables::load_preset(p.toml()).expect("the preset loads");
    let baked = fmi2::start_values::encode(&values);
    std::fs::write(dir.join(aerobot::START_VALUES_FILE), baked).expect("write the start values");
    // The preset's shape table over its design range, as fmu-build ships it: instances
    // inside the design range find it in the cache, where it is never evicted.
    let baked = fmu_build::bake::shape_table(p.toml()).expect("the preset's table builds");
    std::fs::write(dir.join(aerobot::SHAPE_TABLE_FILE), baked).expect("write the shape table");
    let uri = CString::new(format!("file://{}", dir.display())).expect("no NUL in a temp path");
    let guid = <aerobot::Aerobot as Fmi2Model>::guid(Some(&dir)).expect("the preset loads");
    Resources {
        dir,
        uri,
        guid: CString::new(guid).expect("no NUL in a GUID"),
    }
}

pub fn resources(p: Preset) -> &'static Resources {
    static NEVADA: OnceLock<Resources> = OnceLock::new();
    static VENUS: OnceLock<Resources> = OnceLock::new();
    match p {
        Preset::Nevada => NEVADA.get_or_init(|| make_resources(p)),
        Preset::Venus => VENUS.get_or_init(|| make_resources(p)),
    }
}

/// Log calls seen (all targets run single-threaded; the count only shows the logger ran).
pub static LOG_CALLS: AtomicUsize = AtomicUsize::new(0);

/// The importer's logger. It reads every string the FMU passes (so that a dangling or
/// unterminated one is caught by the address sanitizer) and, when the format is the
/// layer's `"%s"`, the message argument too.
///
/// # Safety
/// Called by the FMU with C strings, as fmi2CallbackLogger.
pub unsafe extern "C" fn logger(
    _env: fmi2ComponentEnvironment,
    instance: fmi2String,
    _status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    mut args: ...
) {
    LOG_CALLS.fetch_add(1, Ordering::Relaxed);
    let mut total = 0usize;
    for p in [instance, category, message] {
        if !p.is_null() {
            total += unsafe { CStr::from_ptr(p) }.to_bytes().len();
        }
    }
    if !message.is_null() && unsafe { CStr::from_ptr(message) }.to_bytes() == b"%s" {
        let m: *const c_char = unsafe { args.next_arg::<*const c_char>() };
        assert!(
            !m.is_null(),
            "the FMU logged a NULL message for a \"%s\" format"
        );
        total += unsafe { CStr::from_ptr(m) }.to_bytes().len();
    }
    std::hint::black_box(total);
}

pub fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut::<c_void>(),
    }
}

/// A co-simulation instance of the preset's FMU (logging on when `logging` is true).
pub fn instantiate(p: Preset, logging: bool) -> fmi2Component {
    let r = resources(p);
    let cb = callbacks();
    let c = unsafe {
        fmi2Instantiate(
            c"fuzz".as_ptr(),
            fmi2CoSimulation,
            r.guid.as_ptr(),
            r.uri.as_ptr(),
            &cb,
            fmi2False,
            logging as fmi2Boolean,
        )
    };
    assert!(!c.is_null(), "fmi2Instantiate of the {p:?} FMU failed");
    c
}

/// One variable of the FMU's table: value reference and base type.
#[derive(Clone, Copy, Debug)]
pub struct Var {
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
}

pub fn variables() -> &'static [Var] {
    static V: OnceLock<Vec<Var>> = OnceLock::new();
    V.get_or_init(|| {
        table::table()
            .iter()
            .map(|e| Var {
                vr: e.value_reference,
                ty: e.var_type(),
                causality: e.causality,
            })
            .collect()
    })
}

/// The value reference of the variable `name` of the table.
pub fn vr_of(name: &str) -> u32 {
    table::table()
        .iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("no variable {name} in the table"))
        .value_reference
}

/// One past the largest value reference of the table.
pub fn vr_end() -> u32 {
    variables().iter().map(|v| v.vr + 1).max().unwrap_or(0)
}

/// The serialized FMU state of an instance of the preset's FMU after initialization and
/// three 60 s steps (computed once per process: initialization builds the shape table).
pub fn snapshot(p: Preset) -> &'static [u8] {
    static NEVADA: OnceLock<Vec<u8>> = OnceLock::new();
    static VENUS: OnceLock<Vec<u8>> = OnceLock::new();
    let cell = match p {
        Preset::Nevada => &NEVADA,
        Preset::Venus => &VENUS,
    };
    cell.get_or_init(|| unsafe {
        let c = instantiate(p, false);
        assert_eq!(
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
            fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        for k in 0..3 {
            assert_eq!(fmi2DoStep(c, 60.0 * k as f64, 60.0, fmi2True), fmi2OK);
        }
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2OK);
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), fmi2OK);
        let mut bytes = vec![0u8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr() as *mut fmi2Byte, n),
            fmi2OK
        );
        assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
        fmi2FreeInstance(c);
        bytes
    })
}

/// Replace the trailing CRC-32 of a serialized state (docs: src/fmi2/src/serial.rs, the
/// format's table) by the checksum of the bytes before it, so that mutated bytes reach the
/// decoder behind the checksum.
pub fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() >= 4 {
        let n = bytes.len() - 4;
        let crc = crc32fast::hash(&bytes[..n]);
        bytes[n..].copy_from_slice(&crc.to_le_bytes());
    }
}

/// Read every variable of the table through the exported getters; after a call that
/// returned fmi2OK or fmi2Warning, a Real must be finite (the FMU never hands out a silent
/// NaN).
///
/// # Safety
/// `c` a live instance.
pub unsafe fn get_all(c: fmi2Component, what: &str) {
    for v in variables() {
        unsafe {
            match v.ty {
                VarType::Real => {
                    let mut x = 0.0;
                    let st = fmi2GetReal(c, &v.vr, 1, &mut x);
                    if st <= fmi2Warning {
                        assert!(
                            x.is_finite(),
                            "{what}: fmi2GetReal(vr {}) = {x} with status {st}",
                            v.vr
                        );
                    }
                }
                VarType::Integer | VarType::Enumeration(_) => {
                    let mut i = 0;
                    fmi2GetInteger(c, &v.vr, 1, &mut i);
                }
                VarType::Boolean => {
                    let mut b = 0;
                    fmi2GetBoolean(c, &v.vr, 1, &mut b);
                }
                VarType::String => {
                    let mut s: fmi2String = std::ptr::null();
                    if fmi2GetString(c, &v.vr, 1, &mut s) <= fmi2Warning && !s.is_null() {
                        std::hint::black_box(CStr::from_ptr(s).to_bytes().len());
                    }
                }
            }
        }
    }
}
