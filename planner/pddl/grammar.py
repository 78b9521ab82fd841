"""The compiled grammar (``grammar.lark``, LALR(1)) and lark's parse
failures in the words a person would type: a :class:`PDDLSyntaxError` at the
offending token, with what was expected and, for a misspelt keyword, the
nearest one the parser could take there."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Iterable

import lark
from lark import Lark
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from planner.errors import PDDLSyntaxError, SourceSpan
from planner.pddl.checks_names import did_you_mean

GRAMMAR_FILE = Path(__file__).with_name("grammar.lark")

#: what a person would type for each named terminal of the grammar
_TERMINAL_WORDS = {
    "NAME": "a name",
    "VARIABLE": "a variable like ?x",
    "REQUIREMENT": "a requirement like :strips",
    "NUMBER": "a number",
    "ANY": "a token",
    "HASH_T": "'#t'",
    "$END": "the end of the file",
    "<END-OF-FILE>": "the end of the file",
}

#: lark's analysed grammar, kept next to the bytecode (lark checks the
#: grammar's hash on load and rebuilds on a mismatch or an unreadable file)
GRAMMAR_CACHE = GRAMMAR_FILE.with_name("__pycache__") / f"grammar.lark-{lark.__version__}.cache"


@lru_cache(maxsize=1)
def lark_parser() -> Lark:
    """The compiled grammar, built once per process and loaded from lark's
    cache of it (written by the first run), since building it costs several
    times as much (see docs/tuning.md#the-pddl-and-plans-rooms)."""
    try:
        GRAMMAR_CACHE.parent.mkdir(exist_ok=True)
        cache: str | bool = str(GRAMMAR_CACHE)
    except OSError:
        cache = False   # a read-only install: build it every time
    return Lark(GRAMMAR_FILE.read_text(encoding="utf-8"), parser="lalr",
                lexer="contextual", start=["domain", "problem", "event", "events"],
                propagate_positions=True, maybe_placeholders=False, cache=cache)


def _describe_terminal(name: str) -> str:
    if name in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[name]
    try:
        term = lark_parser().get_terminal(name)
    except KeyError:
        return name.lower()
    value = term.pattern.value
    if term.pattern.type == "str":
        return f"'{value}'"
    return name.lower()


def _expected_words(expected: Iterable[str]) -> str:
    words = sorted({_describe_terminal(t) for t in expected},
                   key=lambda w: (w != "')'", w != "'('", w.startswith("a "), w))
    if len(words) > 8:
        words = words[:8] + ["..."]
    if not words:
        return ""
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _keyword_hint(word: str, expected: Iterable[str]) -> str | None:
    """"did you mean ':precondition'?" for a misspelt section or part keyword
    (``:precondtion``, ``:paramters``, ``(:requirments``, ``(:inti``), or one
    written without its colon: the nearest keyword among those the parser
    could take at that point, so the hint never names a keyword that would
    fail there too; None when no keyword is near (then the token may be
    right and a ')' before it missing)."""
    keywords = sorted({w[1:-1] for w in map(_describe_terminal, expected)
                       if w.startswith("':")})
    word = word.lower()
    if not keywords or word in keywords:
        return None
    return did_you_mean(word if word.startswith(":") else ":" + word, keywords, cutoff=0.75)


def syntax_error(exc: UnexpectedInput, text: str, file: str, start: str) -> PDDLSyntaxError:
    """Translate a lark parse failure into a positioned PDDLSyntaxError."""
    if isinstance(exc, UnexpectedEOF) or (
            isinstance(exc, UnexpectedToken) and exc.token.type == "$END"):
        lines = text.splitlines() or [""]
        line, col = len(lines), len(lines[-1]) + 1
        span = SourceSpan(file, line, col, line, col, text=text)
        expected = _expected_words(getattr(exc, "expected", ()) or ())
        msg = "unexpected end of text"
        if expected:
            msg += f", expected {expected}"
        opened = text.count("(") - text.count(")")
        hint = f"{opened} '(' not closed" if opened > 0 else None
        return PDDLSyntaxError(msg, span, hint=hint)
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        length = max(1, len(str(tok)))
        span = SourceSpan(file, tok.line, tok.column, tok.line, tok.column + length, text=text)
        expected = _expected_words(exc.expected)
        msg = f"unexpected '{tok}'"
        if set(exc.expected) <= {"$END", "<END-OF-FILE>"}:
            msg = f"unexpected '{tok}' after the end of the {start}"
        elif expected:
            msg += f", expected {expected}"
        hint = None
        if str(tok).lower() in ("domain", "problem") or (
                tok.type in ("DOMAIN", "PROBLEM") and tok.line <= 2):
            hint = f"this file is parsed as a {start}; is it the other file?"
        elif (close := _keyword_hint(str(tok), exc.expected)) is not None:
            hint = close
        elif str(tok).startswith(":") and exc.expected and "REQUIREMENT" not in exc.expected:
            hint = "a section such as (:requirements ...) may be missing its ')'"
        return PDDLSyntaxError(msg, span, hint=hint)
    if isinstance(exc, UnexpectedCharacters):
        span = SourceSpan(file, exc.line, exc.column, exc.line, exc.column + 1, text=text)
        char = text[exc.pos_in_stream] if 0 <= exc.pos_in_stream < len(text) else "?"
        expected = _expected_words(exc.allowed or ())
        msg = f"unexpected character {char!r}"
        if expected:
            msg += f", expected {expected}"
        return PDDLSyntaxError(msg, span)
    line = getattr(exc, "line", 1) or 1
    col = getattr(exc, "column", 1) or 1
    return PDDLSyntaxError(f"syntax error: {exc}", SourceSpan(file, max(1, line), max(1, col),
                                                             text=text))
