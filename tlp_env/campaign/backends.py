"""Where the runs execute: in-process, on a local process pool, or on a Dask cluster.

Every backend maps :func:`~.worker.execute` over the pending :class:`~.spec.RunTask` s and
yields the results as they finish (in any order); the caller writes each one to disk at
once. Results depend only on the task, so all backends give bit-identical numbers.

* :class:`SerialBackend` — in this process (``workers=1``).
* :class:`ProcessBackend` — a pool of worker processes started once and reused (numba
  loads its on-disk cache once per process, < 2 s), with the ``"spawn"`` start method by
  default (``"forkserver"`` also works; plain ``fork`` of a process that has loaded numba's
  compiled code is avoided).
* :class:`DaskBackend` — ``distributed.Client`` to a scheduler address, or a
  ``LocalCluster`` of ``n`` single-threaded worker processes it starts (and stops).
  Workers need ``tlp-env`` installed; results travel back to this process.

The pools start lazily, at the first non-empty :meth:`map_unordered`, and one backend may
serve several campaigns (``with ProcessBackend(2) as b: run(s1, d1, backend=b); ...``).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = [
    "Backend",
    "DaskBackend",
    "ProcessBackend",
    "Progress",
    "SerialBackend",
    "default_workers",
    "make_backend",
]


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
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context(self.context),
                initializer=_quiet_warm_up)
        return self._pool

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        from concurrent.futures import as_completed
        from concurrent.futures.process import BrokenProcessPool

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
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_local: int | None = None) -> None:
        if (address is None) == (n_local is None):
            raise ValueError("give exactly one of address (a scheduler) or n_local (workers)")
        if n_local is not None and int(n_local) < 1:
            raise ValueError(f"n_local must be >= 1, got {n_local!r}")
        self.address = address
        self.n_local = n_local
        self.workers = int(n_local) if n_local else 0
        self._client: Any = None
        self._cluster: Any = None

    def _ensure(self) -> Any:
        if self._client is None:
            try:
                from distributed import Client, LocalCluster
            except ImportError as exc:  # pragma: no cover - depends on the environment
                raise ImportError("Dask execution needs distributed: pip install "
                                  "'tlp-env[campaign]'") from exc
            if self.address is not None:
                self._client = Client(self.address)
            else:
                import logging

                self._cluster = LocalCluster(n_workers=int(self.n_local), threads_per_worker=1,
                                             processes=True, dashboard_address=None,
                                             silence_logs=logging.ERROR)
                self._client = Client(self._cluster)
            self.workers = len(self._client.scheduler_info().get("workers", {})) or self.workers
            from .worker import warm_up

            self._client.run(warm_up)  # numba cache: one compile per machine, then loads
        return self._client

    def describe(self) -> str:
        where = self.address or f"LocalCluster({self.n_local})"
        return f"dask {where} ({self.workers} workers)"

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        tasks = list(tasks)
        if not tasks:
            return
        from distributed import as_completed

        client = self._ensure()
        futures = client.map(fn, tasks, pure=False)
        try:
            for _, result in as_completed(futures, with_results=True):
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


def _quiet_warm_up() -> None:
    """Pool initializer: :func:`~.worker.warm_up`, never fatal (a failure shows in the run)."""
    from .worker import warm_up

    try:
        warm_up()
    except Exception:  # pragma: no cover - the runs themselves report real problems
        pass


def make_backend(workers: int | None = None, scheduler: str | None = None,
                 dask_local: int | None = None, *, context: str = "spawn") -> Backend:
    """The backend the arguments ask for (at most one of ``scheduler`` and ``dask_local``;
    ``workers=1`` is serial; default: a process pool on all cores)."""
    if scheduler is not None and dask_local is not None:
        raise ValueError("give at most one of scheduler and dask_local")
    if scheduler is not None or dask_local is not None:
        return DaskBackend(address=scheduler, n_local=dask_local)
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    return SerialBackend() if n == 1 else ProcessBackend(n, context=context)


class Progress:
    """A one-line progress bar on stderr: runs done, failures, elapsed time and ETA."""

    def __init__(self, name: str, total: int, done: int = 0, *, enabled: bool | None = None,
                 stream: Any = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = (getattr(self.stream, "isatty", lambda: False)()
                        if enabled is None else enabled)
        self.name = name
        self.total = total
        self.done = done
        self.start_done = done
        self.failed = 0
        self.t0 = time.perf_counter()
        self._last = 0.0
        if self.enabled and done:
            self.stream.write(f"{name}: {done} of {total} runs already done, resuming\n")
        self._draw(force=True)

    def update(self, result: dict[str, Any]) -> None:
        """Count one finished run."""
        self.done += 1
        if result["meta"]["status"] != "ok":
            self.failed += 1
        self._draw(force=self.done == self.total)

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.1:
            return
        self._last = now
        elapsed = now - self.t0
        frac = self.done / self.total if self.total else 1.0
        new = self.done - self.start_done
        left = self.total - self.done
        eta = f"ETA {elapsed / new * left:5.1f} s" if new and left else " " * 9
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.name}: {self.done}/{self.total} runs [{bar:<30}] "
                          f"{100 * frac:5.1f} %  {self.failed} failed  {elapsed:6.1f} s  {eta}")
        self.stream.flush()

    def close(self) -> None:
        """End the line."""
        if self.enabled:
            self._draw(force=True)
            self.stream.write("\n")
            self.stream.flush()
