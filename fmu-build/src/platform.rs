//! The platforms an FMU carries a binary for, how each is cross-built, and what is checked
//! in each binary before it is packaged. Generic over the cdylib: nothing here knows which
//! model it builds (the caller gives the cargo package and the library's file stem).
//!
//! - `linux64`: `cargo-zigbuild rustc --target x86_64-unknown-linux-gnu.2.17`, i.e. linked by zig
//!   against glibc 2.17 stubs, so the library loads on any glibc >= 2.17 (RHEL 7 and later).
//!   The check reads the ELF's version-needed table and fails on a newer `GLIBC_` version.
//! - `win64`: `x86_64-pc-windows-gnu`, linked by Debian's mingw-w64. The Windows standard
//!   library comes from a toolchain that has it (`rustup target add`), or is compiled from
//!   the Rust source that Debian's `rust-web-src` ships for its `rustc-web`
//!   (`-Zbuild-std`). The check reads the PE export table (exactly the FMI 2.0 functions)
//!   and the import table (no MinGW runtime DLL that a partner's Windows would not have).
//!
//! See docs/platforms.md for the toolchains and for building a platform we do not ship.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The cargo profile of the shipped libraries (the workspace's Cargo.toml: fat LTO, one
/// codegen unit, stripped), so that the FMU an importer extracts at every run is small.
pub const PROFILE: &str = "dist";

/// The cargo arguments that build `package`'s cdylib alone for `triple` in [`PROFILE`]
/// (after `cargo` or `cargo-zigbuild`): `rustc --crate-type cdylib`, because cargo does
/// not run LTO for a library that is also an `rlib` (the crates' tests link the rlib).
fn cdylib_args<'a>(package: &'a str, triple: &'a str) -> [&'a str; 11] {
    [
        "rustc",
        "--profile",
        PROFILE,
        "--locked",
        "-p",
        package,
        "--lib",
        "--crate-type",
        "cdylib",
        "--target",
        triple,
    ]
}

/// The glibc baseline of the linux64 binary (the `.2.17` suffix of the zigbuild target).
pub const GLIBC_BASELINE: (u32, u32) = (2, 17);

/// One platform an FMU carries a binary for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Platform {
    /// The FMI 2.0 folder name, `binaries/<folder>/`.
    pub folder: &'static str,
    /// The Rust target triple.
    pub triple: &'static str,
}

pub const LINUX64: Platform = Platform { folder: "linux64", triple: "x86_64-unknown-linux-gnu" };
pub const WIN64: Platform = Platform { folder: "win64", triple: "x86_64-pc-windows-gnu" };

/// Every platform `fmu-build` builds, in archive order.
pub const PLATFORMS: [Platform; 2] = [LINUX64, WIN64];

impl Platform {
    /// The file name cargo gives the cdylib of `crate_name` on this platform.
    pub fn cargo_file_name(&self, crate_name: &str) -> String {
        match self.folder {
            "win64" => format!("{crate_name}.dll"),
            _ => format!("lib{crate_name}.so"),
        }
    }

    /// Where the cross build in [`PROFILE`] leaves the cdylib of `crate_name`.
    pub fn built_library(&self, target: &Path, crate_name: &str) -> PathBuf {
        target.join(self.triple).join(PROFILE).join(self.cargo_file_name(crate_name))
    }
}

/// Why a platform's binary was not built.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    /// A toolchain is not installed: what is missing and how to get it.
    Missing(String),
    /// The toolchain ran and failed, or the binary failed its checks.
    Failed(String),
}

impl std::fmt::Display for BuildError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BuildError::Missing(s) => write!(f, "toolchain missing: {s}"),
            BuildError::Failed(s) => f.write_str(s),
        }
    }
}

/// Where the project's own tools are looked for after `$PATH`: `<root>/.venv/bin`
/// (scripts/test installs `ziglang` and `cargo-zigbuild` there from PyPI).
fn tool_dirs(root: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> =
        std::env::var_os("PATH").map(|p| std::env::split_paths(&p).collect()).unwrap_or_default();
    dirs.push(root.join(".venv").join("bin"));
    dirs
}

fn find_tool(root: &Path, name: &str) -> Option<PathBuf> {
    tool_dirs(root).into_iter().map(|d| d.join(name)).find(|p| p.is_file())
}

