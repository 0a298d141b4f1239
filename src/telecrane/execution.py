"""The one local process executor behind reproduce, sweeps, tuning and comparisons.

Every parallel job of telecrane runs pure functions of picklable arguments on a pool of worker
processes with the same rules:

* the ``spawn`` start method on every platform (a worker starts from a clean interpreter: no
  inherited locks or threads, the same behaviour on Linux, macOS and Windows);
* workers ignore Ctrl-C and leave it to the parent, which cancels what is queued, terminates the
  workers and re-raises (one line and exit code 130 at the command line, no traceback per
  worker);
* a bounded number of calls in flight, so an interruption loses little and memory stays flat;
* results come back as they finish (:func:`run_calls`) or in order (:func:`map_calls`).

The Dask path of sweeps (a cluster, not this machine) stays in :mod:`telecrane.sweep.engine`.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Literal

from telecrane.errors import ConfigError

__all__ = [
    "WORKERS_ENV",
    "Event",
    "Mapper",
    "available_cores",
    "check_workers",
    "default_workers",
    "map_calls",
    "pool",
    "run_calls",
]

#: The environment variable that sets the default number of processes (where none is asked).
WORKERS_ENV = "TELECRANE_WORKERS"

#: What :func:`run_calls` yields: ``(kind, index, result)``; kind is ``"start"`` (result None)
#: when call ``index`` is submitted and ``"done"`` when it has ended.
Event = tuple[Literal["start", "done"], int, Any]


def check_workers(workers: object) -> int:
    """``workers`` as a positive int, or a ConfigError saying what was expected."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(
            f"workers: expected a positive integer (processes to run on), got {workers!r}."
        )
    return workers


def default_workers() -> int:
    """The number of processes a job uses when none is asked for.

    ``$TELECRANE_WORKERS`` when set (a cap on a shared machine, or ``1`` where the caller
    runs several jobs at once, e.g. a parallel test session), else :func:`available_cores`.
    A value that is not a positive integer is a ConfigError saying so.
    """
    raw = os.environ.get(WORKERS_ENV, "").strip()
    if raw:
        try:
            n = int(raw)
        except ValueError:
            n = 0
        if n < 1:
            raise ConfigError(
                f"{WORKERS_ENV}: expected a positive integer (the default number of processes), "
                f"got {raw!r}; set it to e.g. 2, or unset it to use every core."
            )
        return n
    return available_cores()


def available_cores() -> int:
    """The cores this process may run on (``os.sched_getaffinity``, else ``os.cpu_count``)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)  # pragma: no cover - macOS, Windows


def _worker_init(initializer: Callable[..., None] | None, initargs: tuple) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # started with SIGINT blocked (see _sigint_deferred)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    if initializer is not None:
        initializer(*initargs)


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold back SIGINT in the parent while it may start workers; deliver it afterwards.

    A worker is spawned inside ``submit``; it inherits the signal mask, so it starts with
    SIGINT blocked and cannot print a KeyboardInterrupt traceback while it imports (its
    initializer then ignores SIGINT and unblocks it). The parent's own Ctrl-C is *deferred*,
    not discarded: it is raised as KeyboardInterrupt as soon as the block ends. (Ignoring the
    signal instead, as an earlier version did, lost a Ctrl-C that arrived in the window.)
    """
    if (
        not hasattr(signal, "pthread_sigmask")
        or threading.current_thread() is not threading.main_thread()
    ):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def pool(
    workers: int,
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
) -> ProcessPoolExecutor:
    """A ``spawn`` process pool of ``workers`` whose workers ignore Ctrl-C.

    ``initializer(*initargs)`` runs once in each worker after that (e.g. to import and compile
    the run function before the first call).
    """
    return ProcessPoolExecutor(
        max_workers=check_workers(workers),
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_init,
        initargs=(initializer, initargs),
    )


