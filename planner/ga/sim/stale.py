"""Numba's on-disk cache, dropped when any source it compiled from changes.

Numba checks a cached function against the file that defines it only, so a
kernel that inlines or calls code of another file (``kernel.evaluate_rows``
inlines :mod:`~planner.ga.sim.rules`; ``kernel22`` compiles the window rule
of :mod:`planner.grounding.timed`) would keep running the old machine code
after that file is edited.  :func:`drop_stale` keeps one digest of every
source the kernels compile from and empties the caches when it changes, so
an edit is always compiled (a fresh clone has no cache: nothing to drop).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2]        # the planner package
#: the sources of compiled code (every njit function and what it calls; the
#: kernels read grounding/semantics.py's tolerances as compile-time constants)
SOURCES = ("ga/sim/*.py", "ga/heuristics/*.py", "grounding/timed.py", "grounding/semantics.py")
STAMP = PACKAGE / "ga" / "sim" / "__pycache__" / "numba-sources.sha256"


def digest(sources: list[Path]) -> str:
    """One digest of the files' names and bytes, in a fixed order."""
    h = hashlib.sha256()
    for path in sorted(sources):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def drop_stale(sources: list[Path], stamp: Path) -> bool:
    """Remove numba's cache files (``*.nbi``, ``*.nbc``) beside ``sources``
    when their digest differs from the one in ``stamp``, and record the new
    one.  True when caches were dropped.  A folder that cannot be written
    (an installed package) is left as it is: numba then caches elsewhere."""
    now = digest(sources)
    try:
        if stamp.read_text() == now:
            return False
    except OSError:
        pass
    dropped = False
    for folder in sorted({p.parent / "__pycache__" for p in sources}):
        for f in [*folder.glob("*.nbi"), *folder.glob("*.nbc")]:
            try:
                f.unlink()
                dropped = True
            except OSError:
                pass        # another process removed it first, or read-only
    try:
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}")
        tmp.write_text(now)
        tmp.replace(stamp)
    except OSError:
        pass
    return dropped


def project_sources() -> list[Path]:
    """The project's compiled sources (:data:`SOURCES`)."""
    return [p for pattern in SOURCES for p in PACKAGE.glob(pattern)]


def drop_stale_project_cache() -> bool:
    """:func:`drop_stale` for the project's kernels; with ``NUMBA_CACHE_DIR``
    set the user keeps the cache where they put it, untouched."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    return drop_stale(project_sources(), STAMP)
