"""What a line is in a ``.pbr`` file, for the lexer, the printer and error messages alike.

A line ends at ``\\n``; any ``\\r`` just before it belongs to the line end (CRLF
files).  No other character ends a line: ``\\r`` elsewhere, ``\\v``, ``\\f``,
``\\x1c``-``\\x1e``, ``\\x85``, U+2028 and U+2029 inside a ``//`` comment are part
of the comment, as the grammar's ``COMMENT`` terminal says.  (``str.splitlines``
splits at all of them, so it must not be used on program text.)
"""

from __future__ import annotations


def split_lines(text: str) -> list[str]:
    """The lines of ``text`` without their line ends; ``""`` is one empty line."""
    return [line.rstrip("\r") for line in text.split("\n")]
