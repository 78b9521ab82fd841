"""PDDL text -> the lifted model of :mod:`planner.pddl.model`.

Parsing is two steps.  Lark's LALR(1) parser, driven by ``grammar.lark``
(compiled once per process, :mod:`planner.pddl.grammar`), turns the text
into a parse tree; :class:`~planner.pddl.transformer.ToModel`, a lark
transformer, turns the tree bottom-up into frozen model objects, each with
the :class:`~planner.errors.SourceSpan` of its text.  Everything the
transformer needs (file name, source text) is given to its constructor, so
nothing is shared between two parses except the compiled grammar.

Faults are reported as :class:`~planner.errors.PlannerError` subclasses, never
as lark's own exceptions: :class:`PDDLSyntaxError` for text that does not
follow the grammar (at the offending token, with what was expected in the
words a person would type), :class:`UnsupportedRequirementError` for features
the project refuses (named, at their position), and :class:`InputFileError`
for files that cannot be read (the requirement tables are in
:mod:`planner.pddl.requirements`).  Names are lower-cased in the model;
spans keep the original text for messages.

The loaders run the semantic checks of :mod:`planner.pddl.checks` on what
they return, so a caller gets a model whose names all resolve.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from lark.exceptions import UnexpectedInput, VisitError

from planner.errors import InputFileError, PDDLSyntaxError, SourceSpan
from planner.fileio import read_text
from planner.pddl import model as m
from planner.pddl.checks import check_domain, check_problem
from planner.pddl.grammar import lark_parser, syntax_error
from planner.pddl.requirements import SUPPORTED_REQUIREMENTS
from planner.pddl.transformer import ToModel


# ---------------------------------------------------------------- public API
def parse_domain(text: str, file: str = "<domain>", *, check: bool = True) -> m.Domain:
    """Parse the text of a PDDL domain.

    Parameters
    ----------
    text:
        The whole domain file.
    file:
        The name shown in error messages and stored in spans.
    check:
        Run :func:`planner.pddl.checks.check_domain` (the default), so that
        every name used is declared; its warnings are the returned domain's
        ``warnings``.

    Raises
    ------
    PDDLSyntaxError, PDDLSemanticError, UnsupportedRequirementError
    """
    domain = parse_text(text, file, "domain")
    if check:
        domain = replace(domain, warnings=check_domain(domain))
    return domain


def parse_problem(text: str, file: str = "<problem>", *, domain: m.Domain | None = None,
                  check: bool = True) -> m.Problem:
    """Parse the text of a PDDL problem.

    With ``domain`` given (and ``check`` true) the problem is checked against
    it by :func:`planner.pddl.checks.check_problem`; without, only its syntax
    and its requirements are checked, since names can only be resolved
    against a domain.  The check's warnings are the problem's ``warnings``.
    """
    problem = parse_text(text, file, "problem")
    if check and domain is not None:
        problem = replace(problem, warnings=check_problem(domain, problem))
    return problem


def parse_domain_file(path: str | Path, *, check: bool = True) -> m.Domain:
    """Read and parse a domain file (see :func:`parse_domain`)."""
    return parse_domain(read_source(path), str(path), check=check)


def parse_problem_file(path: str | Path, *, domain: m.Domain | None = None,
                       check: bool = True) -> m.Problem:
    """Read and parse a problem file (see :func:`parse_problem`)."""
    return parse_problem(read_source(path), str(path), domain=domain, check=check)


def load(domain_path: str | Path, problem_path: str | Path) -> tuple[m.Domain, m.Problem]:
    """Read, parse and check a domain and a problem of it."""
    domain = parse_domain_file(domain_path)
    problem = parse_problem_file(problem_path, domain=domain)
    return domain, problem


def read_source(path: str | Path) -> str:
    """The text of a PDDL file, or :class:`InputFileError` naming it."""
    return read_text(path, "PDDL file")


# ------------------------------------------------------------------ parsing
def parse_text(text: str, file: str, start: str,
                   transformer: type[ToModel] | None = None) -> Any:
    """The model of ``text`` parsed from the grammar's rule ``start``
    ("domain", "problem" or "event", whose transformer extends
    :class:`ToModel`), every fault raised as our own error."""
    if "\x00" in text:
        raise InputFileError(f"{file} is not a text file (it contains NUL bytes)")
    try:
        tree = lark_parser().parse(text, start=start)
    except UnexpectedInput as exc:
        raise syntax_error(exc, text, file, start) from None
    try:
        return (transformer or ToModel)(file, text).transform(tree)
    except VisitError as exc:
        # the transformer raises our errors; lark wraps them, so unwrap
        raise exc.orig_exc from None
    except RecursionError:
        raise PDDLSyntaxError("formula nested too deeply",
                              SourceSpan(file, 1, 1, text=text)) from None


__all__ = ["SUPPORTED_REQUIREMENTS", "load", "parse_domain", "parse_domain_file",
           "parse_problem", "parse_problem_file", "parse_text", "read_source"]
