"""Writing output files so that no reader ever sees a partly written one.

Every file the project writes (plans, charts, generated problems, tables)
goes through :func:`atomic_output`: the content is written to a temporary
file in the same folder, flushed to disk and renamed over the target, so an
interrupted run leaves the old file or the new one, never half of one.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from planner.errors import OutputFileError


@contextmanager
def atomic_output(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO]:
    """Open ``path`` for writing, atomically.

    ``mode`` is ``"w"`` (text, UTF-8) or ``"wb"``.  The file appears under
    its name only when the ``with`` block ends without an exception.  A
    folder that does not exist or cannot be written raises
    :class:`OutputFileError` naming the file.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputFileError(f"cannot write '{target}': {exc.strerror or exc}") from exc
    try:
        # mkstemp makes the file private (0600): give it the old file's mode,
        # or the usual 0644 of a new file
        os.chmod(tmp, target.stat().st_mode & 0o777 if target.exists() else 0o644)
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path) as fh:
        fh.write(text)
