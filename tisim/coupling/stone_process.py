"""The concurrent coupler's stones in a second process, stepping while the flume makes its next step.

Taichi holds Python's GIL while a kernel runs (measured here: two Python threads that launch
kernels take the sum of their times), and on the CPU both the flume step (below 60,000 cells)
and the stones' sub-steps (below 50,000 stones) run on one thread.  So a concurrent run used one
core of two.  :class:`StoneProcess` runs a twin of the coupler's :class:`~tisim.dem.model.StoneModel`
in a child process (its own Taichi, one CPU thread): the coupler's loop hands it the flow of a
flume step and makes the next flume step while the child sub-steps the stones through the first
(``FlumeStoneLoop``'s overlapped advance).  The price is one more flume step of lag in the
porosity the flume sees (the stones at the start of the previous step instead of this one's:
they move ~1e-3 D a step); the stones see the same flow as in one process.

Protocol (pickled tuples over a socket pair; the child is ``python -m tisim.coupling.stone_process FD``,
not a fork of a process that has started Taichi, and does not re-import the caller's script):

    ("load", (state_dict, contact, morison)) -> None      the child's model := the parent's
    ("advance", (flow, n, dt, t0))    -> (st, aux, time, step_count, wall, bst)   n equal steps over dt
                                         from t0 (bst: the clumps' bodies, None for discs alone)
    ("state", None)                   -> state_dict       everything, for the parent's model
    ("stop", None)                    -> None

Errors come back as ("stone_error", message) (raised in the parent as ``StoneError`` with the
child's message: stone, step and time) or ("error", traceback).  The child ignores SIGINT (the
parent's run loop handles an interrupt and stops it) and exits when the parent's end closes.
"""
from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
import weakref
from multiprocessing.connection import Connection

from .. import runtime
from ..dem.forcing import FLOW_RECORD


def overlap_wanted(setting: str) -> bool:
    """Whether ``coupling.concurrent.overlap`` (auto | on | off) runs the stones in a second process:
    ``auto`` on a CPU backend with 2 or more cores that tisim may use all of (a sweep's one-thread
    members and a GPU backend keep one process)."""
    if setting == "on":
        return True
    if setting == "off":
        return False
    info = runtime.ensure_init()
    return runtime.is_cpu() and (os.cpu_count() or 1) >= 2 and info.threads != 1


class FlowBuffer:
    """The child's flow: a flat gridded record (``forcing.sample_record``'s layout, as
    :class:`~tisim.coupling.live_flow.LiveFlow` writes it) refilled before every flume step's stones."""

    code = FLOW_RECORD

    def __init__(self, size: int):
        self._data = runtime.ndarray("coupling", "f", (int(size),))

    def put(self, flat):
        self._data.from_numpy(flat.astype(runtime.np_real()))

    def parameters(self) -> dict:
        return {}

    def data(self):
        return self._data