/// `$PATH` with `<root>/.venv/bin` in front, so that cargo-zigbuild finds the `ziglang`
/// package's zig through that virtual environment's python.
fn path_with_venv(root: &Path) -> std::ffi::OsString {
    let mut dirs = vec![root.join(".venv").join("bin")];
    if let Some(p) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

fn run(cmd: &mut Command, what: &str) -> Result<(), BuildError> {
    let status = cmd.status().map_err(|e| BuildError::Failed(format!("cannot run {what}: {e}")))?;
    if status.success() {
        Ok(())
    } else {
        Err(BuildError::Failed(format!("{what} failed ({status})")))
    }
}

/// The cargo that `cargo run` used ($CARGO), so that the host toolchain builds linux64.
fn host_cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// Builds the cdylib of cargo package `package` (library crate `crate_name`) for a
/// platform, in the `dist` profile, with the workspace's lock file; returns the library's path.
pub fn build(
    root: &Path,
    target: &Path,
    platform: Platform,
    package: &str,
    crate_name: &str,
) -> Result<PathBuf, BuildError> {
    match platform.folder {
        "linux64" => build_linux64(root, target, package, crate_name),
        "win64" => build_win64(root, target, package, crate_name),
        other => Err(BuildError::Missing(format!("no build recipe for {other}"))),
    }
}

fn build_linux64(root: &Path, target: &Path, package: &str, crate_name: &str) -> Result<PathBuf, BuildError> {
    let zigbuild = find_tool(root, "cargo-zigbuild").ok_or_else(|| {
        BuildError::Missing(
            "linux64: cargo-zigbuild not found on PATH or in .venv/bin (scripts/test installs it: \
             pip install -r scripts/platform-requirements.txt)"
                .into(),
        )
    })?;
    let zig_ok = find_tool(root, "zig").is_some()
        || Command::new(root.join(".venv/bin/python"))
            .args(["-m", "ziglang", "version"])
            .output()
            .is_ok_and(|o| o.status.success());
    if !zig_ok {
        return Err(BuildError::Missing(
            "linux64: zig not found (neither `zig` on PATH nor the ziglang package in .venv)".into(),
        ));
    }
    let (maj, min) = GLIBC_BASELINE;
    let triple = format!("{}.{maj}.{min}", LINUX64.triple);
    let args = cdylib_args(package, &triple);
    let mut cmd = Command::new(zigbuild);
    cmd.args(args).env("PATH", path_with_venv(root)).current_dir(root);
    if debian_std_source() {
        // The standard library from source, as for win64: without the backtrace
        // symbolizer and built for size, a fifth of the library.
        println!(
            "fmu-build: linux64: cargo-zigbuild {} {} (Debian rustc-web)",
            args.join(" "),
            BUILD_STD.join(" ")
        );
        debian_build_std(&mut cmd).env("CARGO", DEBIAN_CARGO);
    } else {
        println!("fmu-build: linux64: cargo-zigbuild {}", args.join(" "));
        cmd.env("CARGO", host_cargo());
    }
    run(&mut cmd, "cargo zigbuild (linux64)")?;
    Ok(LINUX64.built_library(target, crate_name))
}

/// The sysroot of a rustc, if it runs.
fn sysroot(rustc: &Path) -> Option<PathBuf> {
    let out = Command::new(rustc).args(["--print", "sysroot"]).output().ok()?;
    out.status.success().then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

/// Debian's rustc-web, cargo-web and rust-web-src (bookworm-security) install here.
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

/// Whether Debian's rustc-web, its cargo and its standard library's source are installed.
fn debian_std_source() -> bool {
    sysroot(Path::new(DEBIAN_RUSTC))
        .is_some_and(|s| s.join("lib/rustlib/src/rust/library/Cargo.lock").is_file())
        && Path::new(DEBIAN_CARGO).is_file()
}

/// The standard library from source, without the `backtrace` feature: a panic message,
/// caught at the FMI boundary, needs no DWARF symbolizer (a fifth of the library).
const BUILD_STD: [&str; 2] = ["-Zbuild-std=std,panic_unwind", "-Zbuild-std-features=panic-unwind"];

/// `cmd` (a cargo build) with Debian's rustc compiling the standard library from its
/// source. -Zbuild-std is unstable; RUSTC_BOOTSTRAP lets this released compiler accept it
/// (the library source is that compiler's own, so the two always match).
fn debian_build_std(cmd: &mut Command) -> &mut Command {
    cmd.args(BUILD_STD)
        .env("RUSTC", DEBIAN_RUSTC)
        .env("RUSTC_BOOTSTRAP", "1")
        .env_remove("RUSTC_WRAPPER")
        .env_remove("RUSTDOC")
}

fn build_win64(root: &Path, target: &Path, package: &str, crate_name: &str) -> Result<PathBuf, BuildError> {
    let Some(linker) = find_tool(root, MINGW_GCC) else {
        return Err(BuildError::Missing(format!(
            "win64: the linker {MINGW_GCC} is not installed (Debian: apt-get install gcc-mingw-w64-x86-64)"
        )));
    };
    let mut cmd;
    // 1. The host toolchain, if it has the Windows standard library (rustup target add).
    let host_rustc = std::env::var_os("RUSTC").map(PathBuf::from).unwrap_or_else(|| "rustc".into());
    let host_has_std =
        sysroot(&host_rustc).is_some_and(|s| s.join("lib/rustlib").join(WIN64.triple).join("lib").is_dir());
    if host_has_std {
        println!("fmu-build: win64: cargo {}", cdylib_args(package, WIN64.triple).join(" "));
        cmd = Command::new(host_cargo());
        cmd.args(cdylib_args(package, WIN64.triple));
    } else if debian_std_source() {
        // 2. Debian's rustc-web with the standard library compiled from its rust-web-src.
        println!(
            "fmu-build: win64: {DEBIAN_CARGO} {} {} (Debian rustc-web, std from rust-web-src)",
            cdylib_args(package, WIN64.triple).join(" "),
            BUILD_STD.join(" ")
        );
        cmd = Command::new(DEBIAN_CARGO);
        debian_build_std(cmd.args(cdylib_args(package, WIN64.triple)));
    } else {
        return Err(BuildError::Missing(format!(
            "win64: no Rust standard library for {t}: the host rustc ({h}) has none (rustup target \
             add {t}), and Debian's rustc-web with its source is not installed (apt-get install \
             rustc-web cargo-web rust-web-src)",
            t = WIN64.triple,
            h = host_rustc.display()
        )));
    }
    // No link timestamp in the PE header: the DLL, hence the FMU, is the same on rebuild.
    cmd.env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", &linker)
        .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS", "-C link-arg=-Wl,--no-insert-timestamp")
        .current_dir(root);
    run(&mut cmd, "cargo build (win64)")?;
    Ok(WIN64.built_library(target, crate_name))
}

// --- checks -------------------------------------------------------------------------------

fn u16le(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at + 2)?.try_into().ok()?))
}
fn u32le(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}
fn u64le(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}
fn cstr(b: &[u8], at: usize) -> Option<&str> {
    let rest = b.get(at..)?;
    std::str::from_utf8(&rest[..rest.iter().position(|&c| c == 0)?]).ok()
}

