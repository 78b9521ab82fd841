"""Reading and writing plan files in the IPC formats.

Two formats exist, and VAL reads both:

- sequential: one ``(action arg...)`` a line, optionally numbered
  (``0: (pick-up a)``); the line order (or the numbers) is the plan order;
- temporal: ``time: (action arg...) [duration]`` a line, e.g.
  ``0.000: (turn_to s d1 d2) [18.170]``.

Both allow ``;`` comments, blank lines and any letter case.  A plan is
temporal when its lines carry durations; a line of a temporal plan without a
duration is an instantaneous action at that time (PDDL 2.1 allows mixing).
A timed file without durations whose times are distinct whole numbers is a
numbered sequential plan (the numbers give the order); with equal or
fractional times it is a temporal plan of instantaneous steps, as VAL reads
it (equal times are simultaneous).
Every line must have a ``time:`` prefix or none must: a file that mixes them,
has a negative time, or holds anything that is not a plan line, raises
:class:`~planner.errors.PlanSyntaxError` pointing at ``file:line:col``.

Times are written with a fixed number of decimals (three by default, as the
IPC planners do), so a written plan reads back to the same plan once its
times have been rounded: ``read(write(read(write(p)))) == read(write(p))``.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from planner.errors import PlanSyntaxError, SourceSpan
from planner.fileio import read_text, write_text_atomic
from planner.plans.plan import Plan, PlanStep

_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_NAME = re.compile(r"[^\s()\[\];:]+")
_NUMBER_RE = re.compile(_NUMBER)
_WS = re.compile(r"\s*")
_TOKEN = re.compile(r"[^\s()\[\]]+|\S")


@dataclass(frozen=True)
class _Line:
    """One parsed plan line, before the plan-wide checks."""

    prefix: float | None
    name: str
    args: tuple[str, ...]
    duration: float | None
    span: SourceSpan
    prefix_span: SourceSpan | None


class _Cursor:
    """A position in one line, with the error helper that knows where it is."""

    def __init__(self, text: str, line: str, lineno: int, source: str) -> None:
        self.text, self.line, self.lineno, self.source = text, line, lineno, source
        self.pos = 0

    def span(self, pos: int | None = None, end: int | None = None) -> SourceSpan:
        p = self.pos if pos is None else pos
        return SourceSpan(self.source, self.lineno, p + 1, self.lineno,
                          None if end is None else end + 1, text=self.text)

    def fail(self, message: str, hint: str | None = None, pos: int | None = None) -> PlanSyntaxError:
        return PlanSyntaxError(message, self.span(pos), hint=hint)

    def skip_ws(self) -> None:
        self.pos = _WS.match(self.line, self.pos).end()  # type: ignore[union-attr]

    def peek(self) -> str:
        return self.line[self.pos] if self.pos < len(self.line) else ""

    def number(self, what: str) -> float:
        m = _NUMBER_RE.match(self.line, self.pos)
        if m is None:
            raise self.fail(f"expected {what} (a number), found {self._found()}")
        self.pos = m.end()
        return float(m.group())

    def _found(self) -> str:
        if self.pos >= len(self.line):
            return "the end of the line"
        m = _TOKEN.match(self.line, self.pos)
        return repr(m.group() if m else self.line[self.pos])


def _strip_comment(line: str) -> str:
    cut = line.find(";")
    return line if cut < 0 else line[:cut]


def _parse_line(cur: _Cursor) -> _Line:
    """``[number ':'] '(' name arg* ')' ['[' number ']']``."""
    line = cur.line
    cur.skip_ws()
    start_col = cur.pos
    prefix = None
    prefix_span = None
    if cur.peek() != "(":
        if _NUMBER_RE.match(line, cur.pos) is None:
            raise cur.fail(f"expected '(' or 'time:' at the start of a plan step, found {cur._found()}",
                           hint="a plan line looks like '(action arg ...)' or "
                                "'0.000: (action arg ...) [1.000]'")
        p0 = cur.pos
        prefix = cur.number("a time or step number")
        prefix_span = cur.span(p0, cur.pos)
        if prefix < 0:
            raise PlanSyntaxError(f"negative time {line[p0:cur.pos]}: a plan starts at time 0",
                                  prefix_span, hint="a step's time is 0 or later")
        cur.skip_ws()
        if cur.peek() != ":":
            raise cur.fail(f"expected ':' after the time {line[p0:cur.pos].strip()}, found {cur._found()}")
        cur.pos += 1
        cur.skip_ws()
        if cur.peek() != "(":
            raise cur.fail(f"expected '(' to open the action, found {cur._found()}")
    open_at = cur.pos
    cur.pos += 1
    cur.skip_ws()
    m = _NAME.match(line, cur.pos)
    if m is None:
        raise cur.fail(f"expected an action name after '(', found {cur._found()}")
    name = m.group().lower()
    cur.pos = m.end()
    args: list[str] = []
    while True:
        cur.skip_ws()
        ch = cur.peek()
        if ch == ")":
            cur.pos += 1
            break
        if ch == "":
            raise cur.fail(f"expected ')' to close the action opened at column {open_at + 1}, "
                           "found the end of the line")
        m = _NAME.match(line, cur.pos)
        if m is None:
            raise cur.fail(f"expected an object name or ')', found {cur._found()}")
        args.append(m.group().lower())
        cur.pos = m.end()
    step_end = cur.pos
    cur.skip_ws()
    duration = None
    if cur.peek() == "[":
        cur.pos += 1
        cur.skip_ws()
        duration = cur.number("a duration")
        cur.skip_ws()
        if cur.peek() != "]":
            raise cur.fail(f"expected ']' after the duration, found {cur._found()}")
        cur.pos += 1
        cur.skip_ws()
    if cur.pos < len(line):
        raise cur.fail(f"unexpected text after the plan step: {cur._found()}",
                       hint="write one action a line")
    return _Line(prefix, name, tuple(args), duration, cur.span(start_col, step_end), prefix_span)


def parse_plan(text: str, source: str = "<plan>") -> Plan:
    """Parse the text of a plan file.

    Parameters
    ----------
    text:
        The file's content.
    source:
        The file name used in error messages and kept in ``Plan.source``.

    Returns
    -------
    Plan
        Temporal (``temporal=True``, every step with a start) when any line
        has a ``[duration]``; sequential otherwise, in the order of the step
        numbers when the lines have them (stable for equal numbers), which is
        the order VAL executes them in.

    Raises
    ------
    PlanSyntaxError
        For a line that is not a plan step, or a file mixing timed and
        untimed lines (the error points at the first line that breaks the
        pattern set by the first step).
    """
    lines: list[_Line] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        body = _strip_comment(raw)
        if not body.strip():
            continue
        lines.append(_parse_line(_Cursor(text, body, lineno, source)))
    if not lines:
        return Plan((), temporal=False, source=source)
    timed = lines[0].prefix is not None
    for ln in lines[1:]:
        if (ln.prefix is not None) != timed:
            first = lines[0].span
            kind = "has a time prefix" if timed else "has no time prefix"
            raise PlanSyntaxError(
                f"this step {'has no' if timed else 'has a'} time prefix, but the first step "
                f"(line {first.line}) {kind}; a plan must be all timed or all untimed",
                ln.prefix_span or ln.span,
                hint="write every step as 'time: (action ...)' or none of them")
    temporal = any(ln.duration is not None for ln in lines)
    if temporal:
        if not timed:
            ln = next(ln for ln in lines if ln.duration is not None)
            raise PlanSyntaxError("this step has a duration but no start time",
                                  ln.span, hint="write it as 'time: (action ...) [duration]'")
        steps = tuple(PlanStep(ln.name, ln.args, start=ln.prefix, duration=ln.duration, span=ln.span)
                      for ln in lines)
        return Plan(steps, temporal=True, source=source)
    if timed:
        times = [ln.prefix for ln in lines]
        if len(set(times)) < len(times) or any(not float(t).is_integer() for t in times):
            # Equal or fractional times: instantaneous steps at those times (VAL
            # executes equal times as one happening), not mere step numbers.
            steps = tuple(PlanStep(ln.name, ln.args, start=ln.prefix, span=ln.span) for ln in lines)
            return Plan(steps, temporal=True, source=source)
    order = sorted(range(len(lines)), key=lambda i: (lines[i].prefix or 0.0, i)) if timed \
        else range(len(lines))
    steps = tuple(PlanStep(lines[i].name, lines[i].args, span=lines[i].span) for i in order)
    return Plan(steps, temporal=False, source=source)


def read_plan(path: str | os.PathLike[str]) -> Plan:
    """Read a plan file (see :func:`parse_plan`).

    Raises
    ------
    InputFileError
        When the file cannot be read.
    PlanSyntaxError
        When it is not a plan.
    """
    return parse_plan(read_text(path, "plan file"), source=str(Path(path)))


def _fmt(x: float, decimals: int) -> str:
    s = f"{x:.{decimals}f}"
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s


def format_plan(plan: Plan, *, decimals: int = 3) -> str:
    """The text of a plan file.

    Sequential plans are written as ``(name arg...)`` lines; temporal plans
    as ``start: (name arg...) [duration]`` with ``decimals`` decimals (a step
    without a duration, an instantaneous action, gets no ``[...]``).
    """
    out = []
    for s in plan.steps:
        if plan.temporal:
            if s.start is None:
                raise ValueError(f"step {s.label} of a temporal plan has no start time")
            line = f"{_fmt(s.start, decimals)}: {s.label}"
            if s.duration is not None:
                line += f" [{_fmt(s.duration, decimals)}]"
        else:
            line = s.label
        out.append(line)
    return "".join(line + "\n" for line in out)


def write_plan(plan: Plan, path: str | os.PathLike[str], *, decimals: int = 3) -> None:
    """Write a plan file atomically: a reader sees the old file or the new one,
    never a partly written one (a temporary file in the same folder is
    written, flushed and renamed over ``path``)."""
    write_text_atomic(path, format_plan(plan, decimals=decimals))
