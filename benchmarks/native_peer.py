"""Build and load the native peer (``benchmarks/native/pin_native.cpp``, a shared library).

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

import ctypes
import hashlib
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "native" / "pin_native.cpp"
BUILD = HERE.parent / "build"
HEADER_PACKAGES = ("cmeel-eigen==3.4.1", "cmeel-urdfdom-headers==3.0.0")
FLAGS = ("-std=c++17", "-O3", "-DNDEBUG", "-shared", "-fPIC")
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
    """Compile pin_native as a shared library (cached); return (path or None, how)."""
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
    out = BUILD / f"pin_native-{key}.so"
    cmd = command(prefix, includes, out)
    if out.exists():
        return out, "cached: " + " ".join(cmd)
    BUILD.mkdir(exist_ok=True)
    print("compiling the native peer (1-3 min):", " ".join(cmd), flush=True)
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        return None, "compile failed: " + res.stderr.strip()[-400:]
    return out, " ".join(cmd)


class NativeLib:
    """The compiled peer, loaded with ctypes (its loops run without the GIL)."""

    def __init__(self, path: Path) -> None:
        lib = ctypes.CDLL(str(path))
        lib.pn_load.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_uint]
        lib.pn_load.restype = ctypes.c_void_p
        lib.pn_error.restype = ctypes.c_char_p
        lib.pn_name.argtypes = [ctypes.c_int]
        lib.pn_name.restype = ctypes.c_char_p
        for f in (lib.pn_nq, lib.pn_nv, lib.pn_free):
            f.argtypes = [ctypes.c_void_p]
        lib.pn_run.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
        lib.pn_run.restype = ctypes.c_double
        self.lib = lib
        self.algorithms = [lib.pn_name(k).decode() for k in range(lib.pn_count())]

    def load(self, urdf: str | Path, freeflyer: bool, B: int, seed: int) -> NativeModel:
        """Build the model from the URDF (free-flyer root or fixed) and draw B states."""
        h = self.lib.pn_load(str(urdf).encode(), int(freeflyer), B, seed)
        if not h:
            raise RuntimeError(f"pin_native: {self.lib.pn_error().decode()}")
        return NativeModel(self, h, B)


@dataclass
class NativeModel:
    """One model and its states inside the library."""

    native: NativeLib
    handle: int
    B: int

    @property
    def nv(self) -> int:
        return int(self.native.lib.pn_nv(self.handle))

    def case(self, algorithm: str, n: int) -> tuple[Callable[[], float], int]:
        """``(fn, n)``: ``fn()`` runs ``algorithm`` on the first n (≤ B) states."""
        if n > self.B:
            raise ValueError(f"{n} states asked, {self.B} drawn")
        k = self.native.algorithms.index(algorithm)
        run, h = self.native.lib.pn_run, self.handle
        return (lambda: run(h, k, n)), n

    def close(self) -> None:
        self.native.lib.pn_free(self.handle)


def main(argv: list[str] | None = None) -> int:
    """``python benchmarks/native_peer.py URDF [B] [freeflyer]``: µs per state, by hand."""
    import time

    args = sys.argv[1:] if argv is None else argv
    path, how = build()
    if path is None:
        print(how)
        return 1
    B = int(args[1]) if len(args) > 1 else 10000
    model = NativeLib(path).load(args[0], "freeflyer" in args, B, 0)
    for name in model.native.algorithms:
        fn, n = model.case(name, B)
        fn()
        samples = []
        for _ in range(5):
            t0 = time.perf_counter()
            fn()
            samples.append((time.perf_counter() - t0) / n * 1e6)
        print(f"{name}\t{sorted(samples)[2]:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