/// The symbol versions a 64-bit little-endian ELF shared library needs (its
/// `SHT_GNU_verneed` section), as (library, version) pairs, e.g. ("libc.so.6", "GLIBC_2.14").
pub fn elf_needed_versions(elf: &[u8]) -> Result<Vec<(String, String)>, String> {
    let bad = || "not a 64-bit little-endian ELF file (or a truncated one)".to_string();
    if elf.get(..4) != Some(b"\x7fELF") || elf.get(4) != Some(&2) || elf.get(5) != Some(&1) {
        return Err(bad());
    }
    let shoff = u64le(elf, 0x28).ok_or_else(bad)? as usize;
    let shentsize = u16le(elf, 0x3a).ok_or_else(bad)? as usize;
    let shnum = u16le(elf, 0x3c).ok_or_else(bad)? as usize;
    let section = |i: usize| -> Option<(u32, usize, usize, usize)> {
        let s = shoff.checked_add(i.checked_mul(shentsize)?)?;
        // sh_type, sh_offset, sh_size, sh_link
        Some((
            u32le(elf, s + 4)?,
            u64le(elf, s + 0x18)? as usize,
            u64le(elf, s + 0x20)? as usize,
            u32le(elf, s + 0x28)? as usize,
        ))
    };
    const SHT_GNU_VERNEED: u32 = 0x6fff_fffe;
    let mut out = Vec::new();
    for i in 0..shnum {
        let (ty, off, _size, link) = section(i).ok_or_else(bad)?;
        if ty != SHT_GNU_VERNEED {
            continue;
        }
        let (_, stroff, _, _) = section(link).ok_or_else(bad)?;
        let mut vn = off;
        loop {
            // Elf64_Verneed: vn_version u16, vn_cnt u16, vn_file u32, vn_aux u32, vn_next u32
            let cnt = u16le(elf, vn + 2).ok_or_else(bad)?;
            let file = cstr(elf, stroff + u32le(elf, vn + 4).ok_or_else(bad)? as usize).ok_or_else(bad)?;
            let mut aux = vn + u32le(elf, vn + 8).ok_or_else(bad)? as usize;
            for _ in 0..cnt {
                // Elf64_Vernaux: vna_hash u32, vna_flags u16, vna_other u16, vna_name u32, vna_next u32
                let name =
                    cstr(elf, stroff + u32le(elf, aux + 8).ok_or_else(bad)? as usize).ok_or_else(bad)?;
                out.push((file.to_string(), name.to_string()));
                aux += u32le(elf, aux + 12).ok_or_else(bad)? as usize;
            }
            let next = u32le(elf, vn + 12).ok_or_else(bad)? as usize;
            if next == 0 {
                break;
            }
            vn += next;
        }
    }
    Ok(out)
}

