"""The platforms every FMU carries (docs/platforms.md).

Every FMU in the FMU folder has a linux64 library that needs no glibc newer than the 2.17
baseline (so it loads on RHEL 7/8/9, Ubuntu 20.04, ...) and a win64 DLL that exports exactly
the 34 FMI 2.0 functions and needs no MinGW runtime DLL. The DLL is then driven under Wine by
a C importer cross-compiled with mingw-w64 (tests/platforms/fmu_driver.c): instantiate,
initialize, the two-hour default flight of the Nevada FMU, state save/restore, free; its
altitudes are compared with the same driver built natively against the linux64 library.

These checks read the binaries with parsers of their own (pyelftools, a PE reader below),
independent of the ones fmu-build uses.
"""

from __future__ import annotations

import io
import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import simulate_fmu
from elftools.elf.elffile import ELFFile
from elftools.elf.gnuversions import GNUVerNeedSection

from conftest import FMU_DIR, NEVADA_FMU, ROOT
from test_conformance import FMI2_COMMON, FMI2_CS

FMI2 = set(FMI2_COMMON + FMI2_CS)
GLIBC_BASELINE = (2, 17)
DRIVER = ROOT / "tests" / "platforms" / "fmu_driver.c"
BCRYPT_SHIM = ROOT / "tests" / "platforms" / "bcryptprimitives.c"
FMUS = sorted(FMU_DIR.glob("*.fmu"))


def fmu_ids(p):
    return p.name


def test_the_fmu_folder_has_fmus():
    assert FMUS, f"no FMU in {FMU_DIR}: build them with `cargo run --release -p fmu-build`"


def model_identifier(z: zipfile.ZipFile) -> str:
    xml = z.read("modelDescription.xml").decode("utf-8")
    m = re.search(r'<CoSimulation[^>]*modelIdentifier="([^"]+)"', xml)
    assert m, "modelDescription.xml has no CoSimulation modelIdentifier"
    return m.group(1)


def glibc_versions(elf_bytes: bytes) -> list[tuple[int, int]]:
    elf = ELFFile(io.BytesIO(elf_bytes))
    out = []
    for sec in elf.iter_sections():
        if isinstance(sec, GNUVerNeedSection):
            for _, auxs in sec.iter_versions():
                for aux in auxs:
                    m = re.fullmatch(r"GLIBC_(\d+)\.(\d+)(?:\.\d+)?", aux.name)
                    if m:
                        out.append((int(m.group(1)), int(m.group(2))))
    return out


@pytest.mark.parametrize("path", FMUS, ids=fmu_ids)
def test_linux64_needs_no_glibc_newer_than_the_baseline(path):
    with zipfile.ZipFile(path) as z:
        mid = model_identifier(z)
        sos = [n for n in z.namelist() if n.startswith("binaries/linux64/") and n.endswith(".so")]
        assert sos == [f"binaries/linux64/{mid}.so"], sos
        versions = glibc_versions(z.read(sos[0]))
    assert versions, "the library needs no GLIBC_ version at all: not a glibc build?"
    newest = max(versions)
    assert newest <= GLIBC_BASELINE, f"{path.name}: needs GLIBC_{newest[0]}.{newest[1]}"


