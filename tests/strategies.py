"""Hypothesis strategies: random .pbr programs (ASTs) and messy source text for them."""

from __future__ import annotations

from hypothesis import strategies as st

from pbrlang.lang import ast as A

PREDICATES = [("frontIsClear", 0), ("leftIsClear", 0), ("rightIsClear", 0), ("present", 1)]
SKILLS = [("move", 0), ("turnLeft", 0), ("turnRight", 0), ("pickUp", 1), ("put", 1)]
OBJECTS = ["marker"]


@st.composite
def preds(draw) -> A.Pred:
    name, arity = draw(st.sampled_from(PREDICATES))
    return A.Pred(name, tuple(draw(st.sampled_from(OBJECTS)) for _ in range(arity)))


def conds(extended: bool = True):
    base = st.one_of(preds(), preds().map(A.Not))
    if not extended:
        return base
    return st.recursive(
        base,
        lambda inner: st.one_of(
            inner.map(A.Not),
            st.lists(inner, min_size=2, max_size=3).map(lambda xs: A.And(tuple(_flat(A.And, xs)))),
            st.lists(inner, min_size=2, max_size=3).map(lambda xs: A.Or(tuple(_flat(A.Or, xs)))),
        ),
        max_leaves=5,
    )


def _flat(kind, xs):
    # The parser reads `a and b and c` as one n-ary node, so nested same-kind nodes
    # (which print identically) are flattened here.
    out = []
    for x in xs:
        out.extend(x.args) if isinstance(x, kind) else out.append(x)
    return out


@st.composite
def conjs(draw) -> A.Conj:
    lits = draw(st.lists(preds(), max_size=4, unique=True))
    return A.Conj(tuple(A.Literal(p, draw(st.booleans())) for p in lits))


@st.composite
def calls(draw, procs: tuple[A.ProcDef, ...] = ()) -> A.Call:
    options = list(SKILLS) + [(p.name, len(p.params)) for p in procs]
    name, arity = draw(st.sampled_from(options))
    return A.Call(name, tuple(draw(st.sampled_from(OBJECTS)) for _ in range(arity)))


def _annotated(stmt_strategy, annotations: bool):
    if not annotations:
        return stmt_strategy

    @st.composite
    def go(draw):
        s = draw(stmt_strategy)
        pre = draw(st.none() | conjs())
        post = draw(st.none() | conjs())
        import dataclasses

        return dataclasses.replace(s, pre=pre, post=post)

    return go()


def stmts(procs=(), annotations: bool = True, holes: bool = True, extended: bool = True, max_leaves: int = 12):
    leaves = [calls(procs), st.just(A.Return()), st.just(A.Skip())]
    if holes:
        leaves.append(
            st.builds(A.Hole, st.sampled_from(["S", "C", "c"]), st.none() | st.integers(0, 12))
        )
    leaf = _annotated(st.one_of(*leaves), annotations)
    seq_of = lambda inner: st.lists(inner, max_size=3).map(tuple)  # noqa: E731

    def extend(inner):
        return _annotated(
            st.one_of(
                st.builds(A.While, conds(extended), seq_of(inner)),
                st.builds(A.If, conds(extended), seq_of(inner), seq_of(inner)),
            ),
            annotations,
        )

    return st.recursive(leaf, extend, max_leaves=max_leaves)


@st.composite
def programs(draw, annotations: bool = True, holes: bool = True, extended: bool = True,
             recursive: bool = False) -> A.Program:
    """``recursive``: procedure bodies may call any procedure, themselves included."""
    heads = [tuple(A.Param(f"o{j}", draw(st.none() | st.just("Marker"))) for j in range(draw(st.integers(0, 1))))
             for _ in range(draw(st.integers(0, 2)))]
    callable_ = tuple(A.ProcDef(f"proc{i}", params, ()) for i, params in enumerate(heads)) if recursive else ()
    procs: list[A.ProcDef] = []
    for i, params in enumerate(heads):
        body = tuple(draw(st.lists(stmts(callable_, annotations, holes, extended, 6), max_size=3)))
        procs.append(A.ProcDef(f"proc{i}", params, body))
    body = tuple(draw(st.lists(stmts(tuple(procs), annotations, holes, extended), min_size=1, max_size=4)))
    return A.Program(body=body, procedures=tuple(procs))


# ----- messy source: the same program in a random (valid) layout -----------------------


def messy_source(draw, prog: A.Program) -> str:
    """A non-canonical rendering of ``prog``: optional braces, `;` after `}`, comments."""
    ws = lambda: draw(st.sampled_from([" ", "  ", "\n", "\t", " /* c */ "]))  # noqa: E731
    nl = lambda: draw(st.sampled_from(["\n", " ", "\n\n", "  // note\n"]))  # noqa: E731

    def cond(c) -> str:
        from pbrlang.lang.printer import print_cond

        text = print_cond(c)
        return draw(st.sampled_from([text, f"({text})"])) if not isinstance(c, A.Pred) else text

    def conj(c: A.Conj) -> str:
        if not c.literals:
            return "true"
        parts = []
        for lit in c.literals:
            neg = "" if lit.positive else draw(st.sampled_from(["!", "not "]))
            parts.append(f"{neg}{lit.pred.name}({', '.join(lit.pred.args)})")
        return " & ".join(parts)

    def body(seq, closed: bool = False) -> str:
        """A loop/branch body; ``closed`` when something (else, @post) must follow its ``}``."""
        simple = len(seq) == 1 and isinstance(seq[0], (A.Call, A.Return, A.Skip)) and seq[0].pre is None
        simple = simple and seq[0].post is None
        if simple and not closed and draw(st.booleans()):
            return " " + stmt(seq[0])
        semi = "" if closed else draw(st.sampled_from(["", ";"]))
        return " {" + nl() + "".join(stmt(s) + nl() for s in seq) + "}" + semi

    def stmt(s) -> str:
        pre = f"@pre {{ {conj(s.pre)} }}{nl()}" if s.pre is not None else ""
        post = f"{nl()}@post{ws()}{{ {conj(s.post)} }}" if s.post is not None else ""
        if isinstance(s, A.Call):
            core = f"{s.name}({', '.join(s.args)}){ws()};"
        elif isinstance(s, A.Return):
            core = draw(st.sampled_from(["return;", "return();", "return ( ) ;"]))
        elif isinstance(s, A.Skip):
            core = draw(st.sampled_from(["skip", "skip;"]))
        elif isinstance(s, A.Hole):
            core = str(s)
        elif isinstance(s, A.While):
            core = f"while{ws()}({cond(s.cond)}){body(s.body, closed=s.post is not None)}"
        else:
            core = f"if{ws()}({cond(s.cond)}){body(s.then, closed=bool(s.orelse) or s.post is not None)}"
            if s.orelse:
                core += f"{ws()}else{body(s.orelse, closed=s.post is not None)}"
        return pre + core + post

    parts = []
    for p in prog.procedures:
        params = ", ".join(f"{x.name}: {x.type}" if x.type else x.name for x in p.params)
        parts.append(f"def {p.name}({params}) {{{nl()}" + "".join(stmt(s) + nl() for s in p.body) + "}")
    parts += [stmt(s) for s in prog.body]
    return nl().join(parts) + draw(st.sampled_from(["", "\n", "\n// end\n"]))