/// The newest `GLIBC_x.y` version an ELF library needs, if it needs any.
pub fn newest_glibc(elf: &[u8]) -> Result<Option<(u32, u32)>, String> {
    let versions = elf_needed_versions(elf)?;
    Ok(versions
        .iter()
        .filter_map(|(_, v)| {
            let mut it = v.strip_prefix("GLIBC_")?.split('.').map(|p| p.parse::<u32>().ok());
            Some((it.next()??, it.next().flatten().unwrap_or(0)))
        })
        .max())
}

/// The linux64 binary needs no glibc newer than `max`.
pub fn check_glibc(elf: &[u8], max: (u32, u32)) -> Result<(), String> {
    match newest_glibc(elf)? {
        Some(v) if v > max => Err(format!(
            "the linux64 library needs GLIBC_{}.{}, newer than the GLIBC_{}.{} baseline: it would not \
             load on older Linux",
            v.0, v.1, max.0, max.1
        )),
        _ => Ok(()),
    }
}

/// A PE32+ image's sections, to map relative virtual addresses to file offsets.
struct Pe<'a> {
    b: &'a [u8],
    /// (virtual address, virtual size, raw offset, raw size)
    sections: Vec<(u32, u32, u32, u32)>,
    /// (rva, size) of the data directories
    dirs: Vec<(u32, u32)>,
    machine: u16,
}