def _stop(ex: ProcessPoolExecutor) -> None:
    """Cancel what is queued and terminate the workers now."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.terminate()


def _error_record(exc: BaseException) -> dict[str, str]:
    return {"status": "error", "message": f"worker failed: {type(exc).__name__}: {exc}"}


def run_calls(
    fn: Callable[..., Any],
    calls: Sequence[tuple],
    workers: int,
    *,
    in_flight: int | None = None,
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
    on_error: Callable[[BaseException], Any] = _error_record,
) -> Iterator[Event]:
    """Run ``fn(*call)`` for every call on ``workers`` processes; yield as calls start and end.

    Parameters
    ----------
    fn
        A module-level (picklable) function.
    calls
        The argument tuples, one per call.
    workers
        Number of processes.
    in_flight
        Calls submitted at once (default ``workers``; more keeps workers busy when calls are
        short).
    initializer, initargs
        Run once in each worker (see :func:`pool`).
    on_error
        Maps the exception of a call whose worker failed (e.g. killed by the OS) to the result
        yielded for it; the default is an error record ``{"status": "error", "message": ...}``.

    Yields
    ------
    ("start", i, None) when call ``i`` is submitted, ("done", i, result) when it has ended.
    On Ctrl-C, or when the consumer stops early or raises, the queue is cancelled, the workers
    are terminated and the exception propagates.
    """
    limit = in_flight or check_workers(workers)
    pending = deque(range(len(calls)))
    running: dict[Future, int] = {}
    ex = pool(workers, initializer, initargs)
    try:
        while pending or running:
            while pending and len(running) < limit:
                i = pending.popleft()
                with _sigint_deferred():  # submit may spawn a worker
                    running[ex.submit(fn, *calls[i])] = i
                yield ("start", i, None)
            done, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in done:
                i = running.pop(fut)
                try:
                    result = fut.result()
                except Exception as exc:  # the worker died; the others go on
                    result = on_error(exc)
                yield ("done", i, result)
    except BaseException:
        _stop(ex)
        raise
    else:
        ex.shutdown(wait=True)


class Mapper:
    """An ordered ``map`` over one pool that lives as long as the object (reused across calls).

    For optimisers that evaluate a population many times (tuning): the workers start once.
    With ``workers == 1`` it maps in this process. Use it as a context manager; leaving the
    block by an exception (Ctrl-C included) terminates the workers at once.

    Examples
    --------
    >>> with Mapper(2) as m:  # doctest: +SKIP
    ...     m(abs, [-1, -2, 3])
    [1, 2, 3]
    """

    def __init__(
        self,
        workers: int,
        initializer: Callable[..., None] | None = None,
        initargs: tuple = (),
    ) -> None:
        self.workers = check_workers(workers)
        self._pool: ProcessPoolExecutor | None = None
        self._started = False
        if self.workers > 1:
            self._pool = pool(self.workers, initializer, initargs)
        elif initializer is not None:
            initializer(*initargs)

    def __call__(
        self, fn: Callable[[Any], Any], items: Iterable[Any], chunksize: int | None = None
    ) -> list[Any]:
        """``[fn(x) for x in items]``, in order; an exception of a call propagates."""
        xs = list(items)
        if self._pool is None:
            return [fn(x) for x in xs]
        chunk = chunksize or max(1, len(xs) // (4 * self.workers))
        if self._started:
            return list(self._pool.map(fn, xs, chunksize=chunk))
        # the first map starts the (spawned) workers: they start with SIGINT blocked, so a
        # Ctrl-C while a worker is still importing cannot print a traceback there
        with _sigint_deferred():
            futures = self._pool.map(fn, xs, chunksize=chunk)
        self._started = True
        return list(futures)

    def close(self, abort: bool = False) -> None:
        """Shut the pool down (``abort``: cancel queued calls and terminate the workers)."""
        if self._pool is not None:
            _stop(self._pool) if abort else self._pool.shutdown(wait=True)
            self._pool = None

    def __enter__(self) -> Mapper:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *_: object) -> None:
        self.close(abort=exc_type is not None)


def map_calls(
    fn: Callable[[Any], Any],
    items: Iterable[Any],
    workers: int,
    *,
    chunksize: int | None = None,
    initializer: Callable[..., None] | None = None,
    initargs: tuple = (),
) -> list[Any]:
    """``[fn(x) for x in items]`` on ``workers`` processes, in order (serial if workers is 1).

    An exception of a call propagates (the pool is stopped first).
    """
    with Mapper(workers, initializer, initargs) as m:
        return m(fn, items, chunksize)