def pe_exports_imports(b: bytes) -> tuple[list[str], list[str]]:
    """Export names and imported DLL names of a PE32+ image (PE/COFF specification)."""
    assert b[:2] == b"MZ", "not a PE image"
    pe = struct.unpack_from("<I", b, 0x3C)[0]
    assert b[pe:pe + 4] == b"PE\0\0"
    machine, nsec = struct.unpack_from("<HH", b, pe + 4)
    assert machine == 0x8664, f"machine 0x{machine:04x}, not x86-64"
    opt_size = struct.unpack_from("<H", b, pe + 20)[0]
    opt = pe + 24
    assert struct.unpack_from("<H", b, opt)[0] == 0x20B, "not PE32+"
    dirs = [struct.unpack_from("<II", b, opt + 112 + 8 * i) for i in range(2)]
    secs = [struct.unpack_from("<IIII", b, opt + opt_size + 40 * i + 8) for i in range(nsec)]

    def off(rva):
        for vsize, va, rsize, raw in secs:
            if va <= rva < va + max(vsize, rsize):
                return rva - va + raw
        raise AssertionError(f"RVA 0x{rva:x} in no section")

    def cstr(rva):
        o = off(rva)
        return b[o:b.index(b"\0", o)].decode("ascii")

    exports = []
    if dirs[0][1]:
        e = off(dirs[0][0])
        n, names = struct.unpack_from("<I", b, e + 24)[0], struct.unpack_from("<I", b, e + 32)[0]
        exports = [cstr(struct.unpack_from("<I", b, off(names) + 4 * i)[0]) for i in range(n)]
    imports = []
    if dirs[1][1]:
        d = off(dirs[1][0])
        while (name := struct.unpack_from("<I", b, d + 12)[0]) != 0:
            imports.append(cstr(name))
            d += 20
    return exports, imports


@pytest.mark.parametrize("path", FMUS, ids=fmu_ids)
def test_win64_dll_exports_the_34_functions_and_nothing_else(path):
    with zipfile.ZipFile(path) as z:
        mid = model_identifier(z)
        name = f"binaries/win64/{mid}.dll"
        assert name in z.namelist(), f"{path.name} has no {name}"
        exports, imports = pe_exports_imports(z.read(name))
    assert set(exports) == FMI2, (sorted(FMI2 - set(exports)), sorted(set(exports) - FMI2))
    runtime = [i for i in imports if i.lower().startswith("lib")]
    assert not runtime, f"needs MinGW runtime DLLs a partner's Windows lacks: {runtime}"


# --- the DLL under Wine ------------------------------------------------------------------


def tool(name: str, *fallbacks: str) -> str:
    found = shutil.which(name) or next((f for f in fallbacks if os.access(f, os.X_OK)), None)
    if not found:
        pytest.fail(f"{name} is not installed (scripts/test installs it: Debian packages "
                    "wine64, gcc-mingw-w64-x86-64)", pytrace=False)
    return found


def parse_driver(out: str) -> tuple[list[tuple[float, float]], list[str]]:
    z = [(float(t), float(v)) for t, v in re.findall(r"^z (\S+) (\S+)$", out, re.M)]
    return z, re.findall(r"^restored .*$", out, re.M)


@pytest.fixture(scope="module")
def flights(nevada, tmp_path_factory):
    """The Nevada default flight (7200 s, 1 s steps) from the win64 DLL under Wine and from
    the linux64 library, both driven by the same C driver."""
    tmp = tmp_path_factory.mktemp("platforms")
    exe = tmp / "fmu_driver.exe"
    native = tmp / "fmu_driver"
    mingw = tool("x86_64-w64-mingw32-gcc")
    subprocess.run([mingw, "-O2", "-Wall", "-Werror", "-o", str(exe), str(DRIVER)], check=True)
    # Wine 8 has no bcryptprimitives.dll (Windows 10+ has); the stand-in goes next to the
    # driver, where the loader looks first for the FMU DLL's imports.
    subprocess.run([mingw, "-O2", "-Wall", "-Werror", "-shared", "-o",
                    str(tmp / "bcryptprimitives.dll"), str(BCRYPT_SHIM), "-ladvapi32"], check=True)
    subprocess.run([tool("gcc"), "-O2", "-Wall", "-Werror", "-o", str(native), str(DRIVER), "-ldl"],
                   check=True)
    unzip = Path(nevada.unzipdir)
    mid = nevada.model_identifier
    args = [nevada.guid, str(nevada.vr("z")), "7200", "1"]
    res = unzip / "resources"

    linux = subprocess.run([str(native), str(unzip / "binaries" / "linux64" / f"{mid}.so"),
                            res.as_uri(), *args], capture_output=True, text=True, timeout=300)
    assert linux.returncode == 0, linux.stderr

    wine = tool("wine64", "/usr/lib/wine/wine64")
    env = dict(os.environ, WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=",
               WINEPREFIX=str(ROOT / "target" / "wine-prefix"))
    # Wine maps the Unix root to drive Z:.
    win_res = "file:///Z:" + res.as_posix()
    win_dll = "Z:" + (unzip / "binaries" / "win64" / f"{mid}.dll").as_posix()
    win = subprocess.run([wine, str(exe), win_dll, win_res, *args], capture_output=True,
                         text=True, timeout=600, env=env)
    assert win.returncode == 0, f"exit {win.returncode}\n{win.stdout[-2000:]}\n{win.stderr[-4000:]}"
    return parse_driver(linux.stdout), parse_driver(win.stdout)


