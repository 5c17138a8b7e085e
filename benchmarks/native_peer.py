"""Build and run the native peer (``benchmarks/native/pin_native.cpp``), parse its output.

The C++ loop calls the installed ``libpinocchio_default.so`` (the one behind ``import
pinocchio``) with no Python in the timed region. Headers: Pinocchio's and Boost's come
with the wheels (``cmeel.prefix/include``); Eigen's and urdfdom's headers do not, so
they are installed from PyPI (``cmeel-eigen``, ``cmeel-urdfdom-headers``, headers only)
into ``build/native-headers`` the first time, unless already in ``cmeel.prefix``.

Flags: ``-O3 -DNDEBUG`` and no ``-march``: the pin wheel is a CMake Release build
(``-O3 -DNDEBUG``) for baseline x86-64 (its ``libpinocchio_default.so`` holds no AVX
instruction), and Eigen's alignment (hence the layout of Pinocchio's ``Data``) follows
``-march``, so compiling ours with ``-march=native`` could break the ABI with the
library. The binary is cached under ``build/`` keyed by the source, the flags and the
pin version (compiling takes 1-3 minutes on 2 shared cores).
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "native" / "pin_native.cpp"
BUILD = HERE.parent / "build"
HEADER_PACKAGES = ("cmeel-eigen==3.4.1", "cmeel-urdfdom-headers==3.0.0")
FLAGS = ("-std=c++17", "-O3", "-DNDEBUG")
#: Pinocchio's CMake target's interface definitions (pinocchioTargets.cmake): the
#: explicit template instantiation makes the calls go to libpinocchio_default.so.
DEFINES = (
    "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION",
    "-DPINOCCHIO_WITH_URDFDOM",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
)
LIBS = ("-lpinocchio_default", "-lpinocchio_parsers", "-lurdfdom_model")


@dataclass(frozen=True)
class NativeRun:
    """One run of the native benchmark: µs per state for each algorithm."""

    nq: int
    nv: int
    median_us: dict[str, float]
    min_us: dict[str, float]
    B: int
    repeats: int


def parse_output(text: str) -> NativeRun:
    """Parse pin_native's tab-separated output (``model``, ``result`` and ``checksum`` lines).

    Raises:
        ValueError: no ``model`` line or no ``result`` line.
    """
    nq = nv = None
    med: dict[str, float] = {}
    low: dict[str, float] = {}
    B = repeats = 0
    for line in text.splitlines():
        parts = line.strip().split("\t")
        if parts[0] == "model" and len(parts) >= 3:
            nq, nv = int(parts[1]), int(parts[2])
        elif parts[0] == "result" and len(parts) == 6:
            med[parts[1]] = float(parts[2])
            low[parts[1]] = float(parts[3])
            B, repeats = int(parts[4]), int(parts[5])
    if nq is None or nv is None or not med:
        raise ValueError(f"not pin_native output: {text[:200]!r}")
    return NativeRun(nq, nv, med, low, B, repeats)


def cmeel_prefix() -> Path | None:
    """The wheels' install prefix (``site-packages/cmeel.prefix``), if pinocchio is installed."""
    try:
        files = metadata.files("libpinocchio") or []
    except metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == "libpinocchio_default.so":
            return Path(str(f.locate())).resolve().parent.parent
    return None


def _headers(prefix: Path) -> list[Path]:
    """Include directories for Eigen and urdfdom; installs them under build/ if missing."""
    need = {"eigen3": "Eigen/Core", "urdfdom_headers": "urdf_model/model.h"}
    if all((prefix / "include" / d / f).exists() for d, f in need.items()):
        return [prefix / "include" / d for d in need]
    local = BUILD / "native-headers"
    inc = local / "cmeel.prefix" / "include"
    if not all((inc / d / f).exists() for d, f in need.items()):
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
             "--no-deps", "--target", str(local), *HEADER_PACKAGES],
            check=True, capture_output=True, text=True,
        )  # fmt: skip
    return [inc, inc / "eigen3", inc / "urdfdom_headers"]


def command(prefix: Path, includes: list[Path], out: Path) -> list[str]:
    """The g++ command line that builds pin_native."""
    return [
        "g++", *FLAGS, *DEFINES, f"-I{prefix / 'include'}", *(f"-I{p}" for p in includes),
        str(SOURCE), "-o", str(out), f"-L{prefix / 'lib'}", f"-Wl,-rpath,{prefix / 'lib'}",
        *LIBS,
    ]  # fmt: skip


def build() -> tuple[Path | None, str]:
    """Compile pin_native (cached); return (binary or None, what happened)."""
    if shutil.which("g++") is None:
        return None, "no g++"
    prefix = cmeel_prefix()
    if prefix is None:
        return None, "libpinocchio not installed"
    try:
        includes = _headers(prefix)
    except subprocess.CalledProcessError as exc:
        return None, f"headers not installable: {exc.stderr.strip()[-200:]}"
    key = hashlib.sha256(
        SOURCE.read_bytes() + " ".join(FLAGS + DEFINES).encode()
        + metadata.version("libpinocchio").encode()
    ).hexdigest()[:12]  # fmt: skip
    out = BUILD / f"pin_native-{key}"
    cmd = command(prefix, includes, out)
    if out.exists():
        return out, "cached: " + " ".join(cmd)
    BUILD.mkdir(exist_ok=True)
    print("compiling the native peer (1-3 min):", " ".join(cmd), flush=True)
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        return None, "compile failed: " + res.stderr.strip()[-400:]
    return out, " ".join(cmd)


def run(
    binary: Path, urdf: str | Path, B: int, repeats: int, seed: int, freeflyer: bool,
    algorithms: str = "",
) -> NativeRun:
    """Run pin_native on one URDF (``algorithms``: a comma-separated subset) and parse it."""
    cmd = [str(binary), str(urdf), str(B), str(repeats), str(seed)]
    cmd.append("freeflyer" if freeflyer else "fixed")
    if algorithms:
        cmd.append(algorithms)
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return parse_output(res.stdout)
