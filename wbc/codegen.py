"""Build-once evaluation of CasADi functions into preallocated NumPy arrays, and the compile cache.

Two back ends, chosen by ``mode`` (``controller.codegen``):
- ``"jit"``: the function's C code (CasADi's code generator) is compiled with the system C compiler
  into a shared library, cached on disk under a key made of the generated source, the compiler and
  its flags, then loaded with ``casadi.external``; a second start does not recompile.
- ``"vm"``: CasADi's own virtual machine, for machines without a C compiler.
- ``"auto"``: ``jit`` when a compiler is found, else ``vm``.
In all cases the call goes through ``Function.buffer()``: no NumPy <-> DM conversion per call.

The cache is not trusted blindly: it must be a directory that only its user can write (created
0700; one owned by another user or writable by others is not used), each library is installed with
a digest of its bytes beside it (``<name>.sha256``) and checked before it is loaded, and a library or
digest that another user could have written, that is missing its digest, does not match it, or
cannot be loaded is rebuilt. When compiling fails, or the cache cannot be used (not a directory,
read-only, unsafe), the function falls back to CasADi's VM with a warning that says why.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

from robots.errors import UnknownNameError

MODES = ("auto", "jit", "vm")
CFLAGS = tuple(os.environ.get("LEGGED_WAITER_CFLAGS", "-O2 -fPIC -shared -fno-math-errno").split())
"""Compiler flags of the generated functions ($LEGGED_WAITER_CFLAGS overrides them). -O1 compiles these
long straight-line functions 1.6x faster but the tick's call runs about 10 % slower; neither
contracts floating-point operations, so both give the same bits. The first start's compile time
is shortened instead by compiling the robot terms beside the controller's tick
(``BufferedFunction(background=True)``)."""
SOURCE_CFLAGS = tuple(os.environ.get("LEGGED_WAITER_CFLAGS", "-O3 -fPIC -shared -fno-math-errno").split())
"""Compiler flags of the package's own C (:func:`compile_source`: loops over the QP's blocks and the
state's arrays, small to compile): -O3 vectorises their element-wise loops (no contraction, no
reassociation: the same bits), the structured solve about 8 % faster than at -O2."""


class CompileError(RuntimeError):
    """The C compiler failed (the message quotes its error output), or the cache cannot be used."""


class CacheError(CompileError):
    """The compile cache is not a private, writable directory: the functions run in CasADi's VM."""


def _not_private(path: Path) -> str:
    """Why ``path`` could be written by someone other than this user ('' when it cannot)."""
    st = path.stat()
    if st.st_uid != os.getuid():
        return f"owned by uid {st.st_uid}, not by this user (uid {os.getuid()})"
    if st.st_mode & 0o022:
        return f"writable by others (mode {st.st_mode & 0o777:o})"
    return ""


