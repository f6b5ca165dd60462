"""Text -> AST.  The only module that sees a Lark tree.

The grammar is ``grammars/pbr.lark`` (shipped in the wheel as
``pbrlang/grammars/pbr.lark``).  Parsing is LALR(1) and the tree-to-AST pass is
iterative, so a program nested thousands of levels deep gets a positioned
"nesting too deep" error instead of a crash.
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from pbrlang.lang import ast as A
from pbrlang.lang.comments import attach_comments
from pbrlang.lang.errors import Diagnostic, PbrError
from pbrlang.lang.lines import split_lines
from pbrlang.lang.source import BOM, read_source

MAX_NESTING = 100
"""Deepest nesting of loops, conditionals and condition operators a program may have.

An ``else if`` is not a level of nesting: a chain of them is measured by its length."""

MAX_ELSE_IF = 1000
"""Longest chain of ``else if`` a program may have."""

MAX_HOLE_DIGITS = 9
"""Most digits a hole number may have (``??C123456789``)."""

_NESTING_RULES = {"while_stmt", "if_stmt", "not_", "and_", "or_", "proc_def"}


def grammar_text() -> str:
    """The grammar source: from the installed package, else from the checkout."""
    try:
        return resources.files("pbrlang.grammars").joinpath("pbr.lark").read_text("utf-8")
    except (ModuleNotFoundError, FileNotFoundError):
        return (Path(__file__).resolve().parents[2] / "grammars" / "pbr.lark").read_text("utf-8")


class _CommentSink(list):
    def __call__(self, token: Token) -> None:
        self.append(token)


_comments = _CommentSink()


@functools.cache
def _lark() -> Lark:
    return Lark(
        grammar_text(),
        parser="lalr",
        propagate_positions=True,
        maybe_placeholders=True,
        lexer_callbacks={"COMMENT": _comments},
    )


# Words for the grammar's terminals, used in "expected ..." hints.
_TERMINAL_WORDS = {
    "NAME": "a name",
    "HOLE": "a hole (??S, ??C, ??c)",
    "STRING": 'a "string"',
    "LPAR": "'('",
    "RPAR": "')'",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "SEMICOLON": "';'",
    "COMMA": "','",
    "COLON": "':'",
    "AMPERSAND": "'&'",
    "BANG": "'!'",
    "$END": "end of file",
}


def _word(terminal: str) -> str:
    if terminal in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[terminal]
    try:
        pattern = _lark().get_terminal(terminal).pattern
        if pattern.type == "str":
            return f"'{pattern.value}'"
    except KeyError:
        pass
    return terminal.lower()


_STATEMENT_STARTERS = {"WHILE", "IF", "RETURN", "SKIP", "HOLE", "LBRACE"}


def _expected_words(expected: set[str]) -> str:
    exp = set(expected)
    words: list[str] = []
    if _STATEMENT_STARTERS <= exp:
        words.append("a statement")
        exp -= _STATEMENT_STARTERS | {"NAME", "SEMICOLON", "__ANON_0", "__ANON_1"}
    elif {"NOT", "NAME", "LPAR"} <= exp:
        words.append("a condition such as frontIsClear() or not present(marker)")
        exp -= {"NOT", "NAME", "LPAR"}
    for t in sorted(exp, key=_word):
        w = _word(t)
        if t.startswith("__ANON"):
            w = {"@pre": "an annotation", "@post": "an annotation"}.get(w.strip("'"), w)
        if w not in words:
            words.append(w)
    if "end of file" in words and len(words) > 1:
        words.remove("end of file")
        words.append("end of file")
    return ", ".join(words[:8]) + (" ..." if len(words) > 8 else "")


def _missing_semicolon(err: UnexpectedInput, source: str, file: str) -> PbrError | None:
    """``expected ';'`` at the end of the statement, when a ';' there would let parsing go on."""
    if not isinstance(err, UnexpectedToken) or err.interactive_parser is None:
        return None
    stack = err.interactive_parser.parser_state.value_stack
    last = stack[-1] if stack else None
    ip = err.interactive_parser.copy(deepcopy_values=False)  # deep copies recurse on deep programs
    if "SEMICOLON" not in ip.accepts():
        return None
    end = (last.end_line, last.end_column) if isinstance(last, Token) else None
    if isinstance(last, Tree) and not last.meta.empty:
        end = (last.meta.end_line, last.meta.end_column)
    if end is None or end[0] is None:
        return None
    try:
        ip.feed_token(Token("SEMICOLON", ";"))
    except UnexpectedInput:
        return None
    if err.token.type not in ip.accepts():
        return None
    nxt = "end of file" if err.token.type == "$END" else f"{str(err.token)!r} on line {err.token.line}"
    hint = f"a statement ends with ';' (found {nxt})"
    return PbrError(Diagnostic("expected ';'", file, end[0], end[1], source, hint))


def _syntax_error(err: UnexpectedInput, source: str, file: str) -> PbrError:
    semicolon = _missing_semicolon(err, source, file)
    if semicolon is not None:
        return semicolon
    line, col = getattr(err, "line", None), getattr(err, "column", None)
    if isinstance(err, UnexpectedCharacters):
        ch = source[err.pos_in_stream] if 0 <= err.pos_in_stream < len(source) else "?"
        message = f"unexpected character {ch!r}"
        hint = None
        if ch == "?":
            hint = "holes are written ??S, ??C or ??c, optionally numbered: ??C2"
        elif err.allowed:
            hint = "expected " + _expected_words(set(err.allowed))
    elif isinstance(err, UnexpectedEOF) or (
        isinstance(err, UnexpectedToken) and err.token.type == "$END"
    ):
        message = "unexpected end of file"
        lines = split_lines(source.rstrip())
        line, col = len(lines), len(lines[-1]) + 1
        hint = "expected " + _expected_words(set(err.expected))
    else:
        assert isinstance(err, UnexpectedToken)
        message = f"unexpected {_word(err.token.type) if err.token.type != 'NAME' else repr(str(err.token))}"
        if err.token.type == "NAME":
            message = f"unexpected name {str(err.token)!r}"
        hint = "expected " + _expected_words(set(err.expected))
    if line is not None and line < 1:
        line, col = 1, 1
    return PbrError(Diagnostic(message, file, line, col, source, hint))


def _span(meta) -> A.Span | None:
    if getattr(meta, "empty", True):
        return None
    return A.Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _names(children) -> tuple[str, ...]:
    return tuple(str(c) for c in children if c is not None)


class _Builder:
    """One method per grammar rule: (meta, children) -> AST value.  Called bottom-up."""

    def start(self, m, ch):
        return list(ch)

    def import_decl(self, m, ch):
        return A.Import(str(ch[0])[1:-1], span=_span(m))

    def type_decl(self, m, ch):
        return A.TypeDecl(str(ch[0]), _names(ch[1:]), span=_span(m))

    def pred_decl(self, m, ch):
        return A.PredDecl(str(ch[0]), _names(ch[1:]), span=_span(m))

    def skill_decl(self, m, ch):
        return A.SkillDecl(str(ch[0]), _names(ch[1:]), span=_span(m))

    def param(self, m, ch):
        return A.Param(str(ch[0]), None if ch[1] is None else str(ch[1]), span=_span(m))

    def proc_def(self, m, ch):
        params = tuple(c for c in ch[1:-1] if c is not None)
        return A.ProcDef(str(ch[0]), params, ch[-1], span=_span(m))

    def empty(self, m, ch):
        return ()

    def annotated(self, m, ch):
        pre, stmt, post = ch
        fields = {"pre": pre} if post is None else {"pre": pre, "post": post}
        return _replace(stmt, span=_span(m), **fields)

    def post_only(self, m, ch):
        stmt, post = ch
        return _replace(stmt, span=_span(m), post=post)

    def pre(self, m, ch):
        return ch[0]

    post = pre

    def block(self, m, ch):
        out: list[A.Stmt] = []
        for c in ch:
            out.extend(c) if isinstance(c, tuple) else out.append(c)
        return tuple(out)

    def while_stmt(self, m, ch):
        return A.While(ch[0], _seq(ch[1]), span=_span(m))

    def if_stmt(self, m, ch):
        orelse = () if ch[2] is None else _seq(ch[2])
        return A.If(ch[0], _seq(ch[1]), orelse, span=_span(m))

    def return_stmt(self, m, ch):
        return A.Return(span=_span(m))

    def hole(self, m, ch):
        text = str(ch[0]).replace("_", "")
        kind, digits = text[2], text[3:]
        if len(digits) > MAX_HOLE_DIGITS:
            raise _BuildError(f"hole number too long: more than {MAX_HOLE_DIGITS} digits", m,
                              "number holes ??C1, ??C2, ...")
        return A.Hole(kind, int(digits) if digits else None, span=_span(m))

    def skip(self, m, ch):
        return A.Skip(span=_span(m))

    def call(self, m, ch):
        return A.Call(str(ch[0]), _names(ch[1:]), span=_span(m))

    def atom(self, m, ch):
        c = ch[0]
        return A.Pred(c.name, c.args, span=c.span)

    def not_(self, m, ch):
        return A.Not(ch[0], span=_span(m))

    def and_(self, m, ch):
        return ch[0] if len(ch) == 1 else A.And(tuple(ch), span=_span(m))

    def or_(self, m, ch):
        return ch[0] if len(ch) == 1 else A.Or(tuple(ch), span=_span(m))

    def conj_true(self, m, ch):
        return A.Conj((), span=_span(m))

    def conj(self, m, ch):
        return A.Conj(tuple(ch), span=_span(m))

    def pos_literal(self, m, ch):
        c = ch[0]
        return A.Literal(A.Pred(c.name, c.args, span=c.span), True, span=_span(m))

    def neg_literal(self, m, ch):
        c = ch[0]
        return A.Literal(A.Pred(c.name, c.args, span=c.span), False, span=_span(m))


def _seq(body) -> tuple[A.Stmt, ...]:
    return body if isinstance(body, tuple) else (body,)


def _replace(node, **changes):
    import dataclasses

    return dataclasses.replace(node, **changes)


_BUILDER = _Builder()


class _BuildError(Exception):
    """A semantic limit found while building the AST; becomes a positioned :class:`PbrError`."""

    def __init__(self, message: str, meta, hint: str | None = None):
        super().__init__(message)
        self.message, self.meta, self.hint = message, meta, hint


def _nesting(sub: Tree, kids: list, depth: dict[int, int], chain: dict[int, int]) -> tuple[int, int]:
    """The nesting depth of ``sub`` and, for an ``if``, the length of its ``else if`` chain.

    An ``if`` whose ``else`` holds exactly one unannotated ``if`` (what the
    printer writes as ``else if``) continues that one's chain instead of nesting
    one level deeper.
    """
    inner = [depth[id(c)] for c in sub.children if isinstance(c, Tree)]
    if sub.data == "if_stmt" and isinstance(sub.children[2], Tree):
        orelse = _seq(kids[2])
        if len(orelse) == 1 and isinstance(orelse[0], A.If) and orelse[0].pre is None and orelse[0].post is None:
            d_else = depth[id(sub.children[2])]
            rest = [depth[id(c)] for c in sub.children[:2] if isinstance(c, Tree)]
            return max([d_else] + [d + 1 for d in rest]), chain.get(id(orelse[0]), 1) + 1
    d = max(inner, default=0)
    counts = sub.data in _NESTING_RULES and (sub.data not in ("and_", "or_") or len(sub.children) > 1)
    return d + counts, 1


def _build(tree: Tree, source: str, file: str):
    results: dict[int, object] = {}
    depth: dict[int, int] = {}
    chain: dict[int, int] = {}  # id(If) -> length of the else-if chain it starts
    for sub in tree.iter_subtrees():
        kids = [results[id(c)] if isinstance(c, Tree) else c for c in sub.children]
        d, links = _nesting(sub, kids, depth, chain)
        if d > MAX_NESTING:
            raise _positioned(f"nesting too deep: more than {MAX_NESTING} levels", sub.meta, source, file,
                              "split the program into procedures (def name() { ... })")
        if links > MAX_ELSE_IF:
            raise _positioned(f"else-if chain too long: more than {MAX_ELSE_IF} branches", sub.meta, source, file,
                              "split the chain into procedures (def name() { ... })")
        depth[id(sub)] = d
        try:
            value = getattr(_BUILDER, sub.data)(sub.meta, kids)
        except _BuildError as e:
            raise _positioned(e.message, e.meta, source, file, e.hint) from None
        if links > 1:
            chain[id(value)] = links
        results[id(sub)] = value
    return results[id(tree)]


def _positioned(message: str, meta, source: str, file: str, hint: str | None) -> PbrError:
    return PbrError(Diagnostic(message, file, meta.line, meta.column, source, hint))


def parse(source: str, file: str = "<input>") -> A.Program:
    """Parse ``.pbr`` text into a :class:`~pbrlang.lang.ast.Program`.

    Raises :class:`~pbrlang.lang.errors.PbrError` (positioned) on any error.
    """
    if source.startswith(BOM):
        source = source[1:]
    if "\x00" in source:
        line = source[: source.index("\x00")].count("\n") + 1
        raise PbrError(Diagnostic("file contains a NUL byte: is it a binary file?", file, line, 1))
    if not source.strip():
        raise PbrError(Diagnostic("empty program: expected at least one statement", file, 1, 1))
    _comments.clear()
    try:
        tree = _lark().parse(source)
    except UnexpectedInput as err:
        raise _syntax_error(err, source, file) from None
    comments = list(_comments)
    items = _build(tree, source, file)
    flat: list = []
    for it in items:
        flat.extend(it) if isinstance(it, tuple) else flat.append(it)
    if not flat:
        raise PbrError(Diagnostic("empty program: expected at least one statement", file, 1, 1))
    flat, trailing = attach_comments(flat, comments)
    return A.Program(
        body=tuple(i for i in flat if isinstance(i, A.Stmt)),
        procedures=tuple(i for i in flat if isinstance(i, A.ProcDef)),
        imports=tuple(i for i in flat if isinstance(i, A.Import)),
        types=tuple(i for i in flat if isinstance(i, A.TypeDecl)),
        predicates=tuple(i for i in flat if isinstance(i, A.PredDecl)),
        skills=tuple(i for i in flat if isinstance(i, A.SkillDecl)),
        trailing=trailing,
        span=A.Span(1, 1, max(1, source.count("\n") + 1), 1),
    )


def parse_file(path: str | Path) -> A.Program:
    return parse(read_source(path), str(path))


def parse_cond(text: str, file: str = "<condition>") -> A.Cond:
    """Parse a single condition, e.g. ``not present(marker)`` (used by task files)."""
    prog = parse(f"while ({text}) skip", file)
    stmt = prog.body[0]
    assert isinstance(stmt, A.While)
    return stmt.cond
