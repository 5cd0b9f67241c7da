"""The CoM MPC solved in a worker process beside the control loop (``planner.mpc_worker = true``).

A re-plan of :class:`~planners.com_mpc.ComMPC` takes about a millisecond (its horizon QP through
CasADi's DAQP interface and the arrays around it), which makes the tick that re-plans miss the
1 kHz deadline. CasADi does not release the GIL, so a thread would not run it beside the loop; a
process does. The walking planner sends each re-plan's inputs at its re-plan tick and takes the
plan of the previous request, made from the state one re-plan period earlier (the first plan is
waited for). The plan in force therefore depends only on the states at the re-plan ticks, not on
how fast the worker is: runs stay deterministic, and the control loop waits only if the worker
has not finished one period's solve by the next re-plan tick.

The worker is ``python -m planners.mpc_worker``: a JSON line with the model (robot and object mass,
the MPC's options), then fixed-size float64 records over its standard input and output (a request:
:func:`request_size` numbers; a reply: :func:`reply_size`). It starts when the planner is reset
for a run (before the first tick) and ends when its input closes.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np

from .com_mpc import ComMPC, ComMPCOptions, mpc_stats


def request_size(knots: int) -> int:
    """c0, v0 (2 each); per knot c_ref, v_ref, a_ref (2 each), h (1), obj, obj_acc (3 each), feet (8), stance (4)."""
    return 4 + 25 * knots


def reply_size(knots: int) -> int:
    """ok, solve seconds, the largest ZMP gap so far, failures so far; per knot C, V, A (2 each)."""
    return 4 + 6 * knots


def _pack(c0, v0, c_ref, v_ref, a_ref, h, obj, obj_acc, feet, stance) -> bytes:
    parts = (c0, v0, c_ref, v_ref, a_ref, h, obj, obj_acc, feet, np.asarray(stance, dtype=float))
    return np.concatenate([np.asarray(a, dtype=float).ravel() for a in parts]).tobytes()


def _unpack(buf: np.ndarray, N: int) -> tuple:
    sizes = (2, 2, 2 * N, 2 * N, 2 * N, N, 3 * N, 3 * N, 8 * N, 4 * N)
    shapes = ((2,), (2,), (N, 2), (N, 2), (N, 2), (N,), (N, 3), (N, 3), (N, 4, 2), (N, 4))
    out, i = [], 0
    for size, shape in zip(sizes, shapes):
        out.append(buf[i : i + size].reshape(shape))
        i += size
    out[-1] = out[-1] > 0.5
    return tuple(out)


def _read_exactly(stream, size: int) -> bytes:
    data = b""
    while len(data) < size:
        chunk = stream.read(size - len(data))
        if not chunk:
            return b""
        data += chunk
    return data


class ComMPCWorker:
    """:class:`ComMPC`'s interface (``opt``, :meth:`solve`, :meth:`stats`) over a worker process,
    with :meth:`submit` and :meth:`result` for a solve that runs while the loop goes on."""

    def __init__(self, robot_mass: float, object_mass: float, options: ComMPCOptions | None = None) -> None:
        self.opt = (options or ComMPCOptions()).validate()
        self._model = {"robot_mass": float(robot_mass), "object_mass": float(object_mass), "options": dataclasses.asdict(self.opt)}
        self._proc: subprocess.Popen | None = None
        self._pending = 0
        self.solve_times: list[float] = []
        self.failures = 0
        self.zmp_gap_max = 0.0

    def start(self) -> None:
        """Start the worker (the walking planner's reset does, before the first tick), once."""
        if self._proc is None:
            self._proc = self._start()

    def _start(self) -> subprocess.Popen:
        proc = subprocess.Popen([sys.executable, "-m", "planners.mpc_worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        proc.stdin.write((json.dumps(self._model) + "\n").encode())
        proc.stdin.flush()
        if proc.stdout.readline().strip() != b"ready":
            proc.kill()
            raise RuntimeError(f"the MPC worker did not start (exit code {proc.wait()})")
        return proc

    def submit(self, *inputs) -> None:
        """Send one re-plan's inputs (those of :meth:`ComMPC.solve`); the worker starts solving."""
        self.start()
        self._proc.stdin.write(_pack(*inputs))
        self._proc.stdin.flush()
        self._pending += 1

    def result(self):
        """The plan (C, V, A) of the oldest request not yet taken, or None when that solve failed;
        waits for it if the worker is still solving."""
        if not self._pending:
            raise RuntimeError("no MPC request is pending")
        N = self.opt.knots
        data = _read_exactly(self._proc.stdout, 8 * reply_size(N))
        if not data:
            raise RuntimeError(f"the MPC worker ended (exit code {self._proc.poll()})")
        self._pending -= 1
        r = np.frombuffer(data, dtype=float)
        self.solve_times.append(float(r[1]))
        self.zmp_gap_max, self.failures = float(r[2]), int(r[3])
        if r[0] < 0.5:
            return None
        C, V, A = (r[4 + 2 * N * i : 4 + 2 * N * (i + 1)].reshape(N, 2) for i in range(3))
        return C.copy(), V.copy(), A.copy()

    def solve(self, *inputs):
        """One re-plan, waited for (as :meth:`ComMPC.solve`)."""
        self.submit(*inputs)
        return self.result()

    def stats(self) -> dict:
        return mpc_stats(self.solve_times, self.failures, self.zmp_gap_max)

    def close(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            try:
                proc.stdin.close()
                proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                proc.kill()
                proc.wait()

    def __del__(self) -> None:
        self.close()


def main() -> None:
    """The worker: build the MPC from the model line, then answer requests until the input ends."""
    model = json.loads(sys.stdin.buffer.readline())
    mpc = ComMPC(model["robot_mass"], model["object_mass"], ComMPCOptions(**model["options"]))
    N = mpc.opt.knots
    out = sys.stdout.buffer
    out.write(b"ready\n")
    out.flush()
    while True:
        data = _read_exactly(sys.stdin.buffer, 8 * request_size(N))
        if not data:
            return
        plan = mpc.solve(*_unpack(np.frombuffer(data, dtype=float), N))
        reply = np.zeros(reply_size(N))
        reply[1:4] = mpc.solve_times[-1], mpc.zmp_gap_max, mpc.failures
        if plan is not None:
            reply[0] = 1.0
            reply[4:] = np.concatenate([np.asarray(a).ravel() for a in plan])
        out.write(reply.tobytes())
        out.flush()


if __name__ == "__main__":
    main()
