"""Build-once evaluation of CasADi functions into preallocated NumPy arrays, and the compile cache.

Two back ends, chosen by ``mode`` (``controller.codegen``):
- ``"jit"``: the function's C code (CasADi's code generator) is compiled with the system C compiler
  into a shared library, cached on disk under a key made of the generated source, the compiler and
  its flags, then loaded with ``casadi.external``; a second start does not recompile. Large
  functions are compiled in two tiers: quickly on the first start, optimised by a detached job for
  the next (:data:`QUICK_CFLAGS`).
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
import json
import os
import shutil
import sys
import tempfile
import threading
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

from robots.errors import UnknownNameError

from .library_install import MAX_WAIT_S, alive, claim_path, digest, install

MODES = ("auto", "jit", "vm")
CFLAGS = tuple(os.environ.get("LEGGED_WAITER_CFLAGS", "-O2 -fPIC -shared -fno-math-errno").split())
"""Compiler flags of the generated functions ($LEGGED_WAITER_CFLAGS overrides them, and then every
function is compiled once with them, untiered)."""
QUICK_CFLAGS = () if "LEGGED_WAITER_CFLAGS" in os.environ else ("-O1", "-fPIC", "-shared", "-fno-math-errno")
"""The first start's tier of a large generated function (:data:`TIERED_MIN_BYTES`): -O1 compiles
these long straight-line functions about 1.6x faster than -O2 and its call runs about 10 % slower;
neither contracts floating-point operations (no FMA without -march on x86-64, no reassociation), so
both tiers give the same bits. The -O2 library is then built by a detached job into the cache once
this process has ended (:data:`DEFER_OPTIMISED`) and loaded from the next start on
(:func:`compile_cached`)."""
DEFER_OPTIMISED = True
"""The detached job of the optimised tier waits for this process to end (at most
:data:`~wbc.library_install.MAX_WAIT_S`) before it compiles: it then takes no core from this
process's set-up or its run."""
TIERED_MIN_BYTES = 200_000
"""Generated C at least this large is compiled in two tiers (the QP function, the robot terms);
smaller functions compile in well under a second and are built once at -O2."""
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


def _verified(lib: Path) -> bool:
    """The cached library and its digest are files only this user can write (in a directory only this
    user can write, :func:`cache_dir`), and the library matches the digest recorded when it was installed."""
    stamp = lib.with_suffix(".sha256")
    try:
        return (lib.is_file() and stamp.is_file() and not lib.is_symlink() and not stamp.is_symlink()
                and not _not_private(lib) and not _not_private(stamp) and stamp.read_text().strip() == digest(lib))
    except OSError:
        return False


def source_digest(src: Path, link: tuple[str, ...] = ()) -> str:
    """What a library of C file ``src`` is built from: the source and the archives ``link`` names."""
    h = hashlib.sha256(src.read_bytes())
    for a in link:
        if Path(a).is_file():
            h.update(Path(a).read_bytes())
    return h.hexdigest()


def _library_at(cc: str, source: str, name: str, link: tuple[str, ...], flags: tuple[str, ...]) -> Path:
    key = hashlib.sha256(" ".join((source, *flags, *link, cc)).encode()).hexdigest()[:20]
    return cache_dir() / f"{name}_{key}.so"


def library_path(cc: str, src: Path, name: str, link: tuple[str, ...], flags: tuple[str, ...]) -> Path:
    """Where the library of C file ``src`` compiled by ``cc`` with ``flags`` lives in the cache: keyed
    by the source, the flags, the compiler and the archives ``link`` names."""
    return _library_at(cc, source_digest(src, link), name, link, flags)


def _index_path(name: str, index: str) -> Path:
    return cache_dir() / f"{name}_{hashlib.sha256(index.encode()).hexdigest()[:20]}.index"


def indexed_library(name: str, index: str, link: tuple[str, ...] = ()) -> Path | None:
    """The verified optimised (:data:`CFLAGS`) library that :func:`compile_cached` recorded for the
    function ``name`` under ``index`` (a digest of everything the function is built from), or None
    (no compiler, no usable cache, no record, or its library missing or not verified): a caller can
    then load the function without building its expression graph again."""
    cc = c_compiler()
    if cc is None:
        return None
    try:
        path = _index_path(name, index)
        if not path.is_file() or path.is_symlink() or _not_private(path):
            return None
        lib = _library_at(cc, str(json.loads(path.read_text())["source"]), name, link, CFLAGS)
    except (OSError, ValueError, KeyError, TypeError, CompileError):
        return None
    return lib if _verified(lib) else None


def _record_index(name: str, index: str, source: str) -> None:
    path = _index_path(name, index)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps({"source": source}) + "\n")
        os.replace(tmp, path)
    except OSError:  # a read-only cache: the next start builds the graph again
        tmp.unlink(missing_ok=True)


