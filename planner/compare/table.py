"""The comparison table as text, Markdown and CSV.

The same :class:`~planner.compare.rows.Row` values are printed for a
terminal, pasted into a report as Markdown, or stored as CSV (empty cells for
unknown values, ``true``/``false`` for verdicts) and read back unchanged.
"""

from __future__ import annotations

import csv
import io
import os
from typing import Iterable, Sequence

from planner.compare.rows import Row

#: column headers of the printed table (``seconds``, the planner's own time,
#: is in the CSV: for an anytime planner it is the limit it was given)
HEADERS = {"planner": "planner", "status": "status", "reader": "reader",
           "valid": "valid (ours)",
           "val_valid": "valid (VAL)", "first_seconds": "first (s)",
           "final_seconds": "final (s)", "wall_seconds": "wall (s)", "actions": "actions",
           "makespan": "makespan", "metric": "metric", "note": "note"}


def _num(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.3f}".rstrip("0").rstrip(".") if x != int(x) else f"{int(x)}"


def _verdict(v: bool | None) -> str:
    return "-" if v is None else ("yes" if v else "NO")


def _secs(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def cells(row: Row) -> list[str]:
    """The printed cells of a row, in :data:`HEADERS` order."""
    return [row.planner, row.status, row.reader or "-", _verdict(row.valid),
            _verdict(row.val_valid),
            _secs(row.first_seconds), _secs(row.final_seconds), _secs(row.wall_seconds),
            "-" if row.actions is None else str(row.actions), _num(row.makespan),
            _num(row.metric), row.note or ""]


def format_text(rows: Sequence[Row], *, note_width: int = 70) -> str:
    """An aligned plain-text table (notes cut to ``note_width`` characters)."""
    head = list(HEADERS.values())
    body = [cells(r) for r in rows]
    for b in body:
        if len(b[-1]) > note_width:
            b[-1] = b[-1][: note_width - 3] + "..."
    widths = [max(len(x) for x in col) for col in zip(head, *body)]
    line = lambda cs: "  ".join(c.ljust(w) for c, w in zip(cs, widths)).rstrip()
    out = [line(head), line(["-" * w for w in widths])] + [line(b) for b in body]
    return "\n".join(out) + "\n"


def format_reasons(rows: Sequence[Row]) -> str:
    """Every note in full, one per planner, for under the plain table (which
    cuts them); "" when no row has one."""
    notes = [f"{r.planner}: {r.note}" for r in rows if r.note]
    return "".join(n + "\n" for n in notes)


def format_markdown(rows: Sequence[Row]) -> str:
    """A GitHub-flavoured Markdown table (``|`` in notes escaped)."""
    out = ["| " + " | ".join(HEADERS.values()) + " |",
           "|" + "|".join("---" for _ in HEADERS) + "|"]
    for r in rows:
        out.append("| " + " | ".join(c.replace("|", "\\|") for c in cells(r)) + " |")
    return "\n".join(out) + "\n"


def csv_value(v: object) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(round(v, 6))
    return str(v)


def csv_record(row: Row) -> dict[str, str]:
    """A row as CSV cells keyed by column name."""
    return {c: csv_value(getattr(row, c)) for c in Row.columns()}


def to_csv(rows: Iterable[Row]) -> str:
    """The CSV text of rows (header: :meth:`Row.columns`)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=Row.columns(), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(csv_record(r))
    return buf.getvalue()


def write_csv(rows: Iterable[Row], path: str | os.PathLike[str]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write(to_csv(rows))


def _parse_bool(s: str) -> bool | None:
    return None if s == "" else s == "true"


def _parse_float(s: str) -> float | None:
    return None if s == "" else float(s)


def row_from_record(rec: dict[str, str]) -> Row:
    """The Row of a CSV record written by :func:`csv_record` (one written
    before the first/final/wall columns reads with them empty)."""
    return Row(rec["planner"], rec["status"], _parse_bool(rec["valid"]),
               _parse_bool(rec["val_valid"]), _parse_float(rec["seconds"]),
               None if rec["actions"] == "" else int(rec["actions"]),
               _parse_float(rec["makespan"]), _parse_float(rec["metric"]), rec.get("note", ""),
               rec.get("reader", ""),
               _parse_float(rec.get("first_seconds") or ""),
               _parse_float(rec.get("final_seconds") or ""),
               _parse_float(rec.get("wall_seconds") or ""))
