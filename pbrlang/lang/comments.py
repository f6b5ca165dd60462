"""Attach source comments to the statements around them, so ``pbrlang fmt`` keeps them.

A comment on the line(s) before a statement is a leading comment of it; one on the
same line after it is inline; one after the last statement of a block (before its
``}``) is trailing.  Comments inside a compound statement go to its children.
"""

from __future__ import annotations

import dataclasses
import sys

from lark import Token

from pbrlang.lang import ast as A


def _start(node) -> tuple[int, int]:
    return (node.span.line, node.span.column)


def _end(node) -> tuple[int, int]:
    return (node.span.end_line, node.span.end_column)


def _text(tok: Token) -> str:
    """A comment's text; any ``\\r`` before the ``\\n`` ending a line comment is the line end."""
    return str(tok).rstrip("\r")


def _pos(tok: Token) -> tuple[int, int]:
    return (tok.line, tok.column)


def attach_comments(items: list, comments: list[Token]) -> tuple[list, tuple[str, ...]]:
    """Return ``items`` with comments attached, and the comments left after the last one.

    A blank line in the source between two statements (or between a comment and
    what follows it) is kept as an empty string among the leading comments.
    """
    comments = sorted(comments, key=_pos)
    # Two frames per level of nesting or link of an else-if chain (MAX_ELSE_IF of them).
    old_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old_limit, 10_000))
    try:
        out, rest = _attach_seq(list(items), comments)
    finally:
        sys.setrecursionlimit(old_limit)
    return out, tuple(_text(c) for c in rest)


def _attach_seq(nodes: list, comments: list[Token]) -> tuple[list, list[Token]]:
    out: list = []
    pending: list[Token] = []  # comments before the next node, or not attachable (decls)
    i = 0
    prev_end: int | None = None  # last line of the previous node; None at the start of a block
    starts = [_start(n) for n in nodes if n.span is not None] + [(float("inf"), 0)]
    k = 0  # index in starts of the current node
    for node in nodes:
        if node.span is None:
            out.append(node)
            continue
        start, end = _start(node), _end(node)
        k += 1
        next_start = starts[k]
        before = list(pending)
        pending = []
        while i < len(comments) and _pos(comments[i]) < start:
            before.append(comments[i])
            i += 1
        inside = []
        while i < len(comments) and _pos(comments[i]) < end:
            inside.append(comments[i])
            i += 1
        same_line = []
        while i < len(comments) and comments[i].line == node.span.end_line and _pos(comments[i]) < next_start:
            same_line.append(comments[i])
            i += 1
        node, leftover = _attach_inside(node, inside)
        lead = _with_blank_lines(before, prev_end, node.span.line)
        prev_end = max([node.span.end_line] + [c.end_line for c in same_line])
        if isinstance(node, (A.Stmt, A.ProcDef)):
            if lead or same_line or leftover:  # (most statements have no comments: no copy)
                changes = {
                    "comments": lead,
                    "inline": tuple(map(_text, same_line)),
                    "trailing": tuple(map(_text, leftover)),
                }
                node = dataclasses.replace(node, **changes)
        else:
            node = dataclasses.replace(node, comments=lead)
            pending = leftover + same_line
        out.append(node)
    rest = pending + comments[i:]
    if rest and out and isinstance(out[-1], A.Stmt):
        last = out[-1]
        out[-1] = dataclasses.replace(last, trailing=last.trailing + tuple(map(_text, rest)))
        rest = []
    return out, rest


def _with_blank_lines(before: list[Token], prev_end: int | None, start_line: int) -> tuple[str, ...]:
    """The leading comments' texts, with "" where the source had a blank line."""
    lead: list[str] = []
    last = prev_end
    for c in before:
        if last is not None and c.line - last >= 2:
            lead.append("")
        lead.append(_text(c))
        last = c.end_line
    if last is not None and start_line - last >= 2:
        lead.append("")
    return tuple(lead)


def _attach_inside(node, inside: list[Token]):
    """Attach comments lying within ``node``'s span; return the node and what is left."""
    if isinstance(node, A.While):
        body, rest = _attach_seq(list(node.body), inside)
        return dataclasses.replace(node, body=tuple(body)), rest
    if isinstance(node, A.ProcDef):
        body, rest = _attach_seq(list(node.body), inside)
        return dataclasses.replace(node, body=tuple(body)), rest
    if isinstance(node, A.If):
        split = _start(node.orelse[0]) if node.orelse and node.orelse[0].span else None
        if split is None:
            then_c, else_c = inside, []
        else:
            then_c = [c for c in inside if _pos(c) < split]
            else_c = [c for c in inside if _pos(c) >= split]
        then, rest1 = _attach_seq(list(node.then), then_c)
        orelse, rest2 = _attach_seq(list(node.orelse), else_c)
        return dataclasses.replace(node, then=tuple(then), orelse=tuple(orelse)), rest1 + rest2
    return node, inside
