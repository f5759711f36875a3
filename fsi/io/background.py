"""Snapshot files written off the time step's path: one writer thread, fed in order.

A particle snapshot is mostly zlib compression (`fsi.io.vtk`), which releases the GIL,
and the solver's kernels release it too (``nogil``), so the writer's work runs beside the next
steps instead of between them. What it writes is unchanged: the same files, each written
atomically (`fsi.io.atomic`), in the order they were handed over.

The guarantees of a synchronous writer are kept by joining it (:meth:`Writer.wait`) wherever
the files must be on disk: before a checkpoint records the snapshot series, at the end of a
run, on a divergence, a stop signal or an error. A write that fails stops the later ones (the
series stays a prefix of what was asked, no gaps) and its error is raised in the run's thread
at the next hand-over or join (:class:`WriteError`), so it becomes the run's error. At most
``depth`` snapshots wait at once: a writer slower than the run holds the run back rather than
piling copies up in memory.
"""

from __future__ import annotations

import os
import queue
import threading

#: niceness the writer thread adds to the process's: it takes the cores the solver leaves idle
#: (its serial stretches) rather than pre-empting the solver's threads, whose parallel loops
#: wait for the slowest
NICER = 10


class WriteError(OSError):
    """A background write failed; ``__cause__`` is the writer's exception."""


class Writer:
    """A writer thread that runs ``fn(*args)`` jobs in the order :meth:`submit` got them."""

    def __init__(self, depth: int = 2):
        self._jobs: queue.Queue = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None  # raised once in the run's thread
        self._failed = False  # stays set: no job runs after a failed one
        self._what = ""
        self._thread: threading.Thread | None = None

    def submit(self, what: str, fn, *args) -> None:
        """Hand over a job (``what`` names it in an error); raises an earlier job's error."""
        self.check()
        if self._thread is None:
            self._thread = threading.Thread(target=self._work, name="fsi-writer", daemon=True)
            self._thread.start()
        self._jobs.put((what, fn, args))

    def _work(self) -> None:
        try:  # on Linux a thread id names that thread alone (elsewhere: left as it is)
            if os.uname().sysname == "Linux":
                tid = threading.get_native_id()
                os.setpriority(
                    os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + NICER)
                )
        except OSError:
            pass
        while True:
            what, fn, args = self._jobs.get()
            try:
                if not self._failed:  # after a failure: nothing more (no gap in a series)
                    fn(*args)
            except BaseException as err:  # noqa: BLE001 - raised again in the run's thread
                self._error, self._what, self._failed = err, what, True
            finally:
                self._jobs.task_done()

    def pending(self) -> int:
        """Jobs handed over and not finished."""
        return self._jobs.unfinished_tasks

    def wait(self, raise_error: bool = True) -> None:
        """Block until every job handed over is done; then raise a failed job's error (unless
        ``raise_error`` is False: a run already failing keeps its own error, this one is kept
        for the next `check`)."""
        self._jobs.join()
        if raise_error:
            self.check()

    def check(self) -> None:
        """Raise :class:`WriteError` for a job that failed (once)."""
        err = self._error
        if err is not None:
            self._error = None
            raise WriteError(f"writing {self._what} failed: {err}") from err
