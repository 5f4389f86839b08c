"""The bag of an in-process run, written by a second process on the second core.

A recorded in-process run spends more time on its bag than on its flight (the truth
snapshot every cycle, the 3D views, the CDR encoders, the MCAP writer: all Python). The
run's loop is serial, but the bag is not part of the loop: nothing the cores do depends
on it. So the loop's process encodes only what it holds anyway (the clock, the sensors,
the radar, the flight software's outputs, the faults' bus) and hands each cycle, in
batches, to a writer process with the state the truth snapshot is made from: the packed
state vector, the model's two flat buffers and the lines' diagnostics (their peak
tensions over the cycle). The writer builds the snapshot, the tf frames and the markers
with the same code (sim_node.sensing / outputs, sim_node.views) from the same numbers,
and writes every message in the order the loop put it: the bag is the one BagSink writes
in the loop's own process, byte for byte (tests/integration/test_bag_process.py holds
them equal).

The loop never waits on the writer: it writes each batch into a pipe without blocking, and
what the pipe cannot take at once waits in the loop's process for the next hand-over; at
the end it waits for the writer to finish the file. A writer that fails (an error in its
code, or killed) is reported with its error as soon as the loop sees it, and the bag then
holds the cycles written before (every finished MCAP chunk is on disk: edl_ros.bag.writer).
A loop that is killed leaves a writer that finishes the file over what reached it, and
exits.

Used by edl_bench.inprocess.run_inprocess for a bag without a live view, where the
platform can fork (the writer starts with the loop's modules already loaded);
EDL_BAG_PROCESS=0 keeps the bag in the loop's process. A run with no bag and a summary
trace (`edl run --record summary`) uses the same second process for the trace's truth rows
(RemoteTrace).
"""

from __future__ import annotations

import fcntl
import multiprocessing as mp
import os
import pickle
import select
import sys
import traceback

import numpy as np

from sim_node.model import pack_cycle

# op codes of a batch: (W, topic, bytes, ns) a message encoded by the loop; (T, cycle, t,
# radar_power, bytes of y, ib, diag_l, i, fb[i]) the truth at a cycle's start (i: the
# float buffer's changed entries); (V, stamp, t) its tf and markers; (M, train, lay, fb,
# ib, len(y)) the train and the model from this op on
W, T, V, M = 0, 1, 2, 3
BATCH_CYCLES = 16  # cycles per hand-over (one write into the pipe each)
_PIPE_BYTES = 1 << 20  # asked of the kernel for the pipe (Linux caps it, 1 MiB by default)
_F_SETPIPE_SZ = 1031  # fcntl's F_SETPIPE_SZ (Linux), not in Python 3.11's fcntl module
_PARENT_CHECK_S = 1.0  # a writer with nothing to do looks this often whether its loop lives


def available() -> bool:
    """Whether a writer process can be used here: os.fork exists, this process is not a
    daemon (a Dask worker's may have no children), and EDL_BAG_PROCESS is not 0."""
    if os.environ.get("EDL_BAG_PROCESS", "1").strip() == "0":
        return False
    if "fork" not in mp.get_all_start_methods():
        return False
    return not mp.current_process().daemon


class BagWriterError(RuntimeError):
    """The writer process stopped before the run's end (its error, or its exit code)."""


class _QueuedWriter:
    """Stands in for BagWriter in the loop's process: write() appends to the batch."""

    def __init__(self, owner: RemoteBag):
        self._owner = owner

    def add_topic(self, *args) -> None:
        pass  # the writer process registers the topics itself

    def write(self, topic: str, data: bytes, ns: int) -> None:
        self._owner._ops.append((W, topic, bytes(data), ns))

    def close(self) -> None:
        self._owner._finish()


