"""Where the runs execute: :class:`SerialBackend` (in-process, ``workers=1``),
:class:`ProcessBackend` (a reused ``"spawn"`` or ``"forkserver"`` pool) or
:class:`DaskBackend` (a scheduler address, or a ``LocalCluster`` it starts and stops).

Every backend maps :func:`~.worker.execute` over the pending :class:`~.spec.RunTask` s and
yields the results as they finish, in any order; results depend only on the task, so all
backends give bit-identical numbers. Pools start at the first non-empty
:meth:`map_unordered`; one backend may serve several campaigns. Local workers never outlive
their parent (:func:`watch_parent`); a scheduler is connected to within
:data:`CONNECT_TIMEOUT` or :class:`SchedulerError` names ``--scheduler``.
``docs/campaigns.md`` ("Where runs execute") has the details.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import logging
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..base.validation import check_real
from .worker import warm_up

__all__ = [
    "CONNECT_TIMEOUT",
    "MAX_WORKERS_PER_CORE",
    "PARENT_POLL",
    "Backend",
    "DaskBackend",
    "ProcessBackend",
    "SchedulerError",
    "SerialBackend",
    "check_worker_count",
    "connect_scheduler",
    "default_workers",
    "make_backend",
    "watch_parent",
]

#: Seconds to wait for a Dask scheduler to answer.
CONNECT_TIMEOUT = 10.0

#: Seconds between a worker's checks that its parent is alive.
PARENT_POLL = 0.5

_PR_SET_PDEATHSIG = 1


class SchedulerError(ValueError):
    """No Dask scheduler answered at the address given (``--scheduler``)."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - someone else's process of that pid
        return True
    return True


def _set_parent_death_signal() -> bool:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)`` on Linux; False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # pragma: no cover - no libc / no prctl
        return False


def watch_parent(parent_pid: int, *, death_signal: bool = True,
                 poll: float = PARENT_POLL) -> None:
    """End this process (``os._exit(1)``) as soon as its parent dies.

    Parameters
    ----------
    parent_pid : int
        The process that started the pool (the campaign). With the ``"forkserver"`` start
        method the direct parent is the fork server, which exits with the campaign.
    death_signal : bool
        Also ask Linux to send SIGKILL when the parent (thread) dies (``PR_SET_PDEATHSIG``).
    poll : float
        Interval [s] of the watchdog thread's checks.
    """
    ppid = os.getppid()
    if death_signal:
        _set_parent_death_signal()
    if not _alive(parent_pid) or os.getppid() != ppid:
        os._exit(1)  # the parent died before the watch started

    def watch() -> None:
        while True:
            time.sleep(poll)
            if os.getppid() != ppid or not _alive(parent_pid):
                os._exit(1)

    threading.Thread(target=watch, name="tlp-parent-watchdog", daemon=True).start()


def connect_scheduler(address: str, *, timeout: float = CONNECT_TIMEOUT) -> Any:
    """A ``distributed.Client`` connected to the scheduler at ``address``.

    Parameters
    ----------
    address : str
        Scheduler address, e.g. ``"tcp://10.0.0.5:8786"``.
    timeout : float
        Seconds to wait for the scheduler (> 0).

    Raises
    ------
    SchedulerError
        If nothing answers within ``timeout`` or the address is invalid (one line, naming
        ``--scheduler`` and the address).
    ImportError
        Without ``distributed`` installed.
    """
    check_real("timeout", timeout, gt=0.0, unit="s")
    Client = _distributed().Client
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SchedulerError(f"--scheduler {address!r}: no Dask scheduler answered within "
                             f"{timeout:g} s ({reason})") from None


def _distributed() -> Any:
    try:
        import distributed  # optional extra: campaign (Dask execution)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("Dask execution needs distributed: pip install "
                          "'tlp-env[campaign]'") from exc
    return distributed


