"""The physics of the coupled tendon-hull model: numpy, scipy and numba only.

* :mod:`.layout` — names of the slots in the flat arrays the kernels take.
* :mod:`.quantities` — the table of named output quantities and the compiled reader.
* :mod:`.kernels` — compiled per-step code: kinematics, forces, time step.
* :mod:`.loads` — compiled low-frequency loads: gusts, varying current, wave drift.
* :mod:`.model` — packs a configuration and a sea state into kernel arrays; the state.
* :mod:`.statics` — static equilibrium by Newton's method on the same forces.
* :mod:`.linear` — natural modes of the model linearised about its static state.

numba's on-disk cache (``cache=True``) is invalidated when a function's own file changes,
not when a compiled function it calls in another file does; :func:`_drop_stale_cache`
therefore drops the cache of this package whenever any of its compiled source files
changed.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent
_STAMP = "tlp_env_sources.stamp"


def _drop_stale_cache() -> None:
    """Delete numba cache files next to the compiled sources when one of them changed."""
    sources = sorted(_HERE.glob("*.py"))
    digest = hashlib.sha256()
    for path in sources:
        try:
            st = path.stat()
        except OSError:
            continue
        digest.update(f"{path.name}:{st.st_size}:{st.st_mtime_ns};".encode())
    stamp = digest.hexdigest()
    cache = _HERE / "__pycache__"
    try:
        if (cache / _STAMP).read_text() == stamp:
            return
    except OSError:
        pass
    try:
        for directory in {cache, *(p.parent / "__pycache__" for p in sources)}:
            if directory.is_dir():
                for f in directory.iterdir():
                    if f.suffix in (".nbi", ".nbc"):
                        f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        tmp = cache / f"{_STAMP}.{os.getpid()}"
        tmp.write_text(stamp)
        tmp.replace(cache / _STAMP)
    except OSError:  # a read-only installation: numba then caches elsewhere
        pass


_drop_stale_cache()