def test_wine_dll_flies_and_restores_its_state(flights):
    _, (z, restored) = flights
    assert len(z) == 7200 and z[-1][0] == 7200.0
    assert restored == ["restored getFMUstate identical", "restored deserialized identical"]
    # the Nevada flight climbs from the 1300 m launch elevation (more than 300 m in the 2 h
    # from sunrise: the dawn surface inversion holds it low for the first hour,
    # docs/environment.md)
    assert max(v for _, v in z) > 1600.0


def launch_sensitivity(nevada) -> float:
    """How far the Linux library's own default flight moves when the launch altitude moves by
    1e-9 m: the size to which this flight amplifies a last-bit difference [m]."""
    z0 = float(nevada.variables["z0"].start)

    def fly(start_values):
        r = simulate_fmu(str(nevada.path), stop_time=7200, output_interval=1, step_size=1,
                         start_values=start_values, output=["z"])
        return r["z"]

    a, b = fly({}), fly({"z0": z0 + 1e-9})
    return float(max(abs(x - y) for x, y in zip(a, b)))


def test_wine_dll_matches_the_linux_library(flights, nevada):
    (zl, restored_linux), (zw, _) = flights
    assert restored_linux == ["restored getFMUstate identical", "restored deserialized identical"]
    assert [t for t, _ in zl] == [t for t, _ in zw]
    diff = max(abs(a - b) for (_, a), (_, b) in zip(zl, zw))
    # The two C runtimes' libm (glibc, mingw-w64/msvcrt) may round exp/pow/sin differently
    # in the last bit. With inputs held the two hours differed by 1.3e-10 m; with the
    # built-in environment (sun position and fluxes through sin/cos/exp/pow at every
    # right-hand side) the flight amplifies such bits as its climb speeds up after 1.5 h:
    # 1.3e-2 m after two hours, as much as a 1e-9 m change of the launch altitude moves the
    # Linux flight itself (1.5e-2 m; docs/platforms.md). Three times that sensitivity (and at
    # least 1 mm) still catches a real divergence (a wrong branch or event: metres).
    bound = max(1e-3, 3.0 * launch_sensitivity(nevada))
    assert diff < bound, f"max |z_win64 - z_linux64| = {diff} m, bound {bound} m"


# Every run of an importer extracts the archive (fmpy's simulate_fmu does, per call), so the
# FMU is kept small: both platforms' libraries, the baked shape table and the documentation
# together in 1 MB.
FMU_SIZE_LIMIT = 1_000_000


def test_the_default_fmu_with_both_platforms_is_at_most_1_mb():
    with zipfile.ZipFile(NEVADA_FMU) as z:
        names = z.namelist()
    assert "binaries/linux64/aerobot.so" in names and "binaries/win64/aerobot.dll" in names, names
    size = NEVADA_FMU.stat().st_size
    assert size <= FMU_SIZE_LIMIT, f"{NEVADA_FMU.name} is {size} bytes, more than {FMU_SIZE_LIMIT}"