def default_workers() -> int:
    """Cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class Backend:
    """Base class: a context manager with :meth:`map_unordered` and :meth:`close`."""

    name = "backend"
    workers = 1

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """Yield ``fn(task)`` for every task, in completion order."""
        raise NotImplementedError

    def close(self) -> None:
        """Release the workers (idempotent)."""

    def describe(self) -> str:
        """One line for logs and reports."""
        return f"{self.name} ({self.workers} worker{'s' if self.workers != 1 else ''})"

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class SerialBackend(Backend):
    """Run every task in this process, one after the other."""

    name = "serial"

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        for task in tasks:
            yield fn(task)


class ProcessBackend(Backend):
    """A local pool of ``workers`` processes (``concurrent.futures.ProcessPoolExecutor``).

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: all available cores).
    context : {"spawn", "forkserver"}
        ``multiprocessing`` start method.
    """

    name = "local processes"

    def __init__(self, workers: int | None = None, context: str = "spawn") -> None:
        if context not in ("spawn", "forkserver"):
            raise ValueError(f"context must be 'spawn' or 'forkserver', got {context!r}")
        self.workers = int(workers) if workers else default_workers()
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {workers!r}")
        self.context = context
        self._pool: Any = None

    def _ensure(self) -> Any:
        if self._pool is None:
            main = threading.current_thread() is threading.main_thread()
            pool = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context(self.context),
                initializer=_init_worker, initargs=(os.getpid(), main))
            # start every worker now, from this thread (the pool would start them on demand,
            # from whichever thread submits; PR_SET_PDEATHSIG follows that thread)
            for _ in range(self.workers):
                pool.submit(int)
            self._pool = pool
        return self._pool

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        tasks = list(tasks)
        if not tasks:
            return
        pool = self._ensure()
        futures = [pool.submit(fn, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                try:
                    result = fut.result()
                except BrokenProcessPool as exc:
                    self._pool = None
                    raise RuntimeError(
                        "a worker process died; runs finished so far are kept (run again to "
                        "resume). From a script, guard the call with "
                        "`if __name__ == \"__main__\":` (worker processes are spawned and "
                        "import the main module)") from exc
                yield result
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskBackend(Backend):
    """Dask distributed: a scheduler at ``address``, or a LocalCluster of ``n_local`` workers.

    Parameters
    ----------
    address : str, optional
        Scheduler address, e.g. ``"tcp://10.0.0.5:8786"``.
    n_local : int, optional
        Start a ``LocalCluster`` with this many single-threaded worker processes.
    connect_timeout : float
        Seconds to wait for the scheduler at ``address`` (see :func:`connect_scheduler`).
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_local: int | None = None, *,
                 connect_timeout: float = CONNECT_TIMEOUT) -> None:
        if (address is None) == (n_local is None):
            raise ValueError("give exactly one of address (a scheduler) or n_local (workers)")
        if n_local is not None and int(n_local) < 1:
            raise ValueError(f"n_local must be >= 1, got {n_local!r}")
        self.address = address
        self.n_local = n_local
        self.connect_timeout = connect_timeout
        self.workers = int(n_local) if n_local else 0
        self._client: Any = None
        self._cluster: Any = None

    def connect(self) -> DaskBackend:
        """Connect now (to the scheduler, or start the LocalCluster) instead of at the first
        :meth:`map_unordered`; returns ``self``.

        Raises
        ------
        SchedulerError
            If no scheduler answers at ``address`` within ``connect_timeout``.
        """
        self._ensure()
        return self

    def _ensure(self) -> Any:
        if self._client is None:
            if self.address is not None:
                self._client = connect_scheduler(self.address, timeout=self.connect_timeout)
            else:
                dd = _distributed()
                self._cluster = dd.LocalCluster(n_workers=int(self.n_local),
                                                threads_per_worker=1, processes=True,
                                                dashboard_address=None,
                                                silence_logs=logging.ERROR)
                self._client = dd.Client(self._cluster)
            self.workers = len(self._client.scheduler_info().get("workers", {})) or self.workers
            self._client.run(warm_up)  # numba cache: one compile per machine, then loads
        return self._client

    def describe(self) -> str:
        where = self.address or f"LocalCluster({self.n_local})"
        return f"dask {where} ({self.workers} workers)"

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        tasks = list(tasks)
        if not tasks:
            return
        client = self._ensure()
        futures = client.map(fn, tasks, pure=False)
        try:
            for _, result in _distributed().as_completed(futures, with_results=True):
                yield result
        finally:
            client.cancel(futures)

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def _init_worker(parent_pid: int, death_signal: bool) -> None:
    """Pool initializer: Ctrl-C left to the parent (a terminal sends SIGINT to the whole
    process group: the campaign stops its pool itself, without a traceback per worker),
    :func:`watch_parent`, then :func:`_quiet_warm_up`."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch_parent(parent_pid, death_signal=death_signal)
    _quiet_warm_up()


def _quiet_warm_up() -> None:
    """Warm up with :func:`~.worker.warm_up`, never fatal (a failure shows in the run)."""
    try:
        warm_up()
    except Exception:  # pragma: no cover - the runs themselves report real problems
        pass


#: Most local worker processes (or Dask LocalCluster workers) per core: each is a Python
#: process with the simulator (about 220 MB), and beyond a few per core they only add memory
#: and contention (``workers=100000`` once tried to start 100,000 processes).
MAX_WORKERS_PER_CORE = 4


def check_worker_count(name: str, count: int | None) -> None:
    """Refuse a worker count outside ``[1, MAX_WORKERS_PER_CORE x cores]`` (None: the
    default), in a ValueError naming ``name`` (a parameter or a flag)."""
    cores = os.cpu_count() or 1
    most = MAX_WORKERS_PER_CORE * cores
    if count is not None and not 1 <= int(count) <= most:
        raise ValueError(f"{name} must be in [1, {most}] ({MAX_WORKERS_PER_CORE} per core of "
                         f"this machine's {cores}), got {count!r}")


def make_backend(workers: int | None = None, scheduler: str | None = None,
                 dask_local: int | None = None, *, context: str = "spawn",
                 connect_timeout: float = CONNECT_TIMEOUT) -> Backend:
    """The backend the arguments ask for (at most one of ``scheduler`` and ``dask_local``;
    ``workers=1`` is serial; default: a process pool on all cores).

    A ``scheduler`` is connected to at once (waiting at most ``connect_timeout`` seconds),
    so that a wrong address fails before any run, with :class:`SchedulerError`.
    """
    if scheduler is not None and dask_local is not None:
        raise ValueError("give at most one of scheduler and dask_local")
    check_worker_count("workers", workers)
    check_worker_count("dask_local", dask_local)
    if scheduler is not None:
        return DaskBackend(address=scheduler, connect_timeout=connect_timeout).connect()
    if dask_local is not None:
        return DaskBackend(n_local=dask_local)
    n = default_workers() if workers is None else int(workers)
    return SerialBackend() if n == 1 else ProcessBackend(n, context=context)