class _Remote:
    """The loop's side of a second process fed the run's cycles: the pipe, the truth
    state of each cycle (T, and M for a new train or model), the hand-over in batches,
    and the outcome. `target`: what the second process feeds (a BagSink, or _TraceRows);
    `what` names the process in an error, `kept` says what is left after it."""

    what = "bag's writer"
    kept = "the bag holds the cycles it wrote"

    def __init__(self, target, sim, views):
        self._ops: list = []
        self._cycles = 0
        self._sim = sim
        self._train = None
        self._model_lay = None
        self._closed = False
        self.outcome = None  # what the second process sent back at its end
        ctx = mp.get_context("fork")
        # The batches go through a pipe written from this thread, never blocking: what
        # the pipe cannot take now waits in `_pending` for the next hand-over (the loop
        # never waits on the writer). No feeder thread: one would need the GIL from the
        # loop to move each batch, and got it only when the loop happened to let it go.
        self._fd_r, self._fd_w = os.pipe()
        try:
            fcntl.fcntl(self._fd_w, _F_SETPIPE_SZ, _PIPE_BYTES)
        except OSError:
            pass  # the default size: more of the batches wait in _pending
        os.set_blocking(self._fd_w, False)
        self._pending = bytearray()
        self._result_r, result_w = ctx.Pipe(duplex=False)
        # forked: the arguments are the loop's own objects, not copies through pickle
        args = (self._fd_r, self._fd_w, result_w, target, sim.env, views)
        self._proc = ctx.Process(target=_serve, args=args, name="edl-bag-writer", daemon=True)
        for stream in (sys.stdout, sys.stderr):  # else the child prints their rest again
            if stream is not None:
                stream.flush()
        self._proc.start()
        result_w.close()
        os.close(self._fd_r)

    def _truth_op(self) -> None:
        """The cycle's truth state (the writer builds the snapshot from it)."""
        sim = self._sim
        model = sim.model
        fb = model.fb
        if sim.train is not self._train or model.lay is not self._model_lay:
            # a new train or model: its whole float buffer, then what changes in it
            self._train, self._model_lay, self._fb = sim.train, model.lay, fb.copy()
            self._ops.append(
                (M, sim.train, model.lay, self._fb.copy(), model.ib.copy(), sim.y.shape[0])
            )
            n = sim.y.shape[0] + model.ib.shape[0] + sim.diag_l.size + 2 * fb.shape[0]
            self._pack = np.empty(n, dtype=np.int64)
        # most of the float buffer is the vehicle's tables: only the entries whose bits
        # moved go, after the state vector, the integer buffer and the lines' diagnostics,
        # as raw bytes in one string (pickling each array costs more than the rest)
        n = pack_cycle(sim.y, model.ib, sim.diag_l, fb, self._fb, self._pack)
        self._ops.append((T, sim.cycle, sim.t, bool(sim.radar_power), self._pack[:n].tobytes()))

    def _cycle_done(self) -> None:
        self._cycles += 1
        if self._cycles % BATCH_CYCLES == 0:
            self._hand_over()

    def _hand_over(self) -> None:
        if self._ops:
            ops, self._ops = self._ops, []
            self._frame(pickle.dumps(ops, protocol=pickle.HIGHEST_PROTOCOL))
        self._push()
        self._check()  # a look at the writer at each hand-over (a few us)

    def _frame(self, data: bytes) -> None:
        self._pending += len(data).to_bytes(8, "little")
        self._pending += data

    def _push(self) -> None:
        """Write what the pipe takes now of what waits (the writer reads the rest later)."""
        while self._pending:
            try:
                n = os.write(self._fd_w, self._pending)
            except BlockingIOError:
                return
            except BrokenPipeError:
                self._raise(None)
            del self._pending[:n]

    def _check(self) -> None:
        if self._result_r.poll():
            self._raise(self._result_r.recv())
        if not self._proc.is_alive():
            self._raise(None)

    def _raise(self, result) -> None:
        if result is None:  # the process is gone: what it sent before it went, if anything
            try:
                result = self._result_r.recv() if self._result_r.poll(0.5) else None
            except (EOFError, OSError):
                result = None
        self._closed = True
        self._close_pipe()  # what still waits is not the writer's any more
        self._proc.join(5.0)
        code = self._proc.exitcode
        why = result[1] if result and result[0] == "error" else f"exit code {code}"
        raise BagWriterError(f"the {self.what} process stopped ({why}); {self.kept}")

    def _finish(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._proc.is_alive():
            if self._ops:
                self._frame(pickle.dumps(self._ops, protocol=pickle.HIGHEST_PROTOCOL))
                self._ops = []
            self._frame(b"")  # the end mark
            os.set_blocking(self._fd_w, True)
            try:
                while self._pending:
                    del self._pending[: os.write(self._fd_w, self._pending)]
            except BrokenPipeError:
                pass  # the writer is gone: its outcome (or exit code) says why
        self._close_pipe()
        result = None
        while result is None and (self._proc.is_alive() or self._result_r.poll()):
            if self._result_r.poll(0.5):
                try:
                    result = self._result_r.recv()
                except EOFError:
                    break
        if result is None or result[0] != "ok":
            self._raise(result)
        self.outcome = result[1]
        self._proc.join(30.0)

    def _close_pipe(self) -> None:
        if self._fd_w >= 0:
            os.close(self._fd_w)
            self._fd_w = -1
        self._pending = bytearray()


class RemoteBag(_Remote):
    """The loop's side: BagSink's interface (edl_bench.inprocess), its messages handed to
    the writer process. `sink`: the run's BagSink, its file open and its topics
    registered (so a bad bag directory fails here, at once); from here on the writer
    process owns that file and writes through the sink's own objects (forked), while the
    loop's copy of the sink encodes into the batches. `sim`: the truth core whose state
    each cycle's truth is made from; `views`: the scene views the writer draws with."""

    def __init__(self, sink, sim, views):
        self.sink = sink
        super().__init__(sink, sim, views)
        sink.writer.detach()  # the file is the writer process's now
        sink.writer = _QueuedWriter(self)

    # -- BagSink's interface ---------------------------------------------------------------
    def wants_truth(self, sim) -> bool:
        return False  # the writer makes its own from the cycle's state

    def put(self, name: str, obj, t: float | None = None) -> None:
        if name == "truth/state":
            return  # a trace's truth (run_inprocess hands it to every sink): made there
        self.sink.put(name, obj, t)

    def clock(self, t: float) -> None:
        """The cycle's clock, then its truth (run_inprocess's order: /clock, truth/state)."""
        self.sink.clock(t)
        self._truth_op()
        self._cycle_done()

    def put_views(self, views, truth, stamp: int, lines, t: float) -> None:
        self._ops.append((V, stamp, t))

    def put_bus(self, name: str, obj, frame_id: str | None = None) -> None:
        self.sink.put_bus(name, obj, frame_id)

    def close(self) -> None:
        self.sink.writer.close()


class RemoteTrace(_Remote):
    """A summary trace (edl_bench.bagdata.TraceSink, from the run's start or from entry)
    whose truth rows are built by a second process from each cycle's state, as RemoteBag's
    truth is: the loop keeps the trace's records (events, phases, the radar's outputs:
    objects it holds anyway) and builds no snapshot for it. At the end the rows come back
    as arrays and the trace's data() is what the trace in the loop gives
    (tests/integration/test_bag_process.py holds the two equal)."""

    what = "trace's"
    kept = "the run's trace is lost"

    def __init__(self, trace, sim):
        if trace.start not in ("run", "entry"):
            raise ValueError(f"a second process traces from 'run' or 'entry', not {trace.start!r}")
        self.trace = trace
        super().__init__(_TraceRows(), sim, None)

    def wants_truth(self, sim) -> bool:
        return False  # the second process makes the rows from the cycle's state

    def put(self, name: str, obj, t: float | None = None) -> None:
        if name != "truth/state":
            self.trace.put(name, obj)

    def clock(self, t: float) -> None:
        if self.trace.wants_truth(self._sim):
            self._truth_op()
        self._cycle_done()

    def close(self) -> None:
        self._finish()
        if self.outcome is not None:  # None: the process stopped, and that was raised
            self.trace.adopt_rows(*self.outcome)


class _TraceRows:
    """The second process's side of RemoteTrace: a trace's truth rows (bagdata._Rows), fed
    the snapshots; its outcome, the rows as arrays and the last records."""

    def __init__(self):
        from pathlib import Path

        from edl_bench.bagdata import RunData, _Rows

        self._rows = _Rows(RunData(Path()))
        self.writer = self

    def put(self, name: str, obj) -> None:
        self._rows.truth(obj)

    def write(self, *args) -> None:  # pragma: no cover - a trace gets no messages
        raise RuntimeError("a trace's process was handed a message")

    def close(self) -> None:
        pass

    def result(self):
        d = self._rows.data
        return self._rows.arrays(), d.last_truth, d.bodies_last


def _batches(fd: int, parent: int):
    """The loop's batches from the pipe, in order, until the end mark; also ends when the
    loop's process is gone (the pipe at EOF, or this process's parent changed)."""
    buf = bytearray()
    while True:
        while len(buf) >= 8:
            n = int.from_bytes(buf[:8], "little")
            if n == 0:
                return  # the end mark
            if len(buf) < 8 + n:
                break
            yield bytes(buf[8 : 8 + n])
            del buf[: 8 + n]
        if not select.select([fd], [], [], _PARENT_CHECK_S)[0]:
            if os.getppid() != parent:
                return  # the loop's process is gone (killed): finish what reached us
            continue
        chunk = os.read(fd, _PIPE_BYTES)
        if not chunk:
            return  # the loop's process died (amid a hand-over, perhaps)
        buf += chunk


def _serve(fd_r, fd_w, result, target, env, views):
    """The writer process: the run's BagSink (or a trace's rows, _TraceRows) fed the
    loop's batches until the end mark (or until the loop's process is gone); the file is
    finished over what it holds either way, and the outcome sent back: ("ok", messages, or
    the trace's rows) or ("error", what went wrong)."""
    from sim_node import dynamics as dyn
    from sim_node.model import from_buffers
    from sim_node.outputs import truth_snapshot

    os.close(fd_w)  # this process's copy of the loop's end: a dead loop then reads as EOF
    writer = target.writer
    error = None
    try:
        model = train = truth = dy = diag_b = None
        ny = nib = ndl = 0  # sizes of a T op's arrays, from the last M op
        for item in _batches(fd_r, os.getppid()):
            for op in pickle.loads(item):
                kind = op[0]
                if kind == W:
                    writer.write(op[1], op[2], op[3])
                elif kind == T:
                    _, cycle, t, power, blob = op
                    a = np.frombuffer(blob, np.float64, ny)
                    y = a.copy()
                    o = 8 * ny
                    model.ib[:] = np.frombuffer(blob, np.int64, nib, o)
                    o += 8 * nib
                    diag_l = np.frombuffer(blob, np.float64, ndl, o).reshape(-1, 3).copy()
                    o += 8 * ndl
                    k = (len(blob) - o) // 16  # the changed entries: indices, then values
                    idx = np.frombuffer(blob, np.int64, k, o)
                    model.fb[idx] = np.frombuffer(blob, np.float64, k, o + 8 * k)
                    if dy is None or dy.shape != y.shape:
                        dy = np.zeros_like(y)
                    dyn.diagnose(t, y, model, dy, diag_b, diag_l)
                    truth = truth_snapshot(train, y, model, diag_b, diag_l, env, t, cycle, power)
                    target.put("truth/state", truth)
                elif kind == V:
                    _, stamp, t = op
                    target.put("/tf", views.frames(truth, stamp), t)
                    target.put("viz/markers", views.markers(truth, stamp, train.lines), t)
                else:  # M: a new train and model (its layout and buffers)
                    _, train, lay, fb, ib, ny = op
                    model = from_buffers(fb, ib, lay)
                    diag_b = np.zeros((len(train.bodies), dyn.N_DIAG_BODY))
                    nib, ndl = ib.shape[0], 3 * len(train.lines)
    except BaseException as exc:  # noqa: BLE001 - reported to the loop, which raises it
        error = f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=6)}"
    try:  # the file finished over what it holds: it reads back without --tolerant
        writer.close()
    except Exception as exc:  # noqa: BLE001
        error = error or f"finishing the bag: {type(exc).__name__}: {exc}"
    outcome = None
    if error is None:
        try:
            outcome = target.result() if hasattr(target, "result") else writer.message_count
        except Exception as exc:  # noqa: BLE001
            error = f"its outcome: {type(exc).__name__}: {exc}"
    try:
        result.send(("ok", outcome) if error is None else ("error", error))
    except OSError:
        pass  # the loop's process is gone: the file is what is left
    finally:
        result.close()
