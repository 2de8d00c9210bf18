"""``run(spec, out_dir)``: execute a campaign, resumably, and assemble its results."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..base.progress import Progress
from . import report as _report
from . import store
from .backends import CONNECT_TIMEOUT, Backend, SerialBackend, make_backend
from .lock import campaign_lock
from .spec import CampaignSpec, load_spec
from .worker import execute

__all__ = ["CampaignResult", "run"]


@dataclass
class CampaignResult:
    """What :func:`run` did.

    Attributes
    ----------
    spec : CampaignSpec
        The validated spec.
    out_dir : Path
        The campaign directory.
    dataset : xarray.Dataset
        All runs (also in ``out_dir / "campaign.nc"``).
    n_runs, n_new, n_skipped, n_failed : int
        Runs in all, run now, found finished on disk, failed (with a reason).
    wall_time : float
        Wall time of :func:`run` [s], of which ``run_time`` executing runs.
    backend : str
        Where the new runs executed.
    figures : list of Path
        PNG files written; ``report`` the ``report.md`` (or None).
    """

    spec: CampaignSpec
    out_dir: Path
    dataset: Any
    n_runs: int
    n_new: int
    n_skipped: int
    n_failed: int
    wall_time: float
    run_time: float
    backend: str
    figures: list[Path] = field(default_factory=list)
    report: Path | None = None

    @property
    def result_file(self) -> Path:
        """The combined NetCDF file."""
        return self.out_dir / store.RESULT

    def failures(self) -> list[tuple[int, str]]:
        """``(run, reason)`` of every failed run."""
        ds = self.dataset
        return [(int(i), str(r)) for i, s, r in
                zip(ds["run"].values, ds["status"].values, ds["reason"].values, strict=True)
                if s != "ok"]


def run(spec: str | Path | dict[str, Any] | CampaignSpec, out_dir: str | Path, *,
        workers: int | None = None, scheduler: str | None = None,
        dask_local: int | None = None, backend: Backend | None = None,
        progress: bool | None = None, restart: bool = False, plots: bool = True,
        report: bool = True, context: str = "spawn",
        connect_timeout: float = CONNECT_TIMEOUT) -> CampaignResult:
    """Run a campaign: every run not yet on disk, then the result file, figures and report.

    Parameters
    ----------
    spec : path, dict or CampaignSpec
        The spec (see :mod:`tlp_env.campaign.spec`).
    out_dir : path
        Campaign directory; finished runs already there (same spec hash) are skipped.
    workers : int, optional
        Local worker processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        Dask scheduler address (``"tcp://HOST:PORT"``): run on that cluster.
    dask_local : int, optional
        Start a Dask ``LocalCluster`` with this many workers.
    backend : Backend, optional
        An existing backend (then ``workers``, ``scheduler`` and ``dask_local`` are ignored;
        it is not closed), to share one pool between campaigns.
    progress : bool, optional
        Runs done on stderr (:class:`tlp_env.base.progress.Progress`: a bar on a terminal, a
        line every 10 s elsewhere); default: only when stderr is a terminal (``tlp
        campaign`` shows it always, ``--no-progress`` hides it).
    restart : bool
        Discard the finished runs in ``out_dir`` (needed when its spec differs).
    plots, report : bool
        Write ``figures/*.png`` and ``report.md`` (needs matplotlib).
    context : {"spawn", "forkserver"}
        Start method of local worker processes.
    connect_timeout : float
        Seconds to wait for the Dask ``scheduler``.

    Returns
    -------
    CampaignResult

    Raises
    ------
    SpecError
        For an invalid spec (naming the key), before anything runs.
    OutputDirError
        If ``out_dir`` is a file or cannot be written, before anything runs.
    CampaignLockedError
        If another campaign is running on ``out_dir`` (a :class:`ResumeError`).
    ResumeError
        If ``out_dir`` holds runs of another spec and ``restart`` is false.
    SchedulerError
        If no Dask scheduler answers at ``scheduler`` within ``connect_timeout``.
    """
    t0 = time.perf_counter()
    spec = load_spec(spec)
    out = store.check_output_dir(out_dir)
    with campaign_lock(out):
        return _run_locked(spec, out, t0, workers=workers, scheduler=scheduler,
                           dask_local=dask_local, backend=backend, progress=progress,
                           restart=restart, plots=plots, report=report, context=context,
                           connect_timeout=connect_timeout)


def _run_locked(spec: CampaignSpec, out: Path, t0: float, *, workers: int | None,
                scheduler: str | None, dask_local: int | None, backend: Backend | None,
                progress: bool | None, restart: bool, plots: bool, report: bool,
                context: str, connect_timeout: float) -> CampaignResult:
    """:func:`run` once the directory is checked and locked."""
    out = store.prepare(out, spec, restart=restart)
    done = store.finished_runs(out, spec)
    tasks = [t for t in spec.tasks() if t.index not in done]
    own = backend is None
    if own:
        backend = (SerialBackend() if len(tasks) <= 1 and scheduler is None
                   and dask_local is None else
                   make_backend(workers, scheduler, dask_local, context=context,
                                connect_timeout=connect_timeout))
    assert backend is not None
    shown = sys.stderr.isatty() if progress is None else progress
    bar = Progress(f"campaign {spec.name}", spec.n_runs, "run", done=len(done), enabled=shown)
    if done:
        bar.write(f"campaign {spec.name}: {len(done)} of {spec.n_runs} runs already done, "
                  "resuming")
    t_run = time.perf_counter()
    failed = 0
    try:
        for result in backend.map_unordered(execute, tasks):
            store.write_run(out, result)
            failed += result["meta"]["status"] != "ok"
            bar.update(1, failed=failed)
    finally:
        bar.close()
        if own:
            backend.close()
    run_time = time.perf_counter() - t_run
    ds = store.assemble(out, spec)
    store.write_dataset(ds, out / store.RESULT)
    figures: list[Path] = []
    report_path = None
    if plots or report:
        figures, report_path = _report.write(ds, spec, out, plots=plots, report=report)
    return CampaignResult(
        spec=spec, out_dir=out, dataset=ds, n_runs=spec.n_runs, n_new=len(tasks),
        n_skipped=len(done), n_failed=int(ds.attrs["n_failed"]),
        wall_time=time.perf_counter() - t0, run_time=run_time, backend=backend.describe(),
        figures=figures, report=report_path,
    )
