"""Build-once evaluation of CasADi functions into preallocated NumPy arrays.

Three back ends, chosen by ``mode``:
- ``"jit"``: the function's C code (CasADi's code generator) is compiled with the system C compiler
  into a shared library, cached on disk under a key made of the generated source and the compiler
  flags, then loaded with ``casadi.external``; a second start does not recompile.
- ``"vm"``: CasADi's own virtual machine, for machines without a C compiler.
- ``"auto"``: ``jit`` when a compiler is found, else ``vm``.
In all cases the call goes through ``Function.buffer()``: no NumPy <-> DM conversion per call.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from robots.errors import UnknownNameError

MODES = ("auto", "jit", "vm")
CFLAGS = ("-O2", "-fPIC", "-shared", "-march=x86-64", "-fno-math-errno")


def cache_dir() -> Path:
    """Where compiled libraries live: $LEGGED_WAITER_CACHE, else ~/.cache/legged-waiter."""
    root = os.environ.get("LEGGED_WAITER_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "legged-waiter")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def c_compiler() -> str | None:
    """Path of the system C compiler ($CC, cc, gcc or clang), or None."""
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def generate_c(f: ca.Function, directory: Path, name: str | None = None) -> Path:
    """Write the C source of ``f`` (self-contained, with a header) into ``directory``; return its path."""
    name = name or f.name()
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long int"})
    cg.add(f)
    directory.mkdir(parents=True, exist_ok=True)
    cg.generate(str(directory) + os.sep)
    return directory / f"{name}.c"


def compile_cached(f: ca.Function) -> tuple[ca.Function, float, bool]:
    """Compile ``f`` to a shared library (cached); return (external function, seconds, was_cached)."""
    cc = c_compiler()
    if cc is None:
        raise RuntimeError("no C compiler found (set $CC, or use mode 'vm')")
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        src = generate_c(f, Path(tmp))
        code = src.read_bytes()
        key = hashlib.sha256(code + " ".join(CFLAGS).encode() + cc.encode()).hexdigest()[:20]
        lib = cache_dir() / f"{f.name()}_{key}.so"
        cached = lib.exists()
        if not cached:
            tmp_lib = lib.with_suffix(f".{os.getpid()}.tmp")
            subprocess.run([cc, *CFLAGS, str(src), "-o", str(tmp_lib), "-lm"], check=True, capture_output=True)
            os.replace(tmp_lib, lib)  # atomic: concurrent workers never load a torn library
    return ca.external(f.name(), str(lib)), time.perf_counter() - t0, cached


class BufferedFunction:
    """A CasADi function evaluated in place: write ``inputs[i]``, call, read ``outputs[i]``.

    Matrix outputs are exposed as (rows, cols) views of column-major buffers.
    """

    def __init__(self, f: ca.Function, mode: str = "auto") -> None:
        if mode not in MODES:
            raise UnknownNameError("controller.codegen", mode, MODES)
        if mode == "auto":
            mode = "jit" if c_compiler() else "vm"
        self.mode = mode
        self.compile_time_s = 0.0
        self.cache_hit = False
        if mode == "jit":
            self.f, self.compile_time_s, self.cache_hit = compile_cached(f)
        else:
            self.f = f
        self.inputs = [np.zeros(f.size1_in(i) * f.size2_in(i)) for i in range(f.n_in())]
        self._out_buffers = [np.zeros((f.size2_out(i), f.size1_out(i))) for i in range(f.n_out())]
        self.outputs = [b.T for b in self._out_buffers]
        self.names_out = [f.name_out(i) for i in range(f.n_out())]
        self._buf, self._trigger = self.f.buffer()
        for i, a in enumerate(self.inputs):
            if a.size:
                self._buf.set_arg(i, memoryview(a))
        for i, b in enumerate(self._out_buffers):
            if b.size:  # an empty output (e.g. no cones) has no buffer to bind
                self._buf.set_res(i, memoryview(b.reshape(-1)))

    def __call__(self) -> list[np.ndarray]:
        self._trigger()
        return self.outputs

    def output(self, name: str) -> np.ndarray:
        return self.outputs[self.names_out.index(name)]
