"""The bottom layer: number and name checks, paths, file writes, progress (nothing of ours).

* :mod:`.validation` — the one wording of every range check (:class:`ValidationError`);
* :mod:`.paths` — checks of user-given output paths;
* :mod:`.files` — every file write: atomic replacement, streams, input-as-output refusal;
* :mod:`.progress` — the progress report of long jobs (tqdm);
* :mod:`.version` — ``__version__``.
"""
