"""The parser: every program printed in the paper parses, and the AST is what it says."""

from pathlib import Path

import pytest

from pbrlang.lang import ast as A
from pbrlang.lang.parser import MAX_NESTING, parse, parse_cond

PAPER = sorted((Path(__file__).parents[1] / "data" / "paper").glob("*.pbr"))


def test_paper_corpus_is_complete():
    names = {p.stem.split("_")[0] for p in PAPER}
    for fig in ["fig04b", "fig15", "fig25", "fig26", "fig27", "fig28", "fig30", "fig31", "fig32", "fig33", "fig34", "fig36", "fig39"]:
        assert fig in names


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.stem)
def test_paper_programs_parse(path):
    prog = parse(path.read_text(), str(path))
    assert prog.body


def test_fig4b_structure():
    prog = parse((Path(__file__).parents[1] / "data/paper/fig04b_cleanhouse.pbr").read_text())
    outer, last = prog.body
    assert isinstance(outer, A.While) and outer.cond == A.Not(A.Pred("present", ("marker",)))
    inner, pick = outer.body
    assert isinstance(inner, A.While)
    assert pick == A.Call("pickUp", ("marker",))
    assert [type(s) for s in inner.body] == [A.If, A.If, A.Call]
    assert inner.body[0] == A.If(A.Pred("leftIsClear"), (A.Call("turnLeft"),))
    assert last == A.Call("pickUp", ("marker",))


def test_single_statement_bodies_and_else():
    prog = parse("if (a()) x(); else if (b()) y(); else z();")
    (s,) = prog.body
    assert s == A.If(A.Pred("a"), (A.Call("x"),), (A.If(A.Pred("b"), (A.Call("y"),), (A.Call("z"),)),))


def test_dangling_else_binds_to_nearest_if():
    (s,) = parse("if (a()) if (b()) x(); else y();").body
    assert s == A.If(A.Pred("a"), (A.If(A.Pred("b"), (A.Call("x"),), (A.Call("y"),)),))


def test_return_forms_and_optional_semicolons():
    a = parse("while (a()) { return; };").body
    b = parse("while (a()) { return(); }").body
    assert a == b == (A.While(A.Pred("a"), (A.Return(),)),)


def test_holes_numbered_and_kinds():
    prog = parse("??S; while (not present(marker)) { ??C1 }; ??_C2 ??c")
    assert prog.body == (
        A.Hole("S"),
        A.While(A.Not(A.Pred("present", ("marker",))), (A.Hole("C", 1),)),
        A.Hole("C", 2),
        A.Hole("c"),
    )


def test_blocks_flatten_and_empty_else_is_no_else():
    assert parse("{ a(); { b(); } } c();").body == (A.Call("a"), A.Call("b"), A.Call("c"))
    assert parse("if (p()) { a(); } else { }").body == (A.If(A.Pred("p"), (A.Call("a"),)),)


def test_declarations_procedures_imports():
    prog = parse(
        'import "lib/doorkey";\n'
        "type Obj { goal, door, key }\n"
        "predicate present(Obj);\n"
        "skill pickUp(Obj);\n"
        "def fetch(o: Obj, p) { pickUp(o); }\n"
        "fetch(key, door);"
    )
    assert prog.imports == (A.Import("lib/doorkey"),)
    assert prog.types == (A.TypeDecl("Obj", ("goal", "door", "key")),)
    assert prog.predicates == (A.PredDecl("present", ("Obj",)),)
    assert prog.skills == (A.SkillDecl("pickUp", ("Obj",)),)
    assert prog.procedures == (A.ProcDef("fetch", (A.Param("o", "Obj"), A.Param("p")), (A.Call("pickUp", ("o",)),)),)
    assert prog.body == (A.Call("fetch", ("key", "door")),)


def test_annotations_attach_pre_and_post():
    (s,) = parse("@pre { a() & !b() } move(); @post { not b() }").body
    assert s == A.Call(
        "move",
        pre=A.Conj((A.Literal(A.Pred("a")), A.Literal(A.Pred("b"), False))),
        post=A.Conj((A.Literal(A.Pred("b"), False),)),
    )
    (w,) = parse("@pre { true } while (a()) { x(); } @post { !a() }").body
    assert w.pre == A.Conj(()) and w.post == A.Conj((A.Literal(A.Pred("a"), False),))
    assert w.body == (A.Call("x"),)


def test_annotations_change_equality_but_spans_and_comments_do_not():
    plain = parse("move();")
    assert parse("\n\n   move(); // hi").body == plain.body
    assert parse("@pre { a() } move();").body != plain.body


def test_conditions_extension():
    c = parse_cond("not (a() and b()) or c()")
    assert c == A.Or((A.Not(A.And((A.Pred("a"), A.Pred("b")))), A.Pred("c")))


def test_comments_are_kept_on_nodes():
    prog = parse("// lead\nmove(); // inline\n/* tail */")
    (s,) = prog.body
    assert s.comments == ("// lead",) and s.inline == ("// inline",) and s.trailing == ("/* tail */",)


def test_nesting_limit_is_an_error_not_a_crash():
    depth = MAX_NESTING
    ok = "while (a()) {" * depth + "x();" + "}" * depth
    assert parse(ok).body
    from pbrlang.lang.errors import PbrError

    with pytest.raises(PbrError) as e:
        parse("while (a()) {" * 5000 + "x();" + "}" * 5000)
    assert "nesting too deep" in str(e.value)
    with pytest.raises(PbrError):
        parse("if (" + "not " * 3000 + "a()) x();")


def test_spans_point_at_source():
    prog = parse("\n  while (a()) {\n    move();\n  }")
    w = prog.body[0]
    assert (w.span.line, w.span.column) == (2, 3)
    assert (w.body[0].span.line, w.body[0].span.column) == (3, 5)
