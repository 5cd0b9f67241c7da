"""The simulator's side of the episode loop: the step between two control ticks and the state read.

A control tick (:meth:`benchmarks.episode.loop.Episode.tick`) needs the simulator at two points:
at its start, the new state's kinematics and contacts (``mj_step1``), the state read into the
estimate (:class:`~benchmarks.episode.reader.SimReader`) and the run log's row of that state
(:attr:`~benchmarks.episode.recorder.RunLog.state_rows`); at its end, the rest of the step from the
actuation it wrote (``mj_step2``, then ``mj_step`` for the other substeps) and the log's row of that
step (:attr:`~benchmarks.episode.recorder.RunLog.step_rows`). :meth:`SimStepper.advance` does the
end of tick k and the start of tick k + 1 in one compiled call (``sim_io.c``: MuJoCo's functions by
the addresses the bindings call, the log's rows by ``memcpy``), so that the tick crosses into C
once for the simulator instead of a dozen times; without a C compiler the same calls are made from
Python, in the same order, with the same values. The same call copies the log's rows of the tick's
own arrays once the episode binds them (:meth:`SimStepper.bind_control`: the measured state, the
references, the controller's output) and tests each state it reads for the stop rule's events
(:meth:`SimStepper.stop_bits`; numpy's test of the rows on the Python path). A MuJoCo error inside the compiled call raises
``mujoco.FatalError`` with MuJoCo's message, as the bindings' calls do.
"""

from __future__ import annotations

import ctypes
import time
import types

import mujoco
import numpy as np

from wbc.estimate import StateEstimate

from .reader import ReaderArgs, SimReader, compiled_sim_io
from .recorder import RunLog
from .stop import StopRule, stop_bits, stop_events, tilt_angle


ERROR_SIZE = 1024
"""``WBC_ERROR_SIZE`` of sim_io.c: the bytes of a MuJoCo error message it keeps."""


class _RowCopy(ctypes.Structure):
    """``wbc_row_copy`` of sim_io.c: row i of a log array is ``dst + i * n`` (n bytes)."""

    _fields_ = [("src", ctypes.c_void_p), ("dst", ctypes.c_void_p), ("n", ctypes.c_long)]


class _StopTest(ctypes.Structure):
    """``wbc_stop_test`` of sim_io.c."""

    _fields_ = [(name, ctypes.c_void_p) for name in ("events", "tray_pos", "tray_mat")] \
        + [(name, ctypes.c_long) for name in ("obj_qpos", "base_qpos")] \
        + [(name, ctypes.c_double) for name in ("tray_half_side", "side", "min_height", "max_tilt")]


class _Stepper(ctypes.Structure):
    """``wbc_stepper`` of sim_io.c."""

    _fields_ = [("reader", ReaderArgs), ("model", ctypes.c_void_p), ("data", ctypes.c_void_p), ("step1", ctypes.c_void_p),
                ("step2", ctypes.c_void_p), ("step", ctypes.c_void_p), ("substeps", ctypes.c_long),
                ("before", ctypes.c_void_p), ("after", ctypes.c_void_p), ("control", ctypes.c_void_p),
                ("n_before", ctypes.c_long), ("n_after", ctypes.c_long), ("n_control", ctypes.c_long), ("rows", ctypes.c_long),
                ("step_s", ctypes.c_double), ("step1_s", ctypes.c_double), ("read_s", ctypes.c_double), ("wall", ctypes.c_long), ("user_error", ctypes.c_void_p),
                ("error", ctypes.c_char * ERROR_SIZE), ("stop", _StopTest)]


def _row_copies(pairs) -> ctypes.Array:
    """The (log array, source array) pairs as ``wbc_row_copy`` entries (each row and its source
    contiguous, of one dtype and size)."""
    for dst, src in pairs:
        if dst.dtype != src.dtype or not (dst.flags.c_contiguous and src.flags.c_contiguous) or dst[0].nbytes != src.nbytes:
            raise ValueError("SimStepper: every log row copy needs a contiguous source of the row's dtype and size")
    return (_RowCopy * len(pairs))(*(_RowCopy(src.ctypes.data, dst.ctypes.data, src.nbytes) for dst, src in pairs))


