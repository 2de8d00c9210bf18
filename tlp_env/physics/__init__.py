"""The physics of the coupled tendon-hull model: numpy and numba only, arrays in, arrays out.

Nothing here imports another package of ours (``tests/test_architecture.py`` checks it):
the set-up from a configuration and a sea state is :mod:`tlp_env.model`.

* :mod:`.layout` — names of the slots in the flat arrays the kernels take.
* :mod:`.arrays` — the array bundles (model, state, output) the kernels read and write.
* :mod:`.quantities` — the table of named output quantities and the compiled reader.
* :mod:`.kinematics` — compiled wave kinematics at the nodes, the ramp.
* :mod:`.forces` — compiled Morison, buoyancy and tendon forces.
* :mod:`.kernels` — the compiled time step and integration loop.
* :mod:`.loads` — compiled low-frequency loads: gusts, varying current, wave drift.
* :mod:`.statics` — static equilibrium by Newton's method on the same forces.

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
