"""One error hierarchy for everything a user can get wrong.

Every error caused by user input is a :class:`PlannerError`.  Errors about a
place in a file carry a :class:`SourceSpan`; ``str(err)`` gives the
``file:line:col: message`` form, and :meth:`PlannerError.render` adds the
source line with a caret under the spot, as compilers do.  The command line
prints ``render()`` and exits with status 2.

What is accepted but doubtful (a parent type never declared, a requirement
left out) is a :class:`PlannerWarning`: a value, not an exception, carried on
the models and on :class:`planner.api.Loaded` so that the library never prints
and the command line decides where warnings go (stderr).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class SourceSpan:
    """A region of a source file; lines and columns count from 1."""

    file: str
    line: int
    column: int
    end_line: int | None = None
    end_column: int | None = None
    text: str | None = None  # the whole source text, for rendering context

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"

    def source_line(self) -> str | None:
        """The text of the first line of the span, if the source is known."""
        text = self.text
        if text is None:
            try:
                text = Path(self.file).read_text(encoding="utf-8", errors="replace")
            except OSError:
                return None
        lines = text.splitlines()
        if 1 <= self.line <= len(lines):
            return lines[self.line - 1]
        return None

    def __repr__(self) -> str:  # keep the source text out of reprs
        return f"SourceSpan({self.file!r}, {self.line}, {self.column})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SourceSpan):
            return NotImplemented
        return (self.file, self.line, self.column, self.end_line, self.end_column) == (
            other.file, other.line, other.column, other.end_line, other.end_column)

    def __hash__(self) -> int:
        return hash((self.file, self.line, self.column))


@dataclass(frozen=True)
class PlannerWarning:
    """Input that is accepted but probably not what its author meant.

    ``str(w)`` gives ``file:line:col: warning: message (breadcrumbs)``, the
    form compilers print, so that editors can jump to it.

    ``note``: a remark on a file that is right as written, such as a domain
    action no object of this problem can take part in (a general domain
    used for a small problem, as the project's own case study does);
    printed as ``note:``, by ``planner ground`` and with ``--verbose`` only.
    A warning proper is printed by every command: it says that the files
    may not mean what their author meant (an undeclared parent type, a
    feature without its requirement, an action whose conditions no
    reachable fact matches, a goal atom no action adds).
    """

    message: str
    span: SourceSpan | None = None
    context: tuple[str, ...] = ()
    note: bool = False

    def __str__(self) -> str:
        where = f"{self.span}: " if self.span is not None else ""
        crumbs = f" ({' > '.join(self.context)})" if self.context else ""
        return f"{where}{'note' if self.note else 'warning'}: {self.message}{crumbs}"


class PlannerError(Exception):
    """Base of every error the project raises for bad input.

    Parameters
    ----------
    message:
        What is wrong, in words a user understands.
    span:
        Where, if the error is about a place in a file.
    context:
        Breadcrumbs from the outside in, e.g. ``("action 'stack'", "effect")``.
    hint:
        What the user may have meant or can do.
    """

    def __init__(self, message: str, span: SourceSpan | None = None,
                 context: tuple[str, ...] = (), hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.context = tuple(context)
        self.hint = hint

    def __str__(self) -> str:
        where = f"{self.span}: " if self.span is not None else ""
        crumbs = f" ({' > '.join(self.context)})" if self.context else ""
        return f"{where}{self.message}{crumbs}"

    def render(self) -> str:
        """The message, the offending source line and a caret under the spot."""
        out = [str(self)]
        if self.span is not None:
            line = self.span.source_line()
            if line is not None:
                line = line.expandtabs(1)  # one column per character, as lark counts
                out.append(f"    {line}")
                width = 1
                if self.span.end_line == self.span.line and self.span.end_column:
                    width = max(1, self.span.end_column - self.span.column)
                out.append("    " + " " * (self.span.column - 1) + "^" * width)
        if self.hint:
            out.append(f"hint: {self.hint}")
        return "\n".join(out)


class InputFileError(PlannerError):
    """A file that cannot be read (missing, a directory, not text)."""


class OptionError(PlannerError):
    """A command-line option that cannot work: an unknown planner name, a
    selection that selects nothing, a population too large for the memory."""


class OutputFileError(PlannerError):
    """An output file that cannot be written (no such folder, no permission)."""


class PDDLSyntaxError(PlannerError):
    """PDDL text that does not follow the grammar."""


class PDDLSemanticError(PlannerError):
    """Well-formed PDDL that names undefined things or uses them wrongly."""


class UnsupportedRequirementError(PlannerError):
    """A PDDL feature the project does not support (refused, never misparsed)."""


class GroundingError(PlannerError):
    """Grounding failed: too large, or an expression it cannot represent."""


class PlanSyntaxError(PlannerError):
    """A plan file that does not follow the IPC plan format."""