class StoneProcess:
    """A child process holding a twin of ``model`` (a StoneModel) for ``flow_size``-long flow
    records; :meth:`load` copies the parent's model into it, :meth:`submit` / :meth:`collect`
    step it, :meth:`close` stops it."""

    def __init__(self, model, flow_size: int):
        info = runtime.ensure_init()
        parent, child = socket.socketpair()
        env = dict(os.environ)
        # the child imports this tisim, wherever it was imported from
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self._proc = subprocess.Popen([sys.executable, "-m", "tisim.coupling.stone_process", str(child.fileno())],
                                      pass_fds=(child.fileno(),), env=env, stdin=subprocess.DEVNULL,
                                      stdout=subprocess.DEVNULL)
        child.close()
        self._conn = Connection(parent.detach())
        self.pending = False
        self._finalizer = weakref.finalize(self, _stop, self._conn, self._proc)
        self._send("init", (model.options, model.seed, int(flow_size), info.precision))
        self._reply()

    def _send(self, cmd, args):
        from ..dem.model import StoneError

        try:
            self._conn.send((cmd, args))
        except OSError:
            raise StoneError(f"the stones' process ended unexpectedly (exit code {self._proc.poll()})") from None

    def _reply(self):
        from ..dem.model import StoneError

        try:
            kind, value = self._conn.recv()
            self.pending = False
        except EOFError:
            raise StoneError(f"the stones' process ended unexpectedly (exit code {self._proc.poll()})") from None
        if kind == "stone_error":
            raise StoneError(value)
        if kind == "error":
            raise RuntimeError(f"the stones' process failed:\n{value}")
        return value

    def load(self, model):
        """The child's model becomes ``model`` as it is now (state, lists, clock, contact law)."""
        self._send("load", (model.state_dict(), getattr(model, "_contact", None), model._morison))
        self._reply()

    def submit(self, flow, n: int, dt: float, t0: float):
        """Start ``n`` equal steps over ``dt`` [s] from ``t0`` [s] (the stones' clock then lands on
        t0 + dt, as in one process) with the flat flow record ``flow``; returns at once."""
        self._send("advance", (flow, int(n), float(dt), float(t0)))
        self.pending = True

    def collect(self):
        """Wait for the submitted steps: (current state block [n, 9], aux [n, 9], time, step_count,
        the child's seconds for them)."""
        return self._reply()

    def drain(self):
        """Wait for submitted steps and drop their result (after an error in the parent)."""
        if self.pending:
            try:
                self.collect()
            except Exception:  # noqa: BLE001 - the parent's error is the one reported
                pass

    def state_dict(self) -> dict:
        self._send("state", None)
        return self._reply()

    def close(self):
        self._finalizer()


def _stop(conn, proc):
    try:
        conn.send(("stop", None))
        conn.recv()
    except (OSError, EOFError):
        pass
    conn.close()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _serve(conn):
    """The child's loop (see the module docstring)."""
    import traceback

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    model = flow = None
    while True:
        try:
            cmd, args = conn.recv()
        except EOFError:
            return
        try:
            if cmd == "init":
                options, seed, size, precision = args
                import tisim
                from ..dem.model import StoneModel

                with open(os.devnull, "w") as quiet, contextlib.redirect_stderr(quiet):
                    tisim.init("cpu", precision, threads=1)   # Taichi's banner: the parent printed its own
                flow = FlowBuffer(size)
                model = StoneModel(options, seed=seed, flow=flow)
                reply = None
            elif cmd == "load":
                sd, contact, model._morison = args
                model._contact = contact if contact is not None else options.contact
                if model._a is not None and model.n == int(sd["scalars"]["n"]):
                    model._restore(sd)   # same arrays: no reallocation
                else:
                    model.load_state_dict(sd)
                reply = None
            elif cmd == "advance":
                data, n, dt, t0 = args
                w = time.perf_counter()
                flow.put(data)
                model.time = t0
                model.advance(n, dt / n)
                model.time = t0 + dt   # FlumeStoneLoop.step's clock: no drift from n additions
                a = model._a
                reply = (a.st[model._cur].to_numpy(), a.aux.to_numpy(), model.time, model.step_count,
                         time.perf_counter() - w, a.bst.to_numpy() if model.n_bodies else None)
            elif cmd == "state":
                reply = model.state_dict()
            elif cmd == "stop":
                _answer(conn, "ok", None)
                return
            else:
                raise ValueError(f"unknown command {cmd!r}")
            answer = ("ok", reply)
        except Exception as exc:  # noqa: BLE001 - every failure goes back to the parent
            from ..dem.model import StoneError

            answer = ("stone_error", str(exc)) if isinstance(exc, StoneError) else ("error", traceback.format_exc())
        if not _answer(conn, *answer):
            return


def _answer(conn, kind, value) -> bool:
    """Send a reply; False when the parent has gone (the child then ends quietly)."""
    try:
        conn.send((kind, value))
        return True
    except OSError:
        return False


if __name__ == "__main__":
    _serve(Connection(int(sys.argv[1])))