class SimStepper:
    """Steps ``reader``'s scene between ticks and reads its state into ``est``, writing ``log``'s
    simulator rows; ``compiled``: the one-call path when the reader's is (else the Python calls).

    After :meth:`prepare` (tick i's start) or :meth:`advance` (tick i's end and tick i + 1's start),
    :attr:`out` holds the call's figures: ``read_s``, the state read's duration (s), and ``wall``, its
    wall flag (0 or 1); ``step1_s`` and (after :meth:`advance`) ``step_s``, MuJoCo's ``mj_step1`` and
    the rest of the step (s). The compiled call writes them in place (nothing is copied per tick).
    With ``stop`` (the episode's stop rule), :meth:`stop_bits` gives its events of the log's state
    rows: the compiled call tests each state as it reads it (into :attr:`events`, a byte a row).
    """

    def __init__(self, reader: SimReader, log: RunLog, est: StateEstimate, substeps: int, compiled: bool = True,
                 stop: StopRule | None = None) -> None:
        self.reader, self.log, self.est = reader, log, est
        self.m, self.d = reader.scene.model, reader.scene.data
        self.substeps = substeps
        self.stop = stop
        self.events = np.zeros(len(log.data["t"]), np.uint8)
        self._lib = None
        compiled_io = compiled_sim_io() if compiled and reader.compiled else None
        if compiled_io is not None:
            self._lib, functions = compiled_io
            reader_args, self._keep = reader.bound(est)
            self._before, self._after = _row_copies(log.state_rows), _row_copies(log.step_rows)
            self.out = _Stepper(reader_args, self.m._address, self.d._address, functions["mj_step1"], functions["mj_step2"],
                                functions["mj_step"], substeps, ctypes.addressof(self._before), ctypes.addressof(self._after),
                                None, len(self._before), len(self._after), 0, len(log.data["t"]), 0.0, 0.0, 0.0, 0,
                                functions["mju_user_error"])
            if stop is not None:
                sc = reader.scene
                self.out.stop = _StopTest(self.events.ctypes.data, self.d.site_xpos[sc.tray_site].ctypes.data,
                                          self.d.site_xmat[sc.tray_site].ctypes.data, sc.object_qpos, sc.base_qpos, *stop.limits())
            self._ref = ctypes.byref(self.out)
        else:
            self.out = types.SimpleNamespace(step_s=0.0, step1_s=0.0, read_s=0.0, wall=0)
        self.compiled = self._lib is not None

    def prepare(self, i: int) -> None:
        """Tick i's start: ``mj_step1``, the state read, the log's state row i (if the log has it)."""
        if self._lib is not None:
            if self._lib.wbc_prepare(self._ref, i):
                self._raise()
        else:
            self._prepare_python(i)

    def advance(self, i: int) -> None:
        """Tick i's end (the rest of the step from the actuation written, the log's step row i),
        then :meth:`prepare` of tick i + 1."""
        if self._lib is not None:
            if self._lib.wbc_advance(self._ref, i):
                self._raise()
            return
        m, d = self.m, self.d
        t0 = time.perf_counter()
        mujoco.mj_step2(m, d)
        for _ in range(self.substeps - 1):
            mujoco.mj_step(m, d)
        self.out.step_s = time.perf_counter() - t0
        self.log.after_step(i)
        self._prepare_python(i + 1)

    def bind_control(self, pairs) -> bool:
        """Copy these (log array, source array) pairs into row i at the start of :meth:`advance` of
        tick i (the tick's own rows: the caller then writes only the rest); ``()`` stops it. False
        (nothing bound) on the Python path."""
        if self._lib is None:
            return False
        self._control = _row_copies(pairs) if pairs else None
        self.out.control = ctypes.addressof(self._control) if pairs else None
        self.out.n_control = len(pairs)
        return bool(pairs)

    def stop_bits(self, a: int, b: int) -> np.ndarray:
        """The stop rule's events (:func:`~benchmarks.episode.stop.stop_bits`) of the log's state rows
        a to b - 1: those the compiled call wrote, or numpy's on the rows."""
        if self._lib is not None and self.stop is not None:
            return self.events[a:b]
        D, sc = self.log.data, self.reader.scene
        q, obj, base = D["qpos"][a:b], sc.object_qpos, sc.base_qpos
        rel = np.einsum("tji,tj->ti", D["tray_mat"][a:b].reshape(-1, 3, 3), q[:, obj : obj + 3] - D["tray_pos"][a:b])
        return stop_bits(stop_events(rel, q[:, base + 2], tilt_angle(q[:, base + 3 : base + 7]), D["wall_contact"][a:b],
                                     self.stop.side, self.stop.scenario))

    def _raise(self) -> None:
        """A MuJoCo error inside the compiled call, raised as the bindings raise it."""
        raise mujoco.FatalError(self.out.error.decode(errors="replace"))

    def _prepare_python(self, i: int) -> None:
        t0 = time.perf_counter()
        mujoco.mj_step1(self.m, self.d)
        t1 = time.perf_counter()
        self.reader.read(self.est)
        t2 = time.perf_counter()
        out = self.out
        out.step1_s, out.read_s, out.wall = t1 - t0, t2 - t1, int(self.reader.wall)
        if i < len(self.log.data["t"]):
            self.log.record_state(i)
