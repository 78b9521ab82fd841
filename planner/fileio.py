"""Reading input files and writing output files, the same way everywhere.

Every input file (PDDL, plans) is read by :func:`read_text`, so a missing
file, a folder or a binary file gets one wording whatever the command.
Every file the project writes (plans, charts, generated problems, tables)
goes through :func:`atomic_output`: the content is written to a temporary
file in the same folder, flushed to disk and renamed over the target, so an
interrupted run leaves the old file or the new one, never half of one.
A process that must end at once (``planner solve``'s time limit, from
another thread) first calls :func:`remove_unfinished`, which deletes the
temporary files of the writes still under way.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from planner.errors import InputFileError, OutputFileError

_UNFINISHED: set[str] = set()   # temporary files of the writes under way


def read_text(path: str | os.PathLike[str], what: str = "text file") -> str:
    """The text of an input file (UTF-8, else Latin-1, as PDDL files of the
    1990s are); :class:`InputFileError` for a file that is missing, a folder,
    unreadable or binary (NUL bytes).  ``what`` names the file expected, e.g.
    "PDDL file"."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise InputFileError(f"file not found: {p}") from None
    except IsADirectoryError:
        raise InputFileError(f"{p} is a directory, not a {what}") from None
    except OSError as exc:
        raise InputFileError(f"cannot read {p}: {exc.strerror or exc}") from exc
    if b"\x00" in data:
        raise InputFileError(f"{p} is not a text file (it contains NUL bytes)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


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
    _UNFINISHED.add(tmp)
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
    finally:
        _UNFINISHED.discard(tmp)


def remove_unfinished() -> None:
    """Delete the temporary files of the atomic writes under way (before the
    process ends without unwinding, ``os._exit``): their targets keep their
    old content, or do not appear."""
    for tmp in list(_UNFINISHED):
        try:
            os.unlink(tmp)
        except OSError:
            pass


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path) as fh:
        fh.write(text)


def check_output(path: str | os.PathLike[str], option: str = "") -> None:
    """Raise :class:`OutputFileError` now when ``path`` cannot be written
    later: its folder missing, not a folder or not writable, or ``path`` a
    folder.  Commands check every output before any work, so that a typo in
    a folder name does not cost a whole search.  ``option`` names the
    option that gave it (``-o``, ``--gantt``) in the message."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    what = f"cannot write {option + ' ' if option else ''}'{target}'"
    if target.is_dir():
        raise OutputFileError(f"{what}: it is a folder")
    if not folder.exists():
        raise OutputFileError(f"{what}: the folder '{folder}' does not exist",
                              hint="create it first, or write elsewhere")
    if not folder.is_dir():
        raise OutputFileError(f"{what}: '{folder}' is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputFileError(f"{what}: the folder '{folder}' is not writable")
