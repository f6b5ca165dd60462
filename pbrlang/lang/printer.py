"""AST -> canonical text.  ``parse(print_program(p)) == p`` for every program.

One layout: four-space indentation, braces on every body, no ``;`` after ``}``,
``else if`` chains, declarations before procedures before the main body, each
group separated by a blank line.  Annotations print as ``@pre { ... }`` before
and ``@post { ... }`` after their statement; comments stay where they were.
"""

from __future__ import annotations

from pbrlang.lang import ast as A
from pbrlang.lang.lines import split_lines

INDENT = "    "


def print_cond(c: A.Cond) -> str:
    if isinstance(c, A.Pred):
        return f"{c.name}({', '.join(c.args)})"
    if isinstance(c, A.Not):
        inner = print_cond(c.arg)
        return f"not ({inner})" if isinstance(c.arg, (A.And, A.Or)) else f"not {inner}"
    if isinstance(c, A.And):
        return " and ".join(
            f"({print_cond(a)})" if isinstance(a, (A.Or, A.And)) else print_cond(a) for a in c.args
        )
    if isinstance(c, A.Or):
        return " or ".join(
            f"({print_cond(a)})" if isinstance(a, A.Or) else print_cond(a) for a in c.args
        )
    raise TypeError(f"not a condition: {c!r}")


def print_conj(c: A.Conj) -> str:
    if not c.literals:
        return "true"
    return " & ".join(("" if lit.positive else "!") + print_cond(lit.pred) for lit in c.literals)


class _Printer:
    def __init__(self, annotations: bool):
        self.annotations = annotations
        self.lines: list[str] = []

    def emit(self, depth: int, text: str) -> None:
        if not text:  # one blank line at most, never at the start of a file or block
            if self.lines and self.lines[-1] and not self.lines[-1].endswith("{"):
                self.lines.append("")
            return
        self.lines.append(INDENT * depth + text)

    def comments(self, depth: int, comments: tuple[str, ...]) -> None:
        for c in comments:
            if not c:
                self.emit(depth, "")  # a blank line kept from the source
                continue
            first, *rest = split_lines(c)
            self.emit(depth, first)
            # Block comments keep their inner lines verbatim.
            self.lines.extend(rest)

    def seq(self, depth: int, stmts: tuple[A.Stmt, ...]) -> None:
        for s in stmts:
            self.stmt(depth, s)

    def stmt(self, depth: int, s: A.Stmt) -> None:
        self.comments(depth, s.comments)
        if self.annotations and s.pre is not None:
            self.emit(depth, f"@pre {{ {print_conj(s.pre)} }}")
        has_post = self.annotations and s.post is not None
        # Same-line comments go on the statement's last line (the @post line if any).
        tail = "" if has_post else "".join(f"  {c}" for c in s.inline)
        if isinstance(s, A.Call):
            self.emit(depth, f"{s.name}({', '.join(s.args)});{tail}")
        elif isinstance(s, A.Return):
            self.emit(depth, f"return;{tail}")
        elif isinstance(s, A.Skip):
            self.emit(depth, f"skip;{tail}")
        elif isinstance(s, A.Hole):
            self.emit(depth, f"{s}{tail}")
        elif isinstance(s, A.While):
            self.block(depth, f"while ({print_cond(s.cond)})", s.body, tail)
        elif isinstance(s, A.If):
            self.if_(depth, s, tail)
        else:
            raise TypeError(f"not a statement: {s!r}")
        if has_post:
            self.emit(depth, f"@post {{ {print_conj(s.post)} }}" + "".join(f"  {c}" for c in s.inline))
        self.comments(depth, s.trailing)

    def block(self, depth: int, head: str, body: tuple[A.Stmt, ...], tail: str = "") -> None:
        if not body:
            self.emit(depth, f"{head} {{}}{tail}")
            return
        self.emit(depth, f"{head} {{")
        self.seq(depth + 1, body)
        self.emit(depth, "}" + tail)

    def if_(self, depth: int, s: A.If, tail: str) -> None:
        head = f"if ({print_cond(s.cond)})"
        # A postcondition printed after an `else if` chain would read as the inner if's.
        chain = not (self.annotations and s.post is not None)
        while True:
            if not s.orelse:
                self.block(depth, head, s.then, tail)
                return
            self.emit(depth, f"{head} {{")
            self.seq(depth + 1, s.then)
            nxt = s.orelse[0] if len(s.orelse) == 1 else None
            if (
                chain
                and isinstance(nxt, A.If)
                and not nxt.comments
                and not nxt.inline
                and not nxt.trailing
                and nxt.pre is None
                and nxt.post is None
            ):
                head = f"}} else if ({print_cond(nxt.cond)})"
                s = nxt
                continue
            self.emit(depth, "} else {")
            self.seq(depth + 1, s.orelse)
            self.emit(depth, "}" + tail)
            return


def print_program(prog: A.Program, annotations: bool = True) -> str:
    """The canonical text of ``prog`` (ends with a newline)."""
    p = _Printer(annotations)
    groups: list[list] = [
        list(prog.imports),
        list(prog.types) + list(prog.predicates) + list(prog.skills),
    ]
    for group in groups:
        if not group:
            continue
        if p.lines:
            p.emit(0, "")
        for item in group:
            p.comments(0, item.comments)
            p.emit(0, _decl(item))
    for proc in prog.procedures:
        if p.lines:
            p.emit(0, "")
        p.comments(0, proc.comments)
        params = ", ".join(f"{x.name}: {x.type}" if x.type else x.name for x in proc.params)
        head = f"def {proc.name}({params})"
        tail = "".join(f"  {c}" for c in proc.inline)
        if proc.trailing and not proc.body:
            p.emit(0, f"{head} {{")
            p.comments(1, proc.trailing)
            p.emit(0, "}" + tail)
        else:
            p.block(0, head, proc.body, tail)
    if prog.body:
        if p.lines:
            p.emit(0, "")
        p.seq(0, prog.body)
    if prog.trailing:
        p.comments(0, prog.trailing)
    return "\n".join(p.lines) + "\n"


def _decl(item) -> str:
    if isinstance(item, A.Import):
        return f'import "{item.path}";'
    if isinstance(item, A.TypeDecl):
        return f"type {item.name} {{ {', '.join(item.objects)} }}" if item.objects else f"type {item.name} {{}}"
    if isinstance(item, A.PredDecl):
        return f"predicate {item.name}({', '.join(item.params)});"
    if isinstance(item, A.SkillDecl):
        return f"skill {item.name}({', '.join(item.params)});"
    raise TypeError(item)


def format_source(source: str, file: str = "<input>") -> str:
    """Parse and reprint ``source`` (keeps annotations and comments)."""
    from pbrlang.lang.parser import parse

    return print_program(parse(source, file))