impl<'a> Pe<'a> {
    fn parse(b: &'a [u8]) -> Option<Pe<'a>> {
        if b.get(..2) != Some(b"MZ") {
            return None;
        }
        let pe = u32le(b, 0x3c)? as usize;
        if b.get(pe..pe + 4) != Some(b"PE\0\0") {
            return None;
        }
        let coff = pe + 4;
        let machine = u16le(b, coff)?;
        let nsec = u16le(b, coff + 2)? as usize;
        let opt_size = u16le(b, coff + 16)? as usize;
        let opt = coff + 20;
        if u16le(b, opt)? != 0x20b {
            return None; // not PE32+
        }
        let ndirs = u32le(b, opt + 108)? as usize;
        let dirs = (0..ndirs.min(16))
            .map(|i| Some((u32le(b, opt + 112 + 8 * i)?, u32le(b, opt + 116 + 8 * i)?)))
            .collect::<Option<Vec<_>>>()?;
        let sec = opt + opt_size;
        let sections = (0..nsec)
            .map(|i| {
                let s = sec + 40 * i;
                Some((u32le(b, s + 12)?, u32le(b, s + 8)?, u32le(b, s + 20)?, u32le(b, s + 16)?))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Pe { b, sections, dirs, machine })
    }

    fn offset(&self, rva: u32) -> Option<usize> {
        self.sections.iter().find_map(|&(va, vsize, raw, rsize)| {
            (rva >= va && rva < va + vsize.max(rsize)).then(|| (rva - va + raw) as usize)
        })
    }

    fn str_at(&self, rva: u32) -> Option<&'a str> {
        cstr(self.b, self.offset(rva)?)
    }
}

/// The names a PE32+ DLL exports and the DLLs it imports.
pub fn pe_exports_imports(dll: &[u8]) -> Result<(Vec<String>, Vec<String>), String> {
    let bad = || "not a PE32+ (64-bit Windows) DLL, or a truncated one".to_string();
    let pe = Pe::parse(dll).ok_or_else(bad)?;
    if pe.machine != 0x8664 {
        return Err(format!("a PE image for machine 0x{:04x}, not x86-64 (0x8664)", pe.machine));
    }
    let mut exports = Vec::new();
    if let Some(&(rva, size)) = pe.dirs.first().filter(|d| d.1 > 0) {
        let _ = size;
        let e = pe.offset(rva).ok_or_else(bad)?;
        let n = u32le(dll, e + 24).ok_or_else(bad)?;
        let names = pe.offset(u32le(dll, e + 32).ok_or_else(bad)?).ok_or_else(bad)?;
        for i in 0..n as usize {
            let name_rva = u32le(dll, names + 4 * i).ok_or_else(bad)?;
            exports.push(pe.str_at(name_rva).ok_or_else(bad)?.to_string());
        }
    }
    let mut imports = Vec::new();
    if let Some(&(rva, _)) = pe.dirs.get(1).filter(|d| d.1 > 0) {
        let mut d = pe.offset(rva).ok_or_else(bad)?;
        // IMAGE_IMPORT_DESCRIPTOR, 20 bytes, Name at +12; an all-zero one ends the table.
        while let Some(name_rva) = u32le(dll, d + 12).filter(|&n| n != 0) {
            imports.push(pe.str_at(name_rva).ok_or_else(bad)?.to_string());
            d += 20;
        }
    }
    Ok((exports, imports))
}

/// The win64 binary exports exactly `required` and imports no MinGW runtime DLL (they are
/// all named `lib*.dll`, e.g. libgcc_s_seh-1.dll, libwinpthread-1.dll; Windows' own DLLs
/// are not), so that it loads on a Windows machine with nothing else installed.
pub fn check_pe(dll: &[u8], required: &[&str]) -> Result<(), String> {
    let (exports, imports) = pe_exports_imports(dll)?;
    let missing: Vec<&str> = required.iter().copied().filter(|r| !exports.iter().any(|e| e == r)).collect();
    let extra: Vec<&str> = exports.iter().map(String::as_str).filter(|e| !required.contains(e)).collect();
    if !missing.is_empty() {
        return Err(format!("the win64 DLL does not export {}", missing.join(", ")));
    }
    if !extra.is_empty() {
        return Err(format!("the win64 DLL exports more than the FMI 2.0 functions: {}", extra.join(", ")));
    }
    let runtime: Vec<&str> =
        imports.iter().map(String::as_str).filter(|i| i.to_ascii_lowercase().starts_with("lib")).collect();
    if !runtime.is_empty() {
        return Err(format!(
            "the win64 DLL needs the MinGW runtime DLL(s) {} that Windows does not have (link them statically)",
            runtime.join(", ")
        ));
    }
    Ok(())
}

/// The format checks of a binary for its platform folder (run on everything packaged):
/// win64 is checked with [`check_pe`]; linux64 must be an ELF with readable version needs
/// (its glibc baseline is checked by the caller, which knows how it was built).
pub fn check_binary(folder: &str, bytes: &[u8], required: &[&str]) -> Result<(), String> {
    match folder {
        "win64" => check_pe(bytes, required),
        "linux64" => elf_needed_versions(bytes).map(|_| ()),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_is_neither_elf_nor_pe() {
        assert!(elf_needed_versions(b"hello").is_err());
        assert!(pe_exports_imports(b"MZ").is_err());
        assert!(check_binary("win64", b"\x7fELF", &["fmi2GetVersion"]).is_err());
    }

    /// A minimal PE32+ image: one section holding an export directory naming `exports`
    /// and an import table naming `imports`.
    fn pe(machine: u16, exports: &[&str], imports: &[&str]) -> Vec<u8> {
        const VA: u32 = 0x1000;
        const RAW: usize = 0x200;
        let mut sec = vec![0u8; 40]; // export directory
        let names_at = sec.len();
        sec.resize(names_at + 4 * exports.len(), 0);
        let mut name_rvas = Vec::new();
        for e in exports {
            name_rvas.push(VA + sec.len() as u32);
            sec.extend_from_slice(e.as_bytes());
            sec.push(0);
        }
        for (i, r) in name_rvas.iter().enumerate() {
            sec[names_at + 4 * i..names_at + 4 * i + 4].copy_from_slice(&r.to_le_bytes());
        }
        sec[24..28].copy_from_slice(&(exports.len() as u32).to_le_bytes());
        sec[32..36].copy_from_slice(&(VA + names_at as u32).to_le_bytes());
        let mut dll_rvas = Vec::new();
        for i in imports {
            dll_rvas.push(VA + sec.len() as u32);
            sec.extend_from_slice(i.as_bytes());
            sec.push(0);
        }
        let import_at = sec.len();
        for r in &dll_rvas {
            let mut d = [0u8; 20];
            d[12..16].copy_from_slice(&r.to_le_bytes());
            sec.extend_from_slice(&d);
        }
        sec.extend_from_slice(&[0u8; 20]);

        let mut b = vec![0u8; RAW];
        b[..2].copy_from_slice(b"MZ");
        b[0x3c..0x40].copy_from_slice(&0x40u32.to_le_bytes());
        b[0x40..0x44].copy_from_slice(b"PE\0\0");
        let coff = 0x44;
        b[coff..coff + 2].copy_from_slice(&machine.to_le_bytes());
        b[coff + 2..coff + 4].copy_from_slice(&1u16.to_le_bytes());
        b[coff + 16..coff + 18].copy_from_slice(&240u16.to_le_bytes());
        let opt = coff + 20;
        b[opt..opt + 2].copy_from_slice(&0x20bu16.to_le_bytes());
        b[opt + 108..opt + 112].copy_from_slice(&16u32.to_le_bytes());
        let dirs = [(VA, 40u32), (VA + import_at as u32, 20 * (imports.len() as u32 + 1))];
        for (i, (rva, size)) in dirs.iter().enumerate() {
            b[opt + 112 + 8 * i..opt + 116 + 8 * i].copy_from_slice(&rva.to_le_bytes());
            b[opt + 116 + 8 * i..opt + 120 + 8 * i].copy_from_slice(&size.to_le_bytes());
        }
        let s = opt + 240;
        let len = sec.len() as u32;
        for (at, v) in [(8, len), (12, VA), (16, len), (20, RAW as u32)] {
            b[s + at..s + at + 4].copy_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&sec);
        b
    }

    #[test]
    fn the_pe_check_wants_exactly_the_fmi_exports_and_no_mingw_runtime() {
        let req = ["fmi2GetVersion", "fmi2DoStep"];
        let sys = ["KERNEL32.dll", "msvcrt.dll"];
        let (e, i) = pe_exports_imports(&pe(0x8664, &req, &sys)).unwrap();
        assert_eq!(
            (e, i),
            (
                vec!["fmi2GetVersion".to_string(), "fmi2DoStep".into()],
                vec!["KERNEL32.dll".to_string(), "msvcrt.dll".into()]
            )
        );
        assert_eq!(check_pe(&pe(0x8664, &req, &sys), &req), Ok(()));
        let missing = check_pe(&pe(0x8664, &req[..1], &sys), &req).unwrap_err();
        assert!(missing.contains("does not export fmi2DoStep"), "{missing}");
        let extra =
            check_pe(&pe(0x8664, &["fmi2GetVersion", "fmi2DoStep", "rust_eh_personality"], &sys), &req)
                .unwrap_err();
        assert!(extra.contains("rust_eh_personality"), "{extra}");
        let runtime = check_pe(&pe(0x8664, &req, &["KERNEL32.dll", "libgcc_s_seh-1.dll"]), &req).unwrap_err();
        assert!(runtime.contains("libgcc_s_seh-1.dll"), "{runtime}");
        let arm = check_pe(&pe(0xaa64, &req, &sys), &req).unwrap_err();
        assert!(arm.contains("0xaa64"), "{arm}");
    }

    #[test]
    fn this_test_binary_is_a_readable_elf_needing_glibc() {
        // The test executable itself: a real ELF that needs some GLIBC_ version.
        if cfg!(all(target_os = "linux", target_arch = "x86_64", target_env = "gnu")) {
            let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
            let newest = newest_glibc(&exe).unwrap().expect("a glibc build needs GLIBC_ versions");
            assert!(newest >= (2, 2));
            assert!(check_glibc(&exe, (2, 1)).is_err());
            assert!(check_glibc(&exe, (99, 0)).is_ok());
        }
    }
}
