"""Positioned errors: ``file:line:col: message``, the source line, a caret, a hint.

Every error a user can cause in a ``.pbr`` file (syntax, names, types, imports)
is a :class:`PbrError`; the CLI prints :meth:`PbrError.render` and exits with 2.
"""

from __future__ import annotations

from dataclasses import dataclass

from pbrlang.lang.lines import split_lines


@dataclass
class Diagnostic:
    """One problem at one place in one file."""

    message: str
    file: str = "<input>"
    line: int | None = None
    column: int | None = None
    source: str | None = None
    hint: str | None = None

    def render(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        out = [f"{where}: error: {self.message}"]
        if self.source is not None and self.line is not None:
            lines = split_lines(self.source)
            if 1 <= self.line <= len(lines):
                text = lines[self.line - 1].expandtabs(4)
                col = max(1, self.column or 1)
                # Long lines: show a window around the caret so the error stays one screen.
                start = max(0, col - 60)
                shown = text[start : start + 100]
                prefix = "..." if start else ""
                out.append(f"    {prefix}{shown}")
                out.append("    " + " " * (len(prefix) + col - 1 - start) + "^")
        if self.hint:
            out.append(self.hint)
        return "\n".join(out)


class PbrError(Exception):
    """One or more diagnostics; ``str()`` renders all of them."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = diagnostics
        super().__init__(self.render())

    def render(self, limit: int = 10) -> str:
        shown = [d.render() for d in self.diagnostics[:limit]]
        more = len(self.diagnostics) - limit
        if more > 0:
            shown.append(f"... and {more} more error{'s' if more > 1 else ''}")
        return "\n".join(shown)


def error_at(message: str, file: str, source: str | None, span, hint: str | None = None) -> Diagnostic:
    """A diagnostic at an AST span (or at the top of the file when ``span`` is None)."""
    line = span.line if span is not None else None
    col = span.column if span is not None else None
    return Diagnostic(message, file, line, col, source, hint)