def cache_dir() -> Path:
    """Where compiled libraries live: $LEGGED_WAITER_CACHE, else ~/.cache/legged-waiter, created for
    this user only (0700). A path that is not a directory, cannot be created, or is owned or writable
    by another user raises :class:`CacheError` (the caller then runs CasADi's VM)."""
    root = os.environ.get("LEGGED_WAITER_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "legged-waiter")
    path = Path(root)
    try:
        path.mkdir(parents=True, exist_ok=True, mode=0o700)
    except FileExistsError:
        raise CacheError(f"the compile cache {path} is not a directory (set LEGGED_WAITER_CACHE to a directory)") from None
    except OSError as exc:
        raise CacheError(f"the compile cache {path} cannot be created ({exc.strerror})") from None
    why = _not_private(path)
    if why:
        raise CacheError(f"the compile cache {path} is {why}, so a library in it could be replaced: not used "
                         f"(chmod 700 it, or set LEGGED_WAITER_CACHE to a directory of your own)")
    return path


def c_compiler() -> str | None:
    """Path of the system C compiler ($CC, cc, gcc or clang), or None."""
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def resolve_mode(mode: str) -> str:
    """``controller.codegen`` -> "jit" or "vm"."""
    if mode not in MODES:
        raise UnknownNameError("controller.codegen", mode, MODES)
    if mode == "auto":
        return "jit" if c_compiler() else "vm"
    return mode


def generate_c(f: ca.Function, directory: Path, name: str | None = None) -> Path:
    """Write the C source of ``f`` (self-contained, with a header) into ``directory``; return its path."""
    name = name or f.name()
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long int"})
    cg.add(f)
    directory.mkdir(parents=True, exist_ok=True)
    cg.generate(str(directory) + os.sep)
    return directory / f"{name}.c"


def daqp_link() -> tuple[str, ...]:
    """Compiler arguments for C code that calls DAQP (CasADi's daqp conic): the DAQP that CasADi's
    wheel ships, linked statically when its archive is there (the library then depends on nothing
    outside itself), else dynamically with a run path to CasADi's directory."""
    root = Path(ca.__file__).resolve().parent
    static = root / "libdaqpstat.a"
    if static.is_file():
        return (f"-I{root / 'include'}", str(static), "-Wl,--exclude-libs,ALL")
    return (f"-I{root / 'include'}", f"-L{root}", "-ldaqp", f"-Wl,-rpath,{root}")


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _verified(lib: Path) -> bool:
    """The cached library and its digest are files only this user can write (in a directory only this
    user can write, :func:`cache_dir`), and the library matches the digest recorded when it was installed."""
    stamp = lib.with_suffix(".sha256")
    try:
        return (lib.is_file() and stamp.is_file() and not lib.is_symlink() and not stamp.is_symlink()
                and not _not_private(lib) and not _not_private(stamp) and stamp.read_text().strip() == _digest(lib))
    except OSError:
        return False


def _install(cc: str, src: Path, lib: Path, link: tuple[str, ...], flags: tuple[str, ...]) -> None:
    """Compile ``src`` beside ``lib`` and move it (then its digest) into place atomically."""
    tmp_lib = lib.with_name(f".{lib.name}.{os.getpid()}.tmp")
    cmd = [cc, *flags, str(src), "-o", str(tmp_lib), *link, "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        tmp_lib.unlink(missing_ok=True)
        err = (res.stderr or res.stdout).strip().splitlines()
        raise CompileError(f"{Path(cc).name} failed on {src.name} (exit {res.returncode}): " + " | ".join(err[-6:]))
    digest = _digest(tmp_lib)
    tmp_stamp = lib.with_name(f".{lib.stem}.sha256.{os.getpid()}.tmp")
    tmp_stamp.write_text(digest + "\n")
    os.replace(tmp_lib, lib)  # atomic: concurrent workers never load a torn library
    os.replace(tmp_stamp, lib.with_suffix(".sha256"))


def _cached_library(cc: str, src: Path, name: str, link: tuple[str, ...], notice: str,
                    flags: tuple[str, ...] = CFLAGS) -> tuple[Path, bool]:
    """The verified library of C file ``src`` in the cache, compiled with ``flags`` (and ``notice``
    printed) unless it is there; keyed by the source, the flags, the compiler and the archives
    ``link`` names."""
    code = src.read_bytes() + b"".join(Path(a).read_bytes() for a in link if Path(a).is_file())
    key = hashlib.sha256(code + " ".join((*flags, *link)).encode() + cc.encode()).hexdigest()[:20]
    lib = cache_dir() / f"{name}_{key}.so"
    cached = _verified(lib)
    if not cached:
        if notice:
            print(notice.format(kb=src.stat().st_size // 1024, dir=lib.parent), file=sys.stderr, flush=True)
        try:
            _install(cc, src, lib, link, flags)
        except OSError as exc:  # a read-only or full cache
            raise CacheError(f"the compile cache {lib.parent} cannot be written ({exc.strerror or exc})") from None
    return lib, cached


def _compiler(what: str) -> str:
    cc = c_compiler()
    if cc is None:
        raise CompileError(f"no C compiler found for {what} (set $CC, or use controller.codegen = 'vm')")
    return cc


def compile_cached(f: ca.Function, link: tuple[str, ...] = (), notice: bool = True) -> tuple[ca.Function, float, bool, Path]:
    """Compile ``f`` to a shared library (cached, verified); return (external function, seconds,
    was_cached, the library's path).

    ``link``: extra compiler arguments (include directories, static libraries). Raises
    :class:`CompileError` when there is no compiler or the compiler fails.
    """
    cc = _compiler(f.name())
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        msg = (f"legged-waiter: compiling {f.name()} ({{kb}} kB of C; seconds, once) into {{dir}} "
               "(set LEGGED_WAITER_CACHE to move it); later runs load it from there") if notice else ""
        lib, cached = _cached_library(cc, generate_c(f, Path(tmp)), f.name(), link, msg)
    try:
        ext = ca.external(f.name(), str(lib))
    except RuntimeError:
        if not cached:
            raise
        lib.unlink(missing_ok=True)  # verified but unloadable (e.g. another machine's build): rebuild once
        return compile_cached(f, link, notice)
    return ext, time.perf_counter() - t0, cached, lib


def compile_source(src: Path, link: tuple[str, ...] = (), notice: bool = True) -> tuple[Path, float, bool]:
    """Compile the C file ``src`` (one of this package's own) to a cached, verified shared library;
    return (library path, seconds, was_cached). Raises :class:`CompileError` like
    :func:`compile_cached`."""
    cc = _compiler(src.name)
    t0 = time.perf_counter()
    lib, cached = _cached_library(cc, src, src.stem, link, f"legged-waiter: compiling {src.name} into {{dir}} (once)" if notice else "",
                                  SOURCE_CFLAGS)
    return lib, time.perf_counter() - t0, cached


_LOADED: dict[tuple, ctypes.CDLL] = {}


def load_source(src: Path, link: tuple[str, ...] = (), notice: bool = True) -> ctypes.CDLL:
    """:func:`compile_source` of ``src`` loaded (once per process: later calls return the same
    library). Raises :class:`CompileError`, or OSError when the library does not load."""
    key = (Path(src), tuple(link))
    if key not in _LOADED:
        _LOADED[key] = ctypes.CDLL(str(compile_source(src, link, notice)[0]))
    return _LOADED[key]


_OPTIONAL: dict[Path, ctypes.CDLL | None] = {}


def optional_source(src: Path, signatures: dict[str, tuple], link: tuple[str, ...] = ()) -> ctypes.CDLL | None:
    """:func:`load_source` of ``src`` with its functions' ``(restype, argtypes)`` set, or None (once
    per process) when there is no C compiler, no usable cache or the library does not load: the
    caller then takes its numpy path."""
    from robots.errors import WaiterError

    src = Path(src)
    if src not in _OPTIONAL:
        try:
            lib = load_source(src, link, notice=False)
            for name, (restype, argtypes) in signatures.items():
                fn = getattr(lib, name)
                fn.restype, fn.argtypes = restype, argtypes
        except (CompileError, WaiterError, OSError, AttributeError):
            lib = None
        _OPTIONAL[src] = lib
    return _OPTIONAL[src]


class BufferedFunction:
    """A CasADi function evaluated in place: write ``inputs[i]``, call, read ``outputs[i]``.

    Matrix outputs are exposed as (rows, cols) views of column-major buffers. ``inputs`` and
    ``outputs`` may be given (flat float arrays of the right sizes) so that the function reads and
    writes other objects' memory directly. ``link``: extra compiler arguments for the JIT mode.
    Calling returns CasADi's status: 0 on success (a nested solver that fails makes it nonzero; the
    outputs computed before that solver are then written, the later ones keep their old values).
    A function of SX operations alone (no call of another function in its graph) cannot fail: its
    call returns 0 without asking CasADi (the status read costs more than the evaluation's trigger).
    """

    def __init__(self, f: ca.Function, mode: str = "auto", *, inputs: list | None = None, outputs: list | None = None,
                 link: tuple[str, ...] = (), background: bool = False) -> None:
        self._source, self._link = f, link
        self._cannot_fail = f.is_a("SXFunction") and not f.get_function()
        self.mode = resolve_mode(mode)
        self.compile_time_s = 0.0
        self.cache_hit = False
        self.library: Path | None = None
        """The compiled library (JIT mode), for :meth:`native`."""
        self.fallback_reason = ""
        self._compiling: threading.Thread | None = None
        if self.mode == "jit" and background:  # compile beside the caller's other set-up; bound at the first use
            self._compiling = threading.Thread(target=self._compile, name=f"compile {f.name()}", daemon=True)
            self._compiling.start()
        else:
            self._compile()
        self.inputs = list(inputs) if inputs is not None else [np.zeros(f.nnz_in(i)) for i in range(f.n_in())]
        for i, a in enumerate(self.inputs):
            if a.size != f.nnz_in(i) or a.dtype != np.float64 or not a.flags.c_contiguous:
                raise ValueError(f"input {f.name_in(i)} of {f.name()}: expected {f.nnz_in(i)} contiguous floats")
        flat = list(outputs) if outputs is not None else [None] * f.n_out()
        self._out_buffers = []
        for i in range(f.n_out()):
            buf = flat[i] if i < len(flat) and flat[i] is not None else np.zeros(f.nnz_out(i))
            if buf.size != f.nnz_out(i):
                raise ValueError(f"output {f.name_out(i)} of {f.name()}: expected {f.nnz_out(i)} floats")
            self._out_buffers.append(buf)
        self.outputs = [b if f.size2_out(i) == 1 else b.reshape(f.size2_out(i), f.size1_out(i)).T
                        for i, b in enumerate(self._out_buffers)]
        self.names_out = [f.name_out(i) for i in range(f.n_out())]
        if self._compiling is None:
            self._bind_buffers()

    def _compile(self) -> None:
        """``self.f``: the compiled library's function (JIT), or the symbolic one in CasADi's VM."""
        f = self._source
        if self.mode != "jit":
            self.f = f
            return
        try:
            self.f, self.compile_time_s, self.cache_hit, self.library = compile_cached(f, self._link)
        except CompileError as exc:
            warnings.warn(f"{exc}; evaluating {f.name()} in CasADi's VM instead (slower)", RuntimeWarning, stacklevel=3)
            self.fallback_reason = str(exc)
            self.mode, self.f = "vm", f

    def _bind_buffers(self) -> None:
        self._buf, self._trigger = self.f.buffer()
        for i, a in enumerate(self.inputs):
            if a.size:
                self._buf.set_arg(i, memoryview(a))
        for i, b in enumerate(self._out_buffers):
            if b.size:  # an empty output (e.g. no cones) has no buffer to bind
                self._buf.set_res(i, memoryview(b))
        self._ret = self._buf.ret

    def wait(self) -> None:
        """Finish a background compile and bind the buffers (done by the first call otherwise)."""
        if self._compiling is not None:
            self._compiling.join()
            self._compiling = None
            self._bind_buffers()

    def __call__(self) -> int:
        if self._compiling is not None:
            self.wait()
        self._trigger()
        return 0 if self._cannot_fail else self._ret()

    def output(self, name: str) -> np.ndarray:
        return self.outputs[self.names_out.index(name)]

    def native(self) -> "NativeCall | None":
        """The compiled function's own C entry point with this object's buffers bound, for C code
        that evaluates it in place (several functions in one call from Python); None outside the
        JIT mode, for a function that can fail (its status is CasADi's to report), or for a library
        whose entry point is not CasADi's calling convention with 8-byte integers and reals."""
        self.wait()
        if self.mode != "jit" or self.library is None or not self._cannot_fail:
            return None
        try:
            return NativeCall(self.library, self._source.name(), self.inputs, self._out_buffers)
        except (CompileError, OSError, AttributeError):
            return None

    def output_buffer(self, name: str) -> np.ndarray:
        """The flat (column-major) buffer of output ``name``, for C code that reads it in place."""
        return self._out_buffers[self.names_out.index(name)]


class NativeCall:
    """A generated function's C entry point (``int f(const double **arg, double **res, casadi_int
    *iw, double *w, int mem)``, CasADi's calling convention) with its argument and result pointer
    arrays bound to given buffers and its work arrays allocated: :attr:`address` and
    :attr:`pointers` (a C array: arg, res, iw, w) are what C code calls it with. The same library the
    external function loaded, so the same code evaluates."""

    def __init__(self, library: Path, name: str, inputs: list[np.ndarray], outputs: list[np.ndarray]) -> None:
        self._lib = lib = ctypes.CDLL(str(library))
        if lib[f"{name}_casadi_int_size"]() != 8 or lib[f"{name}_casadi_real_size"]() != 8:
            raise CompileError(f"{name}: the generated code's integer or real is not 8 bytes")
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work = lib[f"{name}_work"]
        work.argtypes = [ctypes.POINTER(ctypes.c_longlong)] * 4
        if work(*sizes) != 0:
            raise CompileError(f"{name}: its work sizes are not available")
        sz_arg, sz_res, sz_iw, sz_w = (int(v.value) for v in sizes)
        address = lambda a: a.ctypes.data if a.size else None  # noqa: E731 - an empty buffer: NULL
        self.arg = (ctypes.c_void_p * max(1, sz_arg))(*[address(a) for a in inputs])
        self.res = (ctypes.c_void_p * max(1, sz_res))(*[address(b) for b in outputs])
        self.iw = np.zeros(max(1, sz_iw), dtype=np.int64)
        self.w = np.zeros(max(1, sz_w))
        self._keep = (inputs, outputs)
        self.address = ctypes.cast(lib[name], ctypes.c_void_p).value
        self.pointers = (ctypes.c_void_p * 4)(ctypes.addressof(self.arg), ctypes.addressof(self.res), self.iw.ctypes.data,
                                              self.w.ctypes.data)
