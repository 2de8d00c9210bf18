"""Models are code: SHA-256 digests of model files, checked before they are loaded.

A stable-baselines3 ``.zip`` holds cloudpickle entries (``":serialized:"``) and a
``VecNormalize`` ``.pkl`` is a pickle: loading either runs Python code chosen by whoever
wrote the file. So the bytes of every model file are checked against a digest recorded
by someone trusted *before* anything is unpickled:

* :func:`agents.training.train` writes the SHA-256 of every model and normalisation file it
  saves into ``run.json`` (``"digests"``: path relative to the run directory -> hex digest);
* the committed model's sidecar ``agents/models/station_keeping_td3.json`` holds the
  digests of ``station_keeping_td3.zip`` and ``station_keeping_td3_vecnormalize.pkl``
  (paths relative to ``agents/models/``); the committed model loads only if they match.

:func:`verify_model_files` refuses a file whose digest differs from its record with a
one-line :class:`ModelDigestError` (a ``ValueError``) naming the file, and warns once, with
:class:`UntrustedModelWarning`, about files that no record lists (a model from elsewhere:
it is code; load it only if you trust where it came from). A matching digest proves that
the bytes are those the record describes, not that the record itself is trustworthy: a
run directory downloaded with its ``run.json`` is as trustworthy as its source.

This module imports only the standard library.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "DIGESTS_KEY",
    "TRUST_NOTE",
    "ModelDigestError",
    "Records",
    "UntrustedModelWarning",
    "digest_table",
    "read_records",
    "record_files",
    "recorded_digest",
    "run_record",
    "sha256_bytes",
    "sha256_file",
    "verify_model_files",
]

DIGESTS_KEY = "digests"
"""Key of the digest table in ``run.json`` and in the committed model's sidecar JSON."""

TRUST_NOTE = (
    "Models are code: a stable-baselines3 .zip and its VecNormalize .pkl run Python when "
    "loaded. They are loaded only after their SHA-256 digests match those recorded at "
    "training (run.json) or in the repository (agents/models/*.json); a mismatch is "
    "refused, and a file without a recorded digest is loaded with a warning. Load only "
    "models you trained yourself or whose source you trust."
)
"""One paragraph for the command-line help and the docs (``docs/agents.md``)."""


class ModelDigestError(ValueError):
    """A model file whose SHA-256 digest differs from the one recorded for it."""


class UntrustedModelWarning(UserWarning):
    """A model file without a recorded digest is being loaded (it is code)."""


def sha256_bytes(data: bytes) -> str:
    """SHA-256 of ``data`` as 64 lowercase hex digits."""
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | Path) -> str:
    """SHA-256 of the file at ``path`` as 64 lowercase hex digits (read in 1 MiB blocks)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def digest_table(root: str | Path, files: Sequence[str | Path]) -> dict[str, str]:
    """``{path relative to root (POSIX): sha256}`` of ``files`` (all under ``root``)."""
    base = Path(root)
    return {Path(f).relative_to(base).as_posix(): sha256_file(f) for f in files}


def record_files(model: str | Path) -> list[Path]:
    """The JSON files that may record the digests of ``model`` (a ``.zip``), in order: its
    sidecar ``<stem>.json``, ``run.json`` beside it, ``run.json`` one level up (the
    ``best/`` and ``checkpoints/`` of a run directory)."""
    p = Path(model)
    return [p.with_suffix(".json"), p.parent / "run.json", p.parent.parent / "run.json"]


def _read_record(record: Path) -> dict[str, Any] | None:
    """A record file's JSON object (None if missing, unreadable or not an object). Only
    parsed as JSON: nothing in it is executed."""
    if not record.is_file():
        return None
    try:
        data = json.loads(record.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


Records = Mapping[Path, dict[str, Any] | None]
"""Each of a model's :func:`record_files` -> its JSON object (None: missing or unreadable)."""


def read_records(model: str | Path) -> dict[Path, dict[str, Any] | None]:
    """Every record file of ``model`` (a ``.zip``, or a run directory: its ``model.zip``),
    read once, in the order of :func:`record_files`: what one load of a model looks up
    (its record, then the digests of its files)."""
    p = Path(model)
    return {r: _read_record(r) for r in record_files(p / "model.zip" if p.is_dir() else p)}


def run_record(model: str | Path, records: Records | None = None) -> dict[str, Any]:
    """The training record of ``model`` (a ``.zip``, or a run directory: its
    ``model.zip``): the first of its :func:`record_files` that holds a JSON object (the
    sidecar of a committed model, or the ``run.json`` of ``tlp train``: ``algo``,
    ``config`` with ``env_id`` and ``env_kwargs``, the digests); ``{}`` if none does.
    The one look-up of a model's record (evaluation, ``tlp run --agent``, the digests);
    ``records``: those :func:`read_records` has read (read now if not given)."""
    found = (read_records(model) if records is None else records).values()
    return next((data for data in found if data is not None), {})


def recorded_digest(path: Path, records: Records) -> tuple[str, Path] | None:
    """The digest recorded for ``path`` by the first of ``records`` (:func:`read_records`)
    that lists it, and that record's path (None if none does)."""
    target = path.resolve()
    for record, data in records.items():
        table = (data or {}).get(DIGESTS_KEY)
        if not isinstance(table, Mapping):
            continue
        try:
            key = target.relative_to(record.resolve().parent).as_posix()
        except ValueError:
            continue
        if key in table:
            return str(table[key]).lower(), record
    return None


def verify_model_files(contents: Mapping[Path, bytes], *, model: Path,
                       require_record: bool = False, records: Records | None = None) -> None:
    """Check the bytes of a model's files against their recorded digests, before loading.

    :param contents: file path -> the bytes that will be loaded (the ``.zip`` and its
        ``.pkl``), read once so that what is checked is what is loaded.
    :param model: the model ``.zip`` (its :func:`record_files` are searched).
    :param require_record: refuse (instead of warning about) files without a recorded
        digest (the committed model).
    :param records: the model's :func:`read_records` (read now if not given).
    :raises ModelDigestError: a digest differs from its record, or ``require_record`` and
        a file has none; the one-line message names the file.
    :warns UntrustedModelWarning: once, naming every file without a recorded digest.
    """
    if records is None:
        records = read_records(model)
    unknown: list[str] = []
    for path, data in contents.items():
        found = recorded_digest(path, records)
        if found is None:
            if require_record:
                raise ModelDigestError(f"{path}: no SHA-256 digest recorded for it in "
                                       f"{next(iter(records))}; refusing to load it (models "
                                       "are code)")
            unknown.append(str(path))
            continue
        expected, record = found
        actual = sha256_bytes(data)
        if actual != expected:
            raise ModelDigestError(f"{path}: SHA-256 {actual} does not match {expected} "
                                   f"recorded in {record}; refusing to load it (models are "
                                   f"code: the file was changed or replaced)")
    if unknown:
        warnings.warn(f"{', '.join(unknown)}: no recorded SHA-256 digest; a model file is "
                      f"code that runs when loaded, load it only if you trust its origin",
                      UntrustedModelWarning, stacklevel=3)