def _build(cc: str, src: Path, lib: Path, link: tuple[str, ...], flags: tuple[str, ...], notice: str, how: str = "") -> None:
    if notice:
        print(notice.format(kb=src.stat().st_size // 1024, dir=lib.parent, how=how), file=sys.stderr, flush=True)
    try:
        error = install(cc, src, lib, link, flags)
    except OSError as exc:  # a read-only or full cache
        raise CacheError(f"the compile cache {lib.parent} cannot be written ({exc.strerror or exc})") from None
    if error:
        raise CompileError(error)


def _cached_library(cc: str, src: Path, name: str, link: tuple[str, ...], notice: str,
                    flags: tuple[str, ...] = CFLAGS) -> tuple[Path, bool]:
    """The verified library of C file ``src`` in the cache (and whether it was there), compiled with
    ``flags`` (``notice`` printed) unless it is. Generated C of :data:`TIERED_MIN_BYTES` or more is
    tiered: while its ``flags`` library is missing, its :data:`QUICK_CFLAGS` library is used (compiled
    now if it is missing too) and the ``flags`` one is built by a detached job for later starts."""
    lib = library_path(cc, src, name, link, flags)
    if _verified(lib):
        return lib, True
    if QUICK_CFLAGS and flags == CFLAGS and src.stat().st_size >= TIERED_MIN_BYTES and hasattr(os, "posix_spawn"):
        quick = library_path(cc, src, name, link, QUICK_CFLAGS)
        cached = _verified(quick)
        if not cached:
            _build(cc, src, quick, link, QUICK_CFLAGS, notice, f" at {QUICK_CFLAGS[0]}, its {flags[0]} build in the "
                   "background after this run, for the next start")
        _build_later(cc, src, lib, link, flags)
        return quick, cached
    _build(cc, src, lib, link, flags, notice)
    return lib, False


def _claimed(claim: Path) -> bool:
    """Whether a live job holds ``claim`` (a claim being written, or of a job that died, is not held
    after a minute)."""
    try:
        text, age = claim.read_text().strip(), time.time() - claim.stat().st_mtime
    except OSError:
        return False
    if not text.isdigit():
        return age < 60
    return alive(int(text)) and age < MAX_WAIT_S + 1200  # a job waits, then compiles for well under 20 min


def _build_later(cc: str, src: Path, lib: Path, link: tuple[str, ...], flags: tuple[str, ...]) -> None:
    """Start a detached job (:mod:`wbc.library_install`) that builds ``lib`` from a copy of ``src``,
    unless another live job has claimed it; a cache that cannot take the claim or the copy gets no job."""
    claim = claim_path(lib)
    for _ in range(2):
        try:
            fd = os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
            break
        except FileExistsError:
            if _claimed(claim):
                return
            claim.unlink(missing_ok=True)
        except OSError:
            return
    else:
        return
    try:
        copy = lib.with_name(f".{lib.stem}.c")
        shutil.copyfile(src, copy)
        job = Path(__file__).with_name("library_install.py")
        after = str(os.getpid() if DEFER_OPTIMISED else 0)
        pid = os.posix_spawn(sys.executable, [sys.executable, str(job), cc, str(copy), str(lib), after, *flags, "--", *link],
                             os.environ, setsid=True, file_actions=[(os.POSIX_SPAWN_OPEN, fd_, os.devnull, os.O_RDWR, 0)
                                                                    for fd_ in (0, 1, 2)])
        os.write(fd, str(pid).encode())
    except OSError:
        claim.unlink(missing_ok=True)
    finally:
        os.close(fd)


def _compiler(what: str) -> str:
    cc = c_compiler()
    if cc is None:
        raise CompileError(f"no C compiler found for {what} (set $CC, or use controller.codegen = 'vm')")
    return cc


def compile_cached(f: ca.Function, link: tuple[str, ...] = (), notice: bool = True,
                   index: str | None = None) -> tuple[ca.Function, float, bool, Path]:
    """Compile ``f`` to a shared library (cached, verified); return (external function, seconds,
    was_cached, the library's path).

    ``link``: extra compiler arguments (include directories, static libraries). ``index``: a digest
    of everything ``f`` is built from, under which its source is recorded for
    :func:`indexed_library`. Raises :class:`CompileError` when there is no compiler or the compiler
    fails.
    """
    cc = _compiler(f.name())
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        msg = (f"legged-waiter: compiling {f.name()} ({{kb}} kB of C{{how}}; seconds, once) into {{dir}} "
               "(set LEGGED_WAITER_CACHE to move it); later runs load it from there") if notice else ""
        src = generate_c(f, Path(tmp))
        lib, cached = _cached_library(cc, src, f.name(), link, msg)
        if index is not None:
            _record_index(f.name(), index, source_digest(src, link))
    try:
        ext = ca.external(f.name(), str(lib))
    except RuntimeError:
        if not cached:
            raise
        lib.unlink(missing_ok=True)  # verified but unloadable (e.g. another machine's build): rebuild once
        return compile_cached(f, link, notice, index)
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
                 link: tuple[str, ...] = (), background: bool = False, index: str | None = None) -> None:
        self._source, self._link, self._index = f, link, index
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
        self._bind(f, inputs, outputs)

    @classmethod
    def from_library(cls, library: Path, name: str, *, inputs: list | None = None, outputs: list | None = None,
                     cannot_fail: bool = False) -> "BufferedFunction":
        """The function ``name`` of a verified cached library (:func:`indexed_library`) bound as a
        compiled one is, without its expression graph (``cannot_fail``: the graph was of SX
        operations alone, see the class)."""
        self = cls.__new__(cls)
        f = ca.external(name, str(library))
        self._source, self._link, self._index, self._cannot_fail = f, (), None, cannot_fail
        self.mode, self.compile_time_s, self.cache_hit, self.library, self.fallback_reason = "jit", 0.0, True, library, ""
        self._compiling, self.f = None, f
        self._bind(f, inputs, outputs)
        return self

    def _bind(self, f: ca.Function, inputs: list | None, outputs: list | None) -> None:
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
            self.f, self.compile_time_s, self.cache_hit, self.library = compile_cached(f, self._link, index=self._index)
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
